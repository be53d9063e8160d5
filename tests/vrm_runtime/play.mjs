// Plays a gazebake bake in three-vrm, in Node, the way pixiv's examples do,
// and reports what the avatar does at the times a checks file asks about.
//
//   node play.mjs --vrm AVATAR(.vrm|.glb|.gltf) [--vrma TAKE.vrma] --checks CHECKS.json
//
// With --vrma the take is loaded by @pixiv/three-vrm-animation
// (VRMAnimationLoaderPlugin, createVRMAnimationClip); without it the avatar's
// own animation named by the checks file ("clip") is played. Each step is
// three-vrm's default loop: mixer.update(dt), then vrm.update(dt).
//
// CHECKS.json: {"times": [t, ...]}; the report (stdout, JSON) gives, for each
// time, the world position and forward of each eye and of the head, the
// lookAt origin and direction (vrm.lookAt), and the blink expression's value.
// The caller (tests/vrm_runtime_test.cpp) decides what is right.
import fs from 'node:fs';
import * as THREE from 'three';
import { load } from './load.mjs';
import { VRMLoaderPlugin } from '@pixiv/three-vrm';
import { VRMAnimationLoaderPlugin, createVRMAnimationClip, VRMLookAtQuaternionProxy } from '@pixiv/three-vrm-animation';

function fail(message) {
  process.stderr.write(`play.mjs: ${message}\n`);
  process.exit(2);
}

function argument(name, required) {
  const index = process.argv.indexOf(name);
  if (index < 0 || index + 1 >= process.argv.length) {
    if (required) fail(`missing ${name}`);
    return null;
  }
  return process.argv[index + 1];
}

const messages = [];
for (const level of ['warn', 'error']) {
  const original = console[level];
  console[level] = (...items) => {
    messages.push(`${level}: ${items.map(String).join(' ')}`);
    original.call(console, ...items);
  };
}

const vrmPath = argument('--vrm', true);
const vrmaPath = argument('--vrma', false);
const checks = JSON.parse(fs.readFileSync(argument('--checks', true), 'utf8'));

const avatar = await load(vrmPath, (parser) => new VRMLoaderPlugin(parser));
const vrm = avatar.userData.vrm;
if (!vrm) fail(`${vrmPath}: three-vrm found no VRM in it`);
vrm.scene.updateMatrixWorld(true);

// Rest world rotations: a bone's forward now is its rest forward (+Z, the
// VRM 1.0 model's forward) turned by its rotation since rest.
const restRotation = new Map();
// (An avatar whose lookAt moves the eyes by expressions may have no eye bones:
// their states are then null.)
for (const bone of ['head', 'leftEye', 'rightEye']) {
  const node = vrm.humanoid.getRawBoneNode(bone);
  if (!node && bone === 'head') fail(`${vrmPath}: the avatar has no head bone`);
  if (node) restRotation.set(bone, node.getWorldQuaternion(new THREE.Quaternion()));
}

let clip;
if (vrmaPath) {
  const take = await load(vrmaPath, (parser) => new VRMAnimationLoaderPlugin(parser));
  const animations = take.userData.vrmAnimations;
  if (!animations || animations.length === 0) fail(`${vrmaPath}: no VRM Animation in it`);
  const proxy = new VRMLookAtQuaternionProxy(vrm.lookAt);
  proxy.name = 'lookAtQuaternionProxy';
  vrm.scene.add(proxy);
  clip = createVRMAnimationClip(animations[0], vrm);
} else {
  clip = avatar.animations.find((item) => item.name === checks.clip);
  if (!clip) fail(`${vrmPath}: no animation named ${checks.clip}`);
}

// A take plays once and holds its last pose (a cutscene), rather than wrapping
// to its first frame at the end.
const mixer = new THREE.AnimationMixer(vrm.scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce);
action.clampWhenFinished = true;
action.play();

const vector = (v) => [v.x, v.y, v.z];
// The avatar's forward: +Z for VRM 1.0, -Z for VRM 0.x (three-vrm's faceFront);
// forwards below are +Z turned by this, then by each bone's rotation since rest.
const faceFront = vrm.lookAt ? vrm.lookAt.faceFront : new THREE.Vector3(0, 0, 1);
const faceFrontRotation = new THREE.Quaternion().setFromAxisAngle(
  new THREE.Vector3(0, 1, 0), Math.atan2(faceFront.x, faceFront.z));
function sinceRest(bone) {
  const rotation = vrm.humanoid.getRawBoneNode(bone).getWorldQuaternion(new THREE.Quaternion());
  return rotation.multiply(restRotation.get(bone).clone().invert());
}

function boneState(bone) {
  const node = vrm.humanoid.getRawBoneNode(bone);
  if (!node) return null;
  return {
    position: vector(node.getWorldPosition(new THREE.Vector3())),
    forward: vector(new THREE.Vector3(0, 0, 1).applyQuaternion(faceFrontRotation).applyQuaternion(sinceRest(bone))),
    // The rotation since rest in the frame of an avatar facing +Z (the bake's
    // character frame): faceFront⁻¹ · sinceRest · faceFront, as [x, y, z, w].
    rotation: (() => {
      const q = faceFrontRotation.clone().invert().multiply(sinceRest(bone)).multiply(faceFrontRotation);
      return [q.x, q.y, q.z, q.w];
    })(),
  };
}

const samples = [];
let now = 0;
for (const t of [...checks.times].sort((a, b) => a - b)) {
  const dt = t - now;
  mixer.update(dt);
  vrm.update(dt);
  now = t;
  vrm.scene.updateMatrixWorld(true);
  samples.push({
    t,
    head: boneState('head'),
    left_eye: boneState('leftEye'),
    right_eye: boneState('rightEye'),
    look_at_origin: vector(vrm.lookAt.getLookAtWorldPosition(new THREE.Vector3())),
    // The lookAt's yaw and pitch are relative to the head (VRM's lookAt space):
    // the direction is the head's rotation since rest applied to them. (three-vrm's
    // getLookAtWorldDirection applies the angles in world axes, which is not
    // where its own bone applier turns the eyes once the head has turned.)
    look_at_direction: vector(
      new THREE.Vector3(0, 0, 1)
        .applyEuler(new THREE.Euler(vrm.lookAt.pitch * THREE.MathUtils.DEG2RAD, vrm.lookAt.yaw * THREE.MathUtils.DEG2RAD, 0, 'YXZ'))
        .applyQuaternion(faceFrontRotation)
        .applyQuaternion(sinceRest('head')),
    ),
    look_at_yaw: vrm.lookAt.yaw,
    look_at_pitch: vrm.lookAt.pitch,
    blink: vrm.expressionManager ? vrm.expressionManager.getValue('blink') : null,
    // The look expressions (a lookAt of type expression sets them).
    look: vrm.expressionManager
      ? Object.fromEntries(['lookLeft', 'lookRight', 'lookUp', 'lookDown'].map((name) => [name, vrm.expressionManager.getValue(name) ?? null]))
      : null,
  });
}

process.stdout.write(`${JSON.stringify({ duration: clip.duration, messages, samples })}\n`);
