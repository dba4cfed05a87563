// The caging viewer: a page over the public HTTP API (the API key typed in goes in X-API-Key).
// Planar objects are drawn as SVG (click to place fingers, snapped onto the outline);
// meshes in WebGL with three.js (vendored, see vendor/three-0.170.0/README.md).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const $ = (id) => document.getElementById(id);
const SVGNS = 'http://www.w3.org/2000/svg';
const COLORS = { finger1: '#2ca02c', finger2: '#1f77b4' };
const state = { object: null, fingers: [], grasps: [], plane: null, three: null };

// --- the API -------------------------------------------------------------------------------
class Problem extends Error {
  constructor(problem) {
    super(`${problem.code}: ${problem.detail}`);
    this.problem = problem;
  }
}

async function call(path, { method = 'GET', json, form } = {}) {
  const headers = {};
  const key = $('api-key').value.trim();
  if (key) headers['X-API-Key'] = key;
  let body;
  if (json !== undefined) {
    headers['Content-Type'] = 'application/json';
    body = JSON.stringify(json);
  } else if (form) {
    body = form;
  }
  const r = await fetch(path, { method, headers, body });
  if (!r.ok) {
    let p;
    try { p = await r.json(); } catch { p = { code: `http_${r.status}`, detail: r.statusText }; }
    throw new Problem({ code: p.code || `http_${r.status}`, detail: p.detail || JSON.stringify(p) });
  }
  return r;
}

function showProblem(err) {
  const box = $('problem');
  if (err instanceof Problem) {
    box.dataset.code = err.problem.code;
    box.textContent = `The API refused: ${err.problem.code}\n${err.problem.detail}`;
  } else {
    box.dataset.code = 'viewer_error';
    box.textContent = `Viewer error: ${err && err.message ? err.message : err}`;
  }
  box.hidden = false;
}

function clearProblem() {
  $('problem').hidden = true;
  $('problem').textContent = '';
  delete $('problem').dataset.code;
}

function guarded(fn) {
  return async (...args) => {
    try { await fn(...args); } catch (err) { showProblem(err); }
  };
}

// Poll a job (long poll of 2 s) until it finishes, showing its progress.
async function follow(job) {
  while (job.status === 'queued' || job.status === 'running') {
    showProgress(job);
    const r = await call(`/v1/jobs/${job.id}?wait=2`);
    job = await r.json();
  }
  showProgress(job);
  if (job.status !== 'succeeded') throw new Problem(job.problem || { code: job.status, detail: `the job ${job.status}` });
  return job;
}

function showProgress(job) {
  const p = job.progress || {};
  const bar = $('job-progress');
  if (p.fraction === null || p.fraction === undefined) bar.removeAttribute('value');
  else bar.value = p.fraction;
  const nodes = p.nodes_explored === null || p.nodes_explored === undefined ? '' : `, ${p.nodes_explored} nodes explored`;
  $('job-status').textContent = `${job.kind} job ${job.status} (${p.phase || job.status}${nodes})`;
}

// --- objects --------------------------------------------------------------------------------
function parsePasted(text) {
  let data;
  try { data = JSON.parse(text); } catch (e) {
    throw new Problem({ code: 'not_json', detail: `the pasted text is not JSON (${e.message})` });
  }
  if (Array.isArray(data)) return { type: 'polygon', vertices: data };
  if (['polygon', 'geojson', 'mesh'].includes(data.type)) return data;
  if (data.faces) return { type: 'mesh', vertices: data.vertices, faces: data.faces };
  if (data.vertices) return { type: 'polygon', vertices: data.vertices, ...(data.holes ? { holes: data.holes } : {}) };
  return { type: 'geojson', geojson: data };
}

async function register() {
  clearProblem();
  const file = $('object-file').files[0];
  let r;
  if (file) {
    const form = new FormData();
    form.append('file', file, file.name);
    r = await call('/v1/objects', { method: 'POST', form });
  } else {
    r = await call('/v1/objects', { method: 'POST', json: parsePasted($('object-text').value) });
  }
  const obj = await r.json();
  state.object = obj;
  state.fingers = [];
  state.grasps = [];
  const holes = (obj.geometry && obj.geometry.holes) ? obj.geometry.holes.length : 0;
  $('object-status').textContent = `${obj.id}: ${obj.kind}, ${obj.n_vertices} vertices` + (obj.n_faces ? `, ${obj.n_faces} faces` : '')
    + (holes ? `, ${holes} hole${holes > 1 ? 's' : ''}` : '');
  resetAnswer();
  if (obj.kind === 'polygon') {
    $('mesh-box').hidden = true;
    $('plane-box').hidden = false;
    drawPlane(obj.geometry.vertices, obj.geometry.holes || []);
    await loadGrasps(obj.id);
  } else {
    $('plane-box').hidden = true;
    $('mesh-box').hidden = false;
    const list = $('grasp-list');
    list.innerHTML = '<option value="">meshes: click two points on the surface</option>';
    list.disabled = true;
    showMesh(obj.geometry);
  }
  showFingers();
}

async function loadGrasps(id) {
  const list = $('grasp-list');
  list.innerHTML = '<option value="">computing the grasps...</option>';
  let r = await call(`/v1/objects/${id}/grasps`);
  let out = await r.json();
  if (r.status === 202) out = (await follow(out)).result;
  state.grasps = out.grasps;
  list.innerHTML = '';
  const none = document.createElement('option');
  none.value = '';
  none.textContent = `${out.grasps.length} immobilizing grasps: pick one`;
  list.append(none);
  out.grasps.forEach((g, k) => {
    const o = document.createElement('option');
    o.value = String(k);
    const esc = g.escape_opening === null ? 'none' : g.escape_opening.toPrecision(6);
    o.textContent = `grasp ${k}: opening ${g.opening.toPrecision(6)}, escape ${esc}`;
    list.append(o);
  });
  list.disabled = false;
}

function pickGrasp() {
  const k = $('grasp-list').value;
  if (k === '') return;
  const g = state.grasps[Number(k)];
  state.fingers = [1, 2].map((i) => ({ point: g[`finger${i}`].point, s: g[`finger${i}`].s }));
  showFingers();
}

// --- the plane ------------------------------------------------------------------------------
// The outline and its holes, as rings: ring 0 is the outer one, ring k + 1 is geometry.holes[k].
function drawPlane(vertices, holes) {
  const rings = [vertices, ...holes];
  const svg = $('plane');
  const xs = vertices.map((v) => v[0]);
  const ys = vertices.map((v) => v[1]);
  const lo = [Math.min(...xs), Math.min(...ys)];
  const hi = [Math.max(...xs), Math.max(...ys)];
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1]) || 1;
  const pad = 0.05 * span;
  // Object coordinates with y up: the view box flips y through the group's transform.
  svg.setAttribute('viewBox', `${lo[0] - pad} ${-hi[1] - pad} ${hi[0] - lo[0] + 2 * pad} ${hi[1] - lo[1] + 2 * pad}`);
  svg.innerHTML = '';
  const g = document.createElementNS(SVGNS, 'g');
  g.setAttribute('transform', 'scale(1,-1)');
  const poly = document.createElementNS(SVGNS, 'path');
  poly.id = 'plane-object';
  poly.setAttribute('d', rings.map((r) => `M${r.map((v) => v.join(',')).join(' L')} Z`).join(' '));
  poly.setAttribute('fill-rule', 'evenodd');
  poly.setAttribute('fill', '#d9d9d9');
  poly.setAttribute('stroke', '#333');
  poly.setAttribute('stroke-width', String(span / 400));
  g.append(poly);
  const marks = document.createElementNS(SVGNS, 'g');
  marks.id = 'plane-fingers';
  g.append(marks);
  svg.append(g);
  state.plane = { rings, span, group: g, marks };
}

// The nearest boundary point of any ring, and the ring it lies on.
function closestOnBoundary(p, rings) {
  let best = null;
  rings.forEach((vertices, ring) => {
    for (let i = 0; i < vertices.length; i++) {
      const a = vertices[i];
      const b = vertices[(i + 1) % vertices.length];
      const d = [b[0] - a[0], b[1] - a[1]];
      const len2 = d[0] * d[0] + d[1] * d[1] || 1;
      const t = Math.min(1, Math.max(0, ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2));
      const q = [a[0] + t * d[0], a[1] + t * d[1]];
      const dist = Math.hypot(q[0] - p[0], q[1] - p[1]);
      if (best === null || dist < best.dist) best = { q, dist, ring };
    }
  });
  return best;
}

function planeClick(event) {
  if (!state.plane) return;
  const svg = $('plane');
  const pt = svg.createSVGPoint();
  pt.x = event.clientX;
  pt.y = event.clientY;
  const local = pt.matrixTransform(state.plane.group.getScreenCTM().inverse());
  const near = closestOnBoundary([local.x, local.y], state.plane.rings);
  addFinger({ point: near.q, ring: near.ring });
}

function addFinger(finger) {
  if (state.fingers.length >= 2) state.fingers = [];
  state.fingers.push(finger);
  $('grasp-list').value = '';
  showFingers();
}

function showFingers() {
  const f = state.fingers;
  $('fingers').textContent = f.length === 0 ? 'no fingers placed'
    : f.map((x, i) => `finger ${i + 1} at (${x.point.map((c) => c.toPrecision(5)).join(', ')})`
      + (x.ring ? ` on hole ${x.ring - 1}` : '')).join('; ');
  $('solve').disabled = !(state.object && f.length === 2);
  if (state.plane && state.object && state.object.kind === 'polygon') {
    const marks = state.plane.marks;
    marks.innerHTML = '';
    f.forEach((x, i) => {
      const c = document.createElementNS(SVGNS, 'circle');
      c.setAttribute('cx', x.point[0]);
      c.setAttribute('cy', x.point[1]);
      c.setAttribute('r', String(state.plane.span / 90));
      c.setAttribute('fill', COLORS[`finger${i + 1}`]);
      marks.append(c);
    });
  }
  if (state.three) state.three.showFingers(f);
}

// --- the mesh -------------------------------------------------------------------------------
function showMesh(geometry) {
  const box = $('mesh-view');
  if (state.three) state.three.dispose();
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (err) {
    throw new Problem({ code: 'webgl_unavailable', detail: `this browser cannot draw WebGL (${err.message})` });
  }
  const width = box.clientWidth || 800;
  const height = box.clientHeight || 480;
  renderer.setSize(width, height);
  renderer.domElement.setAttribute('aria-label', 'the mesh in 3D');
  box.innerHTML = '';
  box.append(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color('#f4f4f4');
  scene.add(new THREE.HemisphereLight('#ffffff', '#666666', 2.2));
  const sun = new THREE.DirectionalLight('#ffffff', 2.0);
  sun.position.set(1, 2, 3);
  scene.add(sun);
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.Float32BufferAttribute(geometry.vertices.flat(), 3));
  geo.setIndex(geometry.faces.flat());
  geo.computeVertexNormals();
  geo.computeBoundingSphere();
  const body = new THREE.Mesh(geo, new THREE.MeshStandardMaterial({ color: '#b8b8b8', flatShading: true }));
  const content = new THREE.Group();
  content.add(body);
  scene.add(content);
  const { center, radius } = geo.boundingSphere;
  const camera = new THREE.PerspectiveCamera(40, width / height, radius / 100, radius * 100);
  camera.position.copy(center).add(new THREE.Vector3(1.2, -2.0, 1.4).multiplyScalar(radius * 1.3));
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.update();
  const fingers = new THREE.Group();
  scene.add(fingers);
  const ray = new THREE.Raycaster();
  let down = null;
  renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
  renderer.domElement.addEventListener('pointerup', (e) => {
    if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag orbits
    const rect = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - rect.left) / rect.width) * 2 - 1, -((e.clientY - rect.top) / rect.height) * 2 + 1);
    ray.setFromCamera(ndc, camera);
    const hit = ray.intersectObject(body)[0];
    if (hit) addFinger({ point: [hit.point.x, hit.point.y, hit.point.z] });
  });
  let running = true;
  const loop = () => {
    if (!running) return;
    controls.update();
    renderer.render(scene, camera);
    requestAnimationFrame(loop);
  };
  loop();
  state.three = {
    showFingers(list) {
      fingers.clear();
      list.forEach((f, i) => {
        const s = new THREE.Mesh(new THREE.SphereGeometry(radius * 0.03, 16, 12),
          new THREE.MeshStandardMaterial({ color: COLORS[`finger${i + 1}`] }));
        s.position.set(...f.point);
        fingers.add(s);
      });
    },
    showScene(gltfScene) {  // the answer's scene (mesh and markers) replaces the bare mesh
      content.clear();
      fingers.clear();
      content.add(gltfScene);
    },
    dispose() { running = false; controls.dispose(); renderer.dispose(); },
  };
}

// --- solving --------------------------------------------------------------------------------
function resetAnswer() {
  clearProblem();
  $('escape-opening').textContent = '-';
  delete $('escape-opening').dataset.value;
  $('grasp-opening').textContent = '-';
  $('caging-sets').innerHTML = '';
  for (const id of ['drawing-plane', 'drawing-contact']) $(id).removeAttribute('src');
  $('job-progress').value = 0;
  $('job-status').textContent = 'no job yet';
}

function fingerSpec(f) {
  return f.s !== undefined ? { s: f.s } : { point: f.point };
}

async function solve() {
  const obj = state.object;
  resetAnswer();
  const grasp = { finger1: fingerSpec(state.fingers[0]), finger2: fingerSpec(state.fingers[1]) };
  const [r1, r2] = state.fingers.map((f) => f.ring || 0);
  if (obj.kind === 'polygon' && r1 !== r2) {
    throw new Problem({ code: 'fingers_on_two_rings', detail: 'the viewer answers two fingers on one ring '
      + '(both outside, or both in one hole); for one finger in a hole and one outside, POST a ring2d job' });
  }
  const hole = r1 > 0 ? { hole: r1 - 1 } : {};
  const body = obj.kind === 'polygon'
    ? { kind: 'cage2d', object_id: obj.id, grasp, options: { method: 'search' }, ...hole }
    : { kind: 'cage3d', object_id: obj.id, grasp: { ...grasp, snap_tolerance: 0.01 * meshSize(obj.geometry) } };
  const r = await call('/v1/jobs', { method: 'POST', json: body });
  const job = await follow(await r.json());
  showAnswer(job.result);
  $('figure-contact').hidden = obj.kind !== 'polygon';
  $('caption-plane').textContent = obj.kind === 'polygon' ? 'Plane: grasp, punctures, escape point'
    : 'Mesh from two sides: grasp, punctures, start, escape point (the 3D view above shows the same)';
  if (obj.kind === 'polygon') {
    await Promise.all([showImage(`/v1/jobs/${job.id}/render.svg?view=plane`, 'drawing-plane'),
      showImage(`/v1/jobs/${job.id}/render.svg?view=contact_space`, 'drawing-contact')]);
  } else {
    await showImage(`/v1/jobs/${job.id}/render.svg?view=projection`, 'drawing-plane');
    const glb = await (await call(`/v1/jobs/${job.id}/render.glb`)).arrayBuffer();
    await new Promise((resolve, reject) => new GLTFLoader().parse(glb, '', (gltf) => {
      state.three.showScene(gltf.scene);
      resolve();
    }, reject));
  }
}

function meshSize(geometry) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const v of geometry.vertices) for (let k = 0; k < 3; k++) { lo[k] = Math.min(lo[k], v[k]); hi[k] = Math.max(hi[k], v[k]); }
  return Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

function showAnswer(res) {
  const esc = $('escape-opening');
  if (res.escape_opening === null || res.escape_opening === undefined) {
    esc.textContent = 'none';
  } else {
    esc.textContent = res.escape_opening.toPrecision(9);
    esc.dataset.value = String(res.escape_opening);
  }
  if (!res.caged) esc.textContent += ' (not caged: the fingers can meet)';
  $('grasp-opening').textContent = res.immobilizing_grasp ? res.immobilizing_grasp.opening.toPrecision(9) : 'none';
  const list = $('caging-sets');
  for (const cs of res.caging_sets) {
    const li = document.createElement('li');
    const p = cs.puncture;
    const pt = (f) => `(${f.point.map((c) => c.toPrecision(5)).join(', ')})`;
    li.textContent = `${cs.kind}: opening below ${cs.max_opening.toPrecision(9)}; puncture at ${pt(p.finger1)} / ${pt(p.finger2)}`;
    list.append(li);
  }
}

async function showImage(path, id) {
  const blob = await (await call(path)).blob();
  const img = $(id);
  await new Promise((resolve) => {
    img.onload = resolve;
    img.onerror = resolve;
    img.src = URL.createObjectURL(blob);
  });
}

// --- wiring ---------------------------------------------------------------------------------
$('register').addEventListener('click', guarded(register));
$('grasp-list').addEventListener('change', pickGrasp);
$('clear').addEventListener('click', () => { state.fingers = []; showFingers(); });
$('solve').addEventListener('click', guarded(solve));
$('plane').addEventListener('click', planeClick);
document.body.dataset.ready = 'true';
