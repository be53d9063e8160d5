// Draco decoding for three.js's GLTFLoader in Node: three's DRACOLoader runs
// its decoder in a Web Worker, which Node lacks, so this object does what it
// does in the loader's place (decodeDracoFile), with Google's draco3dgltf
// decoder (npm, the one glTF-Transform uses, installed in tools/validator by
// tools/install-deps.sh --test).
import { createRequire } from 'node:module';
import * as THREE from 'three';

const require = createRequire(new URL('../../tools/validator/package.json', import.meta.url));
const draco3d = require('draco3dgltf');
const decoderModule = await draco3d.createDecoderModule({});

// The typed array three asks for, and the decoder's data type for it.
const TYPES = {
  Float32Array: [Float32Array, 'DT_FLOAT32'],
  Int8Array: [Int8Array, 'DT_INT8'],
  Int16Array: [Int16Array, 'DT_INT16'],
  Int32Array: [Int32Array, 'DT_INT32'],
  Uint8Array: [Uint8Array, 'DT_UINT8'],
  Uint16Array: [Uint16Array, 'DT_UINT16'],
  Uint32Array: [Uint32Array, 'DT_UINT32'],
};

function decode(bytes, attributeIds, attributeTypes) {
  const m = decoderModule;
  const decoder = new m.Decoder();
  const buffer = new m.DecoderBuffer();
  buffer.Init(new Int8Array(bytes), bytes.byteLength);
  const mesh = new m.Mesh();
  try {
    const status = decoder.DecodeBufferToMesh(buffer, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error(`Draco: ${status.error_msg()}`);
    const geometry = new THREE.BufferGeometry();
    const points = mesh.num_points();
    for (const [name, id] of Object.entries(attributeIds)) {
      const attribute = decoder.GetAttributeByUniqueId(mesh, id);
      const components = attribute.num_components();
      const [ArrayType, dataType] = TYPES[attributeTypes[name] ?? 'Float32Array'];
      const count = points * components;
      const byteLength = count * ArrayType.BYTES_PER_ELEMENT;
      const pointer = m._malloc(byteLength);
      decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, m[dataType], byteLength, pointer);
      const array = new ArrayType(m.HEAPF32.buffer, pointer, count).slice();
      m._free(pointer);
      geometry.setAttribute(name, new THREE.BufferAttribute(array, components));
    }
    const indexCount = mesh.num_faces() * 3;
    const pointer = m._malloc(indexCount * 4);
    decoder.GetTrianglesUInt32Array(mesh, indexCount * 4, pointer);
    geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(m.HEAPF32.buffer, pointer, indexCount).slice(), 1));
    m._free(pointer);
    return geometry;
  } finally {
    m.destroy(mesh);
    m.destroy(buffer);
    m.destroy(decoder);
  }
}

export const NodeDracoLoader = {
  preload() {},
  decodeDracoFile(bytes, onLoad, attributeIds, attributeTypes, colorSpace, onError) {
    try {
      onLoad(decode(bytes, attributeIds, attributeTypes));
    } catch (error) {
      if (onError) onError(error);
      else throw error;
    }
  },
};
