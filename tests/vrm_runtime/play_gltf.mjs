// Plays a glTF/GLB animation in three.js, in Node, as a plain glTF runtime
// does (GLTFLoader, meshopt decoded; AnimationMixer), and reports what named
// nodes and morph targets do at the times a checks file asks about.
//
//   node play_gltf.mjs --gltf FILE --checks CHECKS.json
//
// CHECKS.json: {"clip": NAME, "times": [t, ...], "nodes": [name, ...],
// "morphs": [{"node": name, "target": targetName}, ...]}. The report (stdout,
// JSON) gives, per time, each node's world position and rotation since rest
// (x, y, z, w) and each morph's influence. The caller decides what is right.
import fs from 'node:fs';
import * as THREE from 'three';
import { load } from './load.mjs';

function fail(message) {
  process.stderr.write(`play_gltf.mjs: ${message}\n`);
  process.exit(2);
}

function argument(name) {
  const index = process.argv.indexOf(name);
  if (index < 0 || index + 1 >= process.argv.length) fail(`missing ${name}`);
  return process.argv[index + 1];
}

const file = argument('--gltf');
const checks = JSON.parse(fs.readFileSync(argument('--checks'), 'utf8'));
const gltf = await load(file);
const scene = gltf.scene;
scene.updateMatrixWorld(true);

// GLTFLoader names objects after their nodes (sanitised: spaces become _).
function byName(name) {
  const object = scene.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(name));
  if (!object) fail(`${file}: no node named ${name}`);
  return object;
}
const rest = new Map();
for (const name of checks.nodes) rest.set(name, byName(name).getWorldQuaternion(new THREE.Quaternion()));
const morphs = checks.morphs.map(({ node, target }) => {
  const object = byName(node);
  // A mesh node with several primitives is a Group of meshes that share the morphs.
  const mesh = object.isMesh ? object : object.children.find((child) => child.isMesh);
  if (!mesh || !mesh.morphTargetDictionary || !(target in mesh.morphTargetDictionary)) {
    fail(`${file}: ${node} has no morph target ${target}`);
  }
  return { mesh, index: mesh.morphTargetDictionary[target] };
});

const clip = gltf.animations.find((item) => item.name === checks.clip);
if (!clip) fail(`${file}: no animation named ${checks.clip}`);
const mixer = new THREE.AnimationMixer(scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce);
action.clampWhenFinished = true;
action.play();

const samples = [];
let now = 0;
for (const t of [...checks.times].sort((a, b) => a - b)) {
  mixer.update(t - now);
  now = t;
  scene.updateMatrixWorld(true);
  const nodes = {};
  for (const name of checks.nodes) {
    const object = byName(name);
    const since = object.getWorldQuaternion(new THREE.Quaternion()).multiply(rest.get(name).clone().invert());
    const p = object.getWorldPosition(new THREE.Vector3());
    nodes[name] = { position: [p.x, p.y, p.z], since_rest: [since.x, since.y, since.z, since.w] };
  }
  samples.push({ t, nodes, morphs: morphs.map(({ mesh, index }) => mesh.morphTargetInfluences[index]) });
}
process.stdout.write(`${JSON.stringify({ duration: clip.duration, samples })}\n`);
