// equigait herd viewer: loads a herd manifest (herd.json), shows every horse walking its in-place
// `walk` clip side by side, each with its own AnimationMixer and start phase.
//
// Manifest: ?manifest=URL (default herd/herd.json), {"horses": [{"id", "age_days", "mass_kg",
// "speed_mps", "duty_factors": {"LF": ..}, "footfall_phases": {..}, "files": {"glb": "a/b.glb"}, ..}]}.
// File paths are relative to the manifest. Optional per horse: "start_phase" in [0, 1).
// ?view=quarter (default), side or front picks the starting camera; the mouse orbits it.
//
// For tests and scripts, window.equigaitViewer exposes: ready, error, horseCount, drawnCount,
// play(), pause(), setTime(seconds), select(index).

import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { drawFootfall } from "./footfall.js";

const CLIP = "walk";
const api = { ready: false, error: null, horseCount: 0, drawnCount: 0 };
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

function infoRows(horse) {
  const rows = [];
  const fmt = (v) => (typeof v === "number" ? (Number.isInteger(v) ? String(v) : v.toFixed(3)) : String(v));
  for (const [key, value] of Object.entries(horse)) {
    if (key === "files") continue;
    if (value !== null && typeof value === "object") {
      rows.push([key, Object.entries(value).map(([k, v]) => `${k} ${fmt(v)}`).join(", ")]);
    } else {
      rows.push([key, fmt(value)]);
    }
  }
  return rows;
}

function showInfo(i) {
  const entry = state.horses[i].entry;
  const table = $("info");
  table.replaceChildren();
  for (const [k, v] of [["clip period (s)", state.horses[i].period.toFixed(3)], ...infoRows(entry)]) {
    const tr = document.createElement("tr");
    for (const text of [k, v]) {
      const td = document.createElement("td");
      td.textContent = text;
      tr.appendChild(td);
    }
    table.appendChild(tr);
  }
  document.querySelectorAll("#horse-list button").forEach((b, j) => b.classList.toggle("selected", j === i));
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
  let width = 0;
  const boxes = loaded.map(({ gltf }) => new THREE.Box3().setFromObject(gltf.scene));
  for (const b of boxes) width = Math.max(width, b.max.x - b.min.x);
  const spacing = Math.max(1.0, 2.2 * width);
  for (const { entry, gltf, i } of loaded) {
    const root = gltf.scene;
    const centreZ = boxes[i].getCenter(new THREE.Vector3()).z;
    // Side by side along +X (the horses' left); the herd centred on the origin.
    root.position.x = (i - (loaded.length - 1) / 2) * spacing;
    scene.add(root);
    const clip = gltf.animations.find((a) => a.name === CLIP) || gltf.animations[0];
    if (!clip) throw new Error(`${entry.files.glb} has no animation`);
    const mixer = new THREE.AnimationMixer(root);
    mixer.clipAction(clip).play();
    const marker = new THREE.Mesh(
      new THREE.RingGeometry(0.45 * spacing * 0.5, 0.5 * spacing * 0.5, 40).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({ color: 0xd22222, side: THREE.DoubleSide }),
    );
    marker.position.set(root.position.x, 0.003, centreZ);
    marker.visible = false;
    scene.add(marker);
    const startPhase = Number.isFinite(entry.start_phase) ? entry.start_phase : defaultPhase(i);
    state.horses.push({ entry, root, mixer, period: clip.duration, startPhase, marker });
  }
  state.maxPeriod = Math.max(...state.horses.map((h) => h.period));
}

// Camera presets (?view=...): the herd seen from three-quarters front-left, the side or the front.
const VIEWS = {
  quarter: [-0.9, 0.45, 1.3],
  side: [-1.8, 0.3, 0.0],
  front: [0.0, 0.3, 1.8],
};

function frameCamera(camera, controls, view) {
  const box = new THREE.Box3();
  for (const h of state.horses) box.expandByObject(h.root);
  const size = box.getSize(new THREE.Vector3());
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(size.x, size.y, size.z, 1);
  const [dx, dy, dz] = VIEWS[view] || VIEWS.quarter;
  camera.position.set(centre.x + dx * radius, centre.y + dy * radius, centre.z + dz * radius);
  camera.near = radius / 100;
  camera.far = radius * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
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
  state.horses.forEach((h, i) => {
    const b = document.createElement("button");
    b.type = "button";
    b.textContent = String(h.entry.id ?? `horse ${i + 1}`);
    b.addEventListener("click", () => select(i));
    list.appendChild(b);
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
    const sel = state.horses[state.selected];
    $("scrub").value = String((state.time % state.maxPeriod) / state.maxPeriod);
    $("clock").textContent = `${(state.time % state.maxPeriod).toFixed(2)} s`;
    drawFootfall($("footfall"), sel.entry, horsePhase(sel, state.time));
    renderer.render(scene, camera);
    if (!api.ready) {
      api.drawnCount = countDrawn(camera);
      api.ready = true;
      document.body.dataset.ready = "true";
    }
  });
}

main().catch((err) => fail(err && err.message ? err.message : String(err)));
