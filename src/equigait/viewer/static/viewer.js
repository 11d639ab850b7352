// equigait herd viewer: loads a herd manifest (herd.json), shows every skinned horse walking its
// in-place `walk` clip, side by side in rows along the walking direction (the same layout as
// equigait.export.layout), each with its own AnimationMixer, start phase, name label and footfall
// diagram; the camera frames the whole herd.
//
// Manifest: ?manifest=URL (default herd/herd.json), {"horses": [{"id", "age_days", "mass_kg",
// "speed_mps", "duty_factors": {"LF": ..}, "footfall_phases": {..}, "files": {"glb": "a/b.glb"}, ..}]}.
// File paths are relative to the manifest. Optional per horse: "start_phase" in [0, 1).
// ?view=quarter (default), side or front picks the starting camera; the mouse orbits it.
//
// For tests and scripts, window.equigaitViewer exposes: ready, error, horseCount, drawnCount,
// skinnedCount (horses drawn by a skinned mesh), play(), pause(), setTime(seconds), select(index), visiblePixels() (per horse, how
// many pixels of the current view show it: each horse drawn in its own flat colour, off screen),
// labels() (per horse: label text, label position, top of the horse).

import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { drawFootfall } from "./footfall.js";

const CLIP = "walk";
const api = { ready: false, error: null, horseCount: 0, drawnCount: 0, skinnedCount: 0 };
window.equigaitViewer = api;

const $ = (id) => document.getElementById(id);
const state = { horses: [], playing: true, dirty: true, time: 0, selected: 0, maxPeriod: 1 };

function fail(message) {
  api.error = message;
  $("status").textContent = message;
  $("status").classList.add("error");
  document.body.dataset.error = message;
  console.error(`equigait viewer: ${message}`);
}

// A fixed, spread-out start phase per horse when the manifest gives none (golden-ratio steps):
// a herd whose horses are all in step looks wrong.
function defaultPhase(i) {
  return (i * 0.6180339887) % 1;
}

function makeRenderer(stage) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  renderer.setSize(stage.clientWidth, stage.clientHeight);
  renderer.shadowMap.enabled = false;
  stage.appendChild(renderer.domElement);
  return renderer;
}

function makeScene() {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe6e9);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667755, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(3, 6, 4);
  scene.add(sun);
  const ground = new THREE.Mesh(
    new THREE.CircleGeometry(60, 48).rotateX(-Math.PI / 2),
    new THREE.MeshLambertMaterial({ color: 0xa9b79a }),
  );
  ground.position.y = -0.002;
  scene.add(ground);
  const grid = new THREE.GridHelper(40, 80, 0x667755, 0x8a9a7a);
  scene.add(grid);
  return scene;
}

function fmtNumber(v) {
  return Number.isInteger(v) ? String(v) : Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(2) : v.toFixed(3);
}

// A value as text: numbers rounded, lists comma-joined, objects as "key value" pairs; nested
// objects are shown by infoCell as a small table instead.
function fmtValue(v) {
  if (v === null || v === undefined) return "–";
  if (typeof v === "number") return fmtNumber(v);
  if (Array.isArray(v)) return v.map(fmtValue).join(", ");
  if (typeof v === "object") {
    return Object.entries(v)
      .map(([k, x]) => `${k} ${fmtValue(x)}`)
      .join(", ");
  }
  return String(v);
}

function infoCell(value) {
  const td = document.createElement("td");
  if (value !== null && typeof value === "object" && !Array.isArray(value)) {
    const inner = document.createElement("table");
    inner.className = "nested";
    for (const [k, v] of Object.entries(value)) {
      const tr = document.createElement("tr");
      const a = document.createElement("td");
      a.textContent = k;
      tr.appendChild(a);
      tr.appendChild(infoCell(v));
      inner.appendChild(tr);
    }
    td.appendChild(inner);
  } else {
    td.textContent = fmtValue(value);
  }
  return td;
}

function infoRows(horse) {
  return Object.entries(horse).filter(([key]) => key !== "files");
}

function showInfo(i) {
  const entry = state.horses[i].entry;
  const table = $("info");
  table.replaceChildren();
  for (const [k, v] of [["clip period (s)", state.horses[i].period], ...infoRows(entry)]) {
    const tr = document.createElement("tr");
    const key = document.createElement("td");
    key.textContent = k;
    tr.appendChild(key);
    tr.appendChild(infoCell(v));
    table.appendChild(tr);
  }
  document.querySelectorAll("#horse-list button").forEach((b, j) => b.classList.toggle("selected", j === i));
  document.querySelectorAll("#footfalls figure").forEach((f, j) => f.classList.toggle("selected", j === i));
}

function select(i) {
  state.selected = Math.max(0, Math.min(i, state.horses.length - 1));
  state.horses.forEach((h, j) => (h.marker.visible = j === state.selected));
  showInfo(state.selected);
  state.dirty = true;
}

function horsePhase(h, time) {
  return (((time / h.period + h.startPhase) % 1) + 1) % 1;
}

// Rows along the walking direction (+Z), horses nose to tail with a gap; further rows behind
// (along -X, away from a camera on the horses' left), every other row shifted half a place.
// Mirrors equigait/export/layout.py.
export function herdLayout(count, length, width) {
  // Rows of at most 6, as few as that allows, lengths differing by at most one (export/layout.py).
  const nRows = Math.max(1, Math.ceil(count / 6));
  const base = Math.floor(count / nRows), extra = count % nRows;
  const step = length * 1.35;
  const spacing = Math.max(width * 2.2, 1.0);
  const xz = [];
  for (let row = 0; row < nRows && count > 0; row++) {
    const inRow = base + (row < extra ? 1 : 0);
    const shift = row % 2 ? 0.5 * step : 0;
    for (let place = 0; place < inRow; place++) {
      xz.push([(row - (nRows - 1) / 2) * spacing, (place - (inRow - 1) / 2) * step + shift]);
    }
  }
  // The odd rows' half-place shift moves the herd forward; centre its extent on the origin again.
  const zs = xz.map((p) => p[1]);
  const mid = xz.length ? 0.5 * (Math.min(...zs) + Math.max(...zs)) : 0;
  return xz.map(([x, z]) => [x, 0, mid - z]);
}

function makeLabel(text) {
  const canvas = document.createElement("canvas");
  const ctx = canvas.getContext("2d");
  const font = "bold 40px system-ui, sans-serif";
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 24;
  canvas.height = 56;
  ctx.font = font;
  ctx.fillStyle = "rgba(255, 255, 255, 0.85)";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = "#223";
  ctx.textBaseline = "middle";
  ctx.fillText(text, 12, canvas.height / 2);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.userData.aspect = canvas.width / canvas.height;
  sprite.userData.text = text;
  sprite.renderOrder = 10;
  return sprite;
}

async function loadHorses(manifest, manifestUrl, scene) {
  const loader = new GLTFLoader();
  const entries = manifest.horses;
  const loaded = await Promise.all(
    entries.map(async (entry, i) => {
      const file = entry.files && entry.files.glb;
      if (typeof file !== "string") throw new Error(`horse ${i} (${entry.id}) has no files.glb`);
      const gltf = await loader.loadAsync(new URL(file, manifestUrl).href);
      return { entry, gltf, i };
    }),
  );
  const boxes = loaded.map(({ gltf }) => new THREE.Box3().setFromObject(gltf.scene));
  let length = 0, width = 0, height = 0;
  for (const b of boxes) {
    length = Math.max(length, b.max.z - b.min.z);
    width = Math.max(width, b.max.x - b.min.x);
    height = Math.max(height, b.max.y);
  }
  const places = herdLayout(loaded.length, length, width);
  for (const { entry, gltf, i } of loaded) {
    const root = gltf.scene;
    const centre = boxes[i].getCenter(new THREE.Vector3());
    // Each horse's own middle on its place (the in-place clip is centred, but its head is not).
    root.position.set(places[i][0] - centre.x, 0, places[i][2] - centre.z);
    scene.add(root);
    let skinned = 0;
    root.traverse((o) => {
      if (o.isSkinnedMesh) {
        skinned += 1;
        o.frustumCulled = false; // its bounds are the bind pose's; the walk moves the legs outside them
      }
    });
    if (skinned > 0) api.skinnedCount += 1;
    const clip = gltf.animations.find((a) => a.name === CLIP) || gltf.animations[0];
    if (!clip) throw new Error(`${entry.files.glb} has no animation`);
    const mixer = new THREE.AnimationMixer(root);
    mixer.clipAction(clip).play();
    const r = 0.6 * Math.max(length, width) * 0.5;
    const marker = new THREE.Mesh(
      new THREE.RingGeometry(0.9 * r, r, 48).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({ color: 0xd22222, side: THREE.DoubleSide }),
    );
    marker.position.set(places[i][0], 0.003, places[i][2]);
    marker.visible = false;
    scene.add(marker);
    const label = makeLabel(String(entry.id ?? `horse ${i + 1}`));
    const labelHeight = 0.16 * height;
    label.scale.set(labelHeight * label.userData.aspect, labelHeight, 1);
    label.position.set(places[i][0], boxes[i].max.y + 0.8 * labelHeight, places[i][2]);
    scene.add(label);
    const startPhase = Number.isFinite(entry.start_phase) ? entry.start_phase : defaultPhase(i);
    state.horses.push({ entry, root, mixer, period: clip.duration, startPhase, marker, label });
  }
  state.maxPeriod = Math.max(...state.horses.map((h) => h.period));
}

// Camera presets (?view=...): directions from the herd's centre. quarter (default): raised, from the
// horses' left and a little ahead, so every row is seen beside the next; side: the left side;
// front: ahead of the herd.
const VIEWS = {
  quarter: [1.0, 0.45, 0.35],
  side: [1.0, 0.12, 0.0],
  front: [0.0, 0.3, 1.0],
};

function frameCamera(camera, controls, view) {
  const box = new THREE.Box3();
  for (const h of state.horses) box.expandByObject(h.root);
  for (const h of state.horses) box.expandByObject(h.label);
  const centre = box.getCenter(new THREE.Vector3());
  const dir = new THREE.Vector3(...(VIEWS[view] || VIEWS.quarter)).normalize();
  // Camera axes for this direction (looking at the centre, Y up), then the least distance at which
  // every corner of the herd's box is inside both the vertical and the horizontal field of view.
  const back = dir.clone();
  const right = new THREE.Vector3(0, 1, 0).cross(back).normalize();
  const up = back.clone().cross(right);
  const tanV = Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
  const tanH = tanV * camera.aspect;
  let distance = 0;
  for (const x of [box.min.x, box.max.x])
    for (const y of [box.min.y, box.max.y])
      for (const z of [box.min.z, box.max.z]) {
        const p = new THREE.Vector3(x, y, z).sub(centre);
        const depth = p.dot(back); // towards the camera
        distance = Math.max(distance, depth + Math.abs(p.dot(right)) / tanH, depth + Math.abs(p.dot(up)) / tanV);
      }
  distance *= 1.08;
  camera.position.copy(centre).addScaledVector(dir, distance);
  camera.near = distance / 100;
  camera.far = distance * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

// Per horse, the number of pixels of the current view in which it is the nearest thing: each
// horse drawn in a flat colour of its own into an off-screen target (labels, markers and ground
// hidden), then the colours counted. A horse hidden behind another counts (next to) nothing.
function visiblePixels(renderer, scene, camera) {
  const size = renderer.getSize(new THREE.Vector2());
  const w = Math.max(1, Math.floor(size.x)), h = Math.max(1, Math.floor(size.y));
  const target = new THREE.WebGLRenderTarget(w, h);
  const saved = [];
  const roots = new Set(state.horses.map((hh) => hh.root));
  const hidden = scene.children.filter((o) => o.visible && !roots.has(o) && !o.isLight);
  for (const o of hidden) o.visible = false;
  state.horses.forEach((hh, i) => {
    hh.root.visible = true;
    const colour = new THREE.Color((i + 1) * 40, 0, 255 - (i + 1) * 40).multiplyScalar(1 / 255);
    hh.root.traverse((o) => {
      if (o.isMesh) {
        saved.push([o, o.material]);
        o.material = new THREE.MeshBasicMaterial({ color: colour });
      }
    });
  });
  const background = scene.background;
  scene.background = new THREE.Color(0xffffff);
  renderer.setRenderTarget(target);
  renderer.render(scene, camera);
  const pixels = new Uint8Array(w * h * 4);
  renderer.readRenderTargetPixels(target, 0, 0, w, h, pixels);
  renderer.setRenderTarget(null);
  scene.background = background;
  for (const [o, m] of saved) {
    o.material.dispose();
    o.material = m;
  }
  for (const o of hidden) o.visible = true;
  target.dispose();
  const counts = state.horses.map(() => 0);
  for (let p = 0; p < pixels.length; p += 4) {
    if (pixels[p + 1] > 8) continue; // white background (green is 255 there, 0 on every horse)
    const i = Math.round(pixels[p] / 40) - 1;
    if (i >= 0 && i < counts.length && Math.abs(pixels[p + 2] - (255 - (i + 1) * 40)) < 12) counts[i] += 1;
  }
  state.dirty = true;
  return counts;
}

function countDrawn(camera) {
  camera.updateMatrixWorld();
  const frustum = new THREE.Frustum().setFromProjectionMatrix(
    new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse),
  );
  let n = 0;
  for (const h of state.horses) {
    const box = new THREE.Box3().setFromObject(h.root);
    let meshes = 0;
    h.root.traverse((o) => (meshes += o.isMesh && o.visible ? 1 : 0));
    if (meshes > 0 && !box.isEmpty() && frustum.intersectsBox(box)) n += 1;
  }
  return n;
}

function setupControls() {
  const play = $("play");
  const toggle = () => (state.playing ? api.pause() : api.play());
  play.addEventListener("click", toggle);
  window.addEventListener("keydown", (e) => {
    if (e.code === "Space") {
      e.preventDefault();
      toggle();
    }
  });
  $("scrub").addEventListener("input", (e) => {
    api.pause();
    api.setTime(Number(e.target.value) * state.maxPeriod);
  });
  const list = $("horse-list");
  const footfalls = $("footfalls");
  state.horses.forEach((h, i) => {
    const name = String(h.entry.id ?? `horse ${i + 1}`);
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = name;
    b.addEventListener("click", () => select(i));
    list.appendChild(b);
    const fig = document.createElement("figure");
    const caption = document.createElement("figcaption");
    caption.textContent = name;
    const canvas = document.createElement("canvas");
    canvas.width = 300;
    canvas.height = 84;
    canvas.className = "footfall";
    fig.append(caption, canvas);
    fig.addEventListener("click", () => select(i));
    footfalls.appendChild(fig);
    h.footfall = canvas;
  });
}

api.play = () => {
  state.playing = true;
  $("play").textContent = "pause";
};
api.pause = () => {
  state.playing = false;
  $("play").textContent = "play";
};
api.setTime = (t) => {
  state.time = t;
  state.dirty = true;
};
api.select = (i) => select(i);
api.visiblePixels = () => (api._visible ? api._visible() : []);
// each horse's name label: its text, where it floats, and the top of the horse it names
api.labels = () =>
  state.horses.map((h) => ({
    text: h.label.userData.text,
    position: h.label.position.toArray(),
    horseTop: new THREE.Box3().setFromObject(h.root).max.y,
  }));

async function main() {
  const params = new URLSearchParams(window.location.search);
  const manifestUrl = new URL(params.get("manifest") || "herd/herd.json", window.location.href);
  const response = await fetch(manifestUrl);
  if (!response.ok) throw new Error(`cannot load ${manifestUrl.pathname}: HTTP ${response.status}`);
  const manifest = await response.json();
  if (!Array.isArray(manifest.horses) || manifest.horses.length === 0) {
    throw new Error(`${manifestUrl.pathname}: expected {"horses": [...]} with at least one horse`);
  }

  const stage = $("stage");
  const renderer = makeRenderer(stage);
  const scene = makeScene();
  const camera = new THREE.PerspectiveCamera(40, stage.clientWidth / stage.clientHeight, 0.05, 500);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = true;

  await loadHorses(manifest, manifestUrl, scene);
  api._visible = () => visiblePixels(renderer, scene, camera);
  api.horseCount = state.horses.length;
  document.body.dataset.horses = String(state.horses.length);
  frameCamera(camera, controls, params.get("view"));
  setupControls();
  select(0);
  $("status").textContent = `${state.horses.length} horse${state.horses.length === 1 ? "" : "s"}`;

  window.addEventListener("resize", () => {
    camera.aspect = stage.clientWidth / stage.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(stage.clientWidth, stage.clientHeight);
    state.dirty = true;
  });

  const timer = new THREE.Timer();
  timer.connect(document);
  renderer.setAnimationLoop((timestamp) => {
    timer.update(timestamp);
    const moved = controls.update();
    // Paused and untouched: draw nothing, so an idle page costs no CPU.
    if (!state.playing && !state.dirty && !moved && api.ready) return;
    state.dirty = false;
    if (state.playing) state.time += Math.min(timer.getDelta(), 0.1);
    for (const h of state.horses) h.mixer.setTime(horsePhase(h, state.time) * h.period);
    $("scrub").value = String((state.time % state.maxPeriod) / state.maxPeriod);
    $("clock").textContent = `${(state.time % state.maxPeriod).toFixed(2)} s`;
    for (const h of state.horses) drawFootfall(h.footfall, h.entry, horsePhase(h, state.time));
    renderer.render(scene, camera);
    if (!api.ready) {
      api.drawnCount = countDrawn(camera);
      api.ready = true;
      document.body.dataset.ready = "true";
    }
  });
}

main().catch((err) => fail(err && err.message ? err.message : String(err)));
