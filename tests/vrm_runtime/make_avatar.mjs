// Makes a second test VRM from three-vrm's cube: other proportions (longer
// legs, shorter neck, eyes 9 cm apart and forward of the head), every bone
// with a rest rotation of its own (as rigs exported from DCC tools have; the
// world T-pose and the meshes are unchanged), and linear lookAt range maps.
//
//   node make_avatar.mjs CUBE.gltf OUT_DIR    writes OUT_DIR/rotated_rest.gltf and its .bin files
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';

const [source, outDir] = process.argv.slice(2);
if (!source || !outDir) {
  process.stderr.write('usage: node make_avatar.mjs CUBE.gltf OUT_DIR\n');
  process.exit(2);
}
const json = JSON.parse(fs.readFileSync(source, 'utf8'));
const nodes = json.nodes;
const byName = new Map(nodes.map((node, index) => [node.name, index]));
const parentOf = new Map();
nodes.forEach((node, index) => (node.children ?? []).forEach((child) => parentOf.set(child, index)));

// New proportions: local translations (the cube has no rest rotations).
const moved = {
  Hips: [0, 0.85, 0],
  Spine: [0, 0.3, 0.02],
  Head: [0, 0.35, -0.02],
  LeftLowerLeg: [0, -0.42, 0],
  LeftFoot: [0, -0.42, 0],
  RightLowerLeg: [0, -0.42, 0],
  RightFoot: [0, -0.42, 0],
  LeftEye: [0.045, 0.12, 0.08],
  RightEye: [-0.045, 0.12, 0.08],
};
for (const [name, translation] of Object.entries(moved)) nodes[byName.get(name)].translation = translation;

// World rest positions with the new proportions (still no rotations).
const world = new Map();
function worldPosition(index) {
  if (world.has(index)) return world.get(index);
  const local = new THREE.Vector3(...(nodes[index].translation ?? [0, 0, 0]));
  const parent = parentOf.get(index);
  const position = parent === undefined ? local : local.add(worldPosition(parent));
  world.set(index, position);
  return position;
}
nodes.forEach((_, index) => worldPosition(index));

// Each humanoid bone's world rest rotation; other nodes keep the world's.
const degrees = THREE.MathUtils.DEG2RAD;
const euler = (x, y, z) => new THREE.Quaternion().setFromEuler(new THREE.Euler(x * degrees, y * degrees, z * degrees, 'XYZ'));
const restWorld = {
  Hips: euler(-90, 0, 0),
  Spine: euler(-90, 0, 20),
  Head: euler(-90, 30, 0),
  LeftEye: euler(-90, 0, 180),
  RightEye: euler(0, 180, 0),
  LeftUpperArm: euler(0, 0, -90),
  RightUpperArm: euler(0, 0, 90),
  LeftUpperLeg: euler(180, 0, 0),
  RightUpperLeg: euler(180, 0, 0),
};
const worldRotation = (index) => restWorld[nodes[index].name] ?? new THREE.Quaternion();
nodes.forEach((node, index) => {
  const parent = parentOf.get(index);
  const parentRotation = parent === undefined ? new THREE.Quaternion() : worldRotation(parent);
  const parentPosition = parent === undefined ? new THREE.Vector3() : worldPosition(parent);
  const inverse = parentRotation.clone().invert();
  const local = worldPosition(index).clone().sub(parentPosition).applyQuaternion(inverse);
  const rotation = inverse.multiply(worldRotation(index));
  node.translation = local.toArray();
  node.rotation = rotation.toArray();
});

const vrm = json.extensions.VRMC_vrm;
// The lookAt origin, between the eyes, in the head bone's local space.
const head = byName.get('Head');
const between = worldPosition(byName.get('LeftEye')).clone().add(worldPosition(byName.get('RightEye'))).multiplyScalar(0.5);
vrm.lookAt.offsetFromHeadBone = between.sub(worldPosition(head)).applyQuaternion(worldRotation(head).clone().invert()).toArray();
for (const key of ['rangeMapHorizontalInner', 'rangeMapHorizontalOuter', 'rangeMapVerticalDown', 'rangeMapVerticalUp']) {
  vrm.lookAt[key] = { inputMaxValue: 90, outputScale: 90 };
}
vrm.meta.name = 'gazebake rotated-rest test avatar (from three-vrm cube)';
delete vrm.meta.thumbnailImage;
delete json.images;
delete json.textures;
delete json.samplers;

fs.mkdirSync(outDir, { recursive: true });
for (const buffer of json.buffers) {
  fs.copyFileSync(path.join(path.dirname(source), buffer.uri), path.join(outDir, buffer.uri));
}
fs.writeFileSync(path.join(outDir, 'rotated_rest.gltf'), `${JSON.stringify(json, null, 2)}\n`);
