// The page `gazebake view` writes: plays a bake in three.js from the data the
// baker embeds (window.GAZEBAKE_DATA), with no network. Bundled with three.js
// and its GLTFLoader into preview_bundle.js by build.sh.
//
// The page's state is scriptable (window.gazebakePreview): tests scrub it and
// read the eye directions.
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const REGION_COLOURS = {
  PUP: '#8e44ad', PLE: '#2980b9', PRE: '#16a085', PFL: '#d35400',
  PFR: '#c0392b', PN: '#f1c40f', PM: '#e84393', PDN: '#7f8c8d',
};

function base64Bytes(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

// The frame at or before t (binary search) and the fraction to the next.
function frameAt(times, t) {
  if (t <= times[0]) return [0, 0];
  const last = times.length - 1;
  if (t >= times[last]) return [last, 0];
  let low = 0;
  let high = last;
  while (high - low > 1) {
    const middle = (low + high) >> 1;
    if (times[middle] <= t) low = middle;
    else high = middle;
  }
  return [low, (t - times[low]) / (times[high] - times[low])];
}

function quaternionAt(flat, index, fraction, target) {
  const a = new THREE.Quaternion().fromArray(flat, index * 4);
  if (fraction === 0 || index * 4 + 4 >= flat.length) return target.copy(a);
  const b = new THREE.Quaternion().fromArray(flat, index * 4 + 4);
  return target.slerpQuaternions(a, b, fraction);
}

function vectorAt(flat, index, fraction, target) {
  const a = new THREE.Vector3().fromArray(flat, index * 3);
  if (fraction === 0 || index * 3 + 3 >= flat.length) return target.copy(a);
  return target.lerpVectors(a, new THREE.Vector3().fromArray(flat, index * 3 + 3), fraction);
}

function sphere(radius, colour) {
  return new THREE.Mesh(new THREE.SphereGeometry(radius, 24, 16), new THREE.MeshStandardMaterial({ color: colour }));
}

function line(colour) {
  const geometry = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(0, 0, 1)]);
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
}

function setLine(object, from, to) {
  const positions = object.geometry.attributes.position;
  positions.setXYZ(0, from.x, from.y, from.z);
  positions.setXYZ(1, to.x, to.y, to.z);
  positions.needsUpdate = true;
  object.geometry.computeBoundingSphere();
}

// The stand-in head of a track: a head, two eyes with pupils, driven by the
// track's quaternions about the head pivot.
class StandInHead {
  constructor(scene, data) {
    this.data = data;
    this.body = new THREE.Quaternion().fromArray(data.head.body_rotation);
    this.pivot = new THREE.Vector3().fromArray(data.head.pivot);
    this.offsets = [new THREE.Vector3().fromArray(data.head.left_eye), new THREE.Vector3().fromArray(data.head.right_eye)];
    this.head = new THREE.Group();
    const skull = sphere(0.09, '#e0c3a8');
    skull.scale.set(1, 1.2, 1.05);
    skull.position.set(0, 0.06, -0.035);  // behind the eyes, which sit 7 cm in front of the pivot
    this.head.add(skull);
    this.eyes = this.offsets.map(() => {
      const eye = new THREE.Group();
      eye.add(sphere(0.012, '#ffffff'));
      const pupil = sphere(0.005, '#111111');
      pupil.position.z = 0.011;
      eye.add(pupil);
      scene.add(eye);
      return eye;
    });
    scene.add(this.head);
    this.headRotation = new THREE.Quaternion();
    this.eyeRotations = [new THREE.Quaternion(), new THREE.Quaternion()];
  }

  update(t) {
    const frames = this.data.frames;
    const [index, fraction] = frameAt(frames.t, t);
    quaternionAt(frames.head_rotation, index, fraction, this.headRotation);
    quaternionAt(frames.left_eye_rotation, index, fraction, this.eyeRotations[0]);
    quaternionAt(frames.right_eye_rotation, index, fraction, this.eyeRotations[1]);
    const world = this.body.clone().multiply(this.headRotation);
    this.head.position.copy(this.pivot.clone().applyQuaternion(new THREE.Quaternion()));
    this.head.position.copy(this.pivot);
    this.head.quaternion.copy(world);
    this.eyes.forEach((eye, side) => {
      eye.position.copy(this.offsets[side].clone().applyQuaternion(world).add(this.pivot));
      eye.quaternion.copy(world.clone().multiply(this.eyeRotations[side]));
    });
  }

  eyeState() {
    return this.eyes.map((eye) => ({
      position: eye.position.clone(),
      direction: new THREE.Vector3(0, 0, 1).applyQuaternion(eye.quaternion),
    }));
  }
}

// A baked character: its own gaze animation, played by three.js.
class BakedCharacter {
  static async load(scene, data) {
    const loader = new GLTFLoader();
    const bytes = base64Bytes(data.character.glb_base64);
    const gltf = await loader.parseAsync(bytes.buffer, '');
    const self = new BakedCharacter();
    self.data = data;
    self.root = gltf.scene;
    scene.add(gltf.scene);
    const clip = gltf.animations.find((item) => item.name === data.character.animation);
    if (!clip) throw new Error(`the file has no animation named ${data.character.animation}`);
    self.mixer = new THREE.AnimationMixer(gltf.scene);
    const action = self.mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    action.play();
    self.bodyForward = new THREE.Vector3().fromArray(data.character.body_forward);
    gltf.scene.updateMatrixWorld(true);
    self.eyes = [];
    for (const index of [data.character.left_eye_node, data.character.right_eye_node]) {
      const node = await gltf.parser.getDependency('node', index);
      self.eyes.push({ node, rest: node.getWorldQuaternion(new THREE.Quaternion()) });
    }
    return self;
  }

  update(t) {
    this.mixer.setTime(t);
    this.root.updateMatrixWorld(true);
  }

  // An eye's forward now is the body's forward turned by its rotation since rest.
  eyeState() {
    return this.eyes.map(({ node, rest }) => {
      const since = node.getWorldQuaternion(new THREE.Quaternion()).multiply(rest.clone().invert());
      return {
        position: node.getWorldPosition(new THREE.Vector3()),
        direction: this.bodyForward.clone().applyQuaternion(since),
      };
    });
  }
}

// The viewer (or another person of a scene): a face with its eight regions
// and a view frustum, along its path.
class Viewer {
  constructor(scene, data, trajectory = data.viewer, colour = '#9ecae1') {
    this.data = trajectory;
    this.layout = data.layout;
    this.group = new THREE.Group();
    const face = sphere(0.085, colour);
    face.scale.set(1, 1.25, 0.9);
    face.position.set(0, -0.04, -0.03);
    face.material.transparent = true;
    face.material.opacity = 0.35;
    this.group.add(face);
    for (const [region, offset] of Object.entries(this.layout.regions)) {
      const dot = sphere(0.006, REGION_COLOURS[region] ?? '#ffffff');
      dot.position.fromArray(offset).add(new THREE.Vector3().fromArray(this.layout.tracked_to_origin));
      this.group.add(dot);
    }
    // The frustum: the viewer looks along -Z of its head frame.
    const corners = [[-0.12, 0.08], [0.12, 0.08], [0.12, -0.08], [-0.12, -0.08]].map(([x, y]) => new THREE.Vector3(x, y, -0.3));
    const points = [];
    for (let i = 0; i < 4; ++i) points.push(new THREE.Vector3(), corners[i], corners[i], corners[(i + 1) % 4]);
    this.group.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: '#3182bd' })));
    scene.add(this.group);
    const path = [];
    for (let i = 0; i < this.data.t.length; i += Math.max(1, Math.floor(this.data.t.length / 2000))) {
      path.push(new THREE.Vector3().fromArray(this.data.position, i * 3));
    }
    scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(path), new THREE.LineBasicMaterial({ color: '#6baed6' })));
    this.origin = new THREE.Vector3();
  }

  update(t) {
    const [index, fraction] = frameAt(this.data.t, t);
    vectorAt(this.data.position, index, fraction, this.group.position);
    quaternionAt(this.data.rotation, index, fraction, this.group.quaternion);
    this.origin.fromArray(this.layout.tracked_to_origin).applyQuaternion(this.group.quaternion).add(this.group.position);
  }
}

// An object of a scene: a point on its path.
class SceneObject {
  constructor(scene, trajectory) {
    this.data = trajectory;
    this.marker = sphere(0.03, '#31a354');
    scene.add(this.marker);
    const path = [];
    for (let i = 0; i < this.data.t.length; i += Math.max(1, Math.floor(this.data.t.length / 2000))) {
      path.push(new THREE.Vector3().fromArray(this.data.position, i * 3));
    }
    scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(path), new THREE.LineBasicMaterial({ color: '#74c476' })));
    this.origin = this.marker.position;
  }

  update(t) {
    const [index, fraction] = frameAt(this.data.t, t);
    vectorAt(this.data.position, index, fraction, this.marker.position);
  }
}

function drawEventStrip(canvas, data) {
  const context = canvas.getContext('2d');
  const { width, height } = canvas;
  context.fillStyle = '#ffffff';
  context.fillRect(0, 0, width, height);
  const x = (t) => ((t - data.start_s) / data.duration_s) * width;
  for (const event of data.events) {
    const left = x(event.t0);
    const span = Math.max(1, x(event.t1) - left);
    if (event.type === 'fixation') {
      context.fillStyle = REGION_COLOURS[event.region] ?? '#bbbbbb';
      context.fillRect(left, 0, span, height * 0.5);
    } else if (event.type === 'saccade') {
      context.fillStyle = '#444444';
      context.fillRect(left, height * 0.5 - 3, span, 6);
    } else if (event.type === 'blink') {
      context.fillStyle = '#000000';
      context.fillRect(left, height * 0.55, span, height * 0.2);
    } else if (event.type === 'head_shift') {
      context.fillStyle = '#e6550d';
      context.fillRect(left, height * 0.8, span, height * 0.2);
    }
  }
}

function legend(element) {
  const items = Object.entries(REGION_COLOURS).map(([region, colour]) => `<span><i style="background:${colour}"></i>${region}</span>`);
  items.push('<span><i style="background:#444"></i>saccade</span>', '<span><i style="background:#000"></i>blink</span>', '<span><i style="background:#e6550d"></i>head shift</span>');
  element.innerHTML = items.join(' ');
}

async function start() {
  const data = window.GAZEBAKE_DATA;
  const state = {
    ready: false, time: data.start_s, duration: data.duration_s, playing: false, speed: 1, errors: [],
  };
  window.gazebakePreview = state;
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ canvas: view, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color('#f4f4f4');
  scene.add(new THREE.HemisphereLight('#ffffff', '#888888', 2.0));
  const sun = new THREE.DirectionalLight('#ffffff', 1.5);
  sun.position.set(1, 3, 2);
  scene.add(sun);
  scene.add(new THREE.GridHelper(6, 12, '#bbbbbb', '#dddddd'));
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);

  const subject = data.character ? await BakedCharacter.load(scene, data) : new StandInHead(scene, data);
  const viewer = data.viewer ? new Viewer(scene, data) : null;
  // A scene's other targets, in its order after the viewer.
  const others = (data.others ?? []).map((other) => (other.kind === 'person' ? new Viewer(scene, data, other, '#fdae6b') : new SceneObject(scene, other)));
  const targets = viewer ? [viewer, ...others] : [];
  const rays = [line('#e41a1c'), line('#377eb8')];
  rays.forEach((ray) => scene.add(ray));

  // The camera frames the character's head from the front-right, a little above.
  const head = new THREE.Vector3().fromArray(data.head.pivot);
  camera.position.copy(head).add(new THREE.Vector3(1.6, 0.5, 2.2));
  camera.lookAt(head);

  function resize() {
    const width = view.clientWidth;
    const height = view.clientHeight;
    renderer.setSize(width, height, false);
    camera.aspect = width / height;
    camera.updateProjectionMatrix();
  }

  const slider = document.getElementById('time');
  const label = document.getElementById('time-label');
  const strip = document.getElementById('strip');
  const cursor = document.getElementById('cursor');
  slider.min = data.start_s;
  slider.max = data.start_s + data.duration_s;
  slider.step = 1 / data.fps;

  function show(t) {
    state.time = Math.min(Math.max(t, data.start_s), data.start_s + data.duration_s);
    const local = state.time - data.start_s;
    subject.update(data.character ? local : state.time);
    targets.forEach((target) => target.update(state.time));
    // The rays reach the target the gaze is on (a scene's track says which).
    let looked = viewer;
    if (data.gaze_target && targets.length > 0) {
      const [index] = frameAt(data.gaze_target.t, state.time);
      looked = targets[data.gaze_target.target[index]] ?? viewer;
    }
    subject.eyeState().forEach((eye, side) => {
      const length = looked ? Math.max(0.2, eye.position.distanceTo(looked.origin)) : 1.0;
      setLine(rays[side], eye.position, eye.position.clone().addScaledVector(eye.direction, length));
    });
    slider.value = state.time;
    label.textContent = `${state.time.toFixed(3)} s`;
    cursor.style.left = `${(local / data.duration_s) * 100}%`;
    renderer.render(scene, camera);
  }

  state.setTime = (t) => show(t);
  state.play = () => { state.playing = true; };
  state.pause = () => { state.playing = false; };
  state.setSpeed = (speed) => { state.speed = speed; };
  state.eyeDirections = () => {
    const eyes = subject.eyeState();
    return { left: eyes[0].direction.toArray(), right: eyes[1].direction.toArray() };
  };

  document.getElementById('play').addEventListener('click', () => {
    state.playing = !state.playing;
    if (state.playing && state.time >= data.start_s + data.duration_s) state.time = data.start_s;
  });
  document.getElementById('speed').addEventListener('change', (event) => { state.speed = Number(event.target.value); });
  slider.addEventListener('input', () => { state.playing = false; show(Number(slider.value)); });
  strip.addEventListener('click', (event) => {
    const fraction = event.offsetX / strip.clientWidth;
    state.playing = false;
    show(data.start_s + fraction * data.duration_s);
  });
  window.addEventListener('resize', () => { resize(); show(state.time); });

  drawEventStrip(strip, data);
  legend(document.getElementById('legend'));
  if (data.heatmap_svg_base64) {
    document.getElementById('heatmap').src = `data:image/svg+xml;base64,${data.heatmap_svg_base64}`;
  }
  document.getElementById('title').textContent = data.title;

  resize();
  show(state.time);
  let last = performance.now();
  function tick(now) {
    const dt = (now - last) / 1000;
    last = now;
    if (state.playing) {
      show(state.time + dt * state.speed);
      if (state.time >= data.start_s + data.duration_s) state.playing = false;
    }
    document.getElementById('play').textContent = state.playing ? 'Pause' : 'Play';
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
  state.ready = true;
}

start().catch((error) => {
  console.error(error);
  if (window.gazebakePreview) window.gazebakePreview.errors.push(String(error));
});
