// Loading glTF files in Node as the runtime tests need them (shared by play.mjs
// and play_gltf.mjs): every buffer inlined, textures dropped, meshopt and Draco decoded.
import fs from 'node:fs';
import path from 'node:path';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { NodeDracoLoader } from './draco_node.mjs';

// three's FileLoader reports progress with the browser's ProgressEvent (data: URIs too).
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

// Node has no image decoder: textures are dropped (the motion is what is
// measured), from the JSON and from every material and extension that names one.
function dropTextures(value) {
  if (Array.isArray(value)) {
    value.forEach(dropTextures);
  } else if (value && typeof value === 'object') {
    for (const key of Object.keys(value)) {
      if (/Texture$/.test(key)) delete value[key];
      else dropTextures(value[key]);
    }
  }
}

// The loader gets one GLB or glTF JSON with every buffer inlined: GLTFLoader
// fetches external files, and Node's fetch has no file: URLs.
export function readForLoader(file) {
  const bytes = fs.readFileSync(file);
  let json;
  let bin = null;
  if (bytes.readUInt32LE(0) === 0x46546c67) {
    const jsonLength = bytes.readUInt32LE(12);
    json = JSON.parse(bytes.subarray(20, 20 + jsonLength).toString('utf8'));
    const binStart = 20 + jsonLength;
    if (binStart + 8 <= bytes.length) {
      bin = bytes.subarray(binStart + 8, binStart + 8 + bytes.readUInt32LE(binStart));
    }
  } else {
    json = JSON.parse(bytes.toString('utf8'));
  }
  (json.buffers ?? []).forEach((buffer, index) => {
    let data = null;
    if (buffer.uri === undefined && index === 0 && bin) data = bin;
    else if (buffer.uri && !buffer.uri.startsWith('data:')) {
      data = fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(buffer.uri)));
    }
    if (data) buffer.uri = `data:application/octet-stream;base64,${data.toString('base64')}`;
  });
  delete json.images;
  delete json.textures;
  delete json.samplers;
  dropTextures(json.materials ?? []);
  dropTextures(json.extensions ?? {});
  return JSON.stringify(json);
}

export function load(file, plugin = null) {
  const loader = new GLTFLoader();
  // Compressed files (EXT_meshopt_compression, KHR_draco_mesh_compression)
  // decode as runtimes decode them.
  loader.setMeshoptDecoder(MeshoptDecoder);
  loader.setDRACOLoader(NodeDracoLoader);
  if (plugin) loader.register(plugin);
  return new Promise((resolve, reject) => loader.parse(readForLoader(file), '', resolve, reject));
}

