// The masonry viewer (issue 17): one output folder of `masonry run | blocks | simulate --record`,
// served by `masonry view DIR` or embedded in one HTML file by `masonry view DIR --export`.
// Shows blocks.glb / collapse.glb (glTF is +Y up, metres) with orbit controls, ground and supports;
// colours blocks by course, mass, support, failure order or the force through the block (the fit's
// thrust network, block_forces.json), or shows the static LP's interfaces by state
// (interfaces.json); a click shows a block's data; the collapse plays on a timeline;
// form/force/pattern diagrams and the report sit in side panels.
// Publishes window.__viewer = {ready, error, blocks, animationDuration, selected, fps, ...} for
// tests and scripts (tests/web/viewer_check.js).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const state = { ready: false, error: null, blocks: 0, animationDuration: 0, selected: null, fps: 0, time: 0,
                colourBy: 'course', files: [], forceBlocks: 0, interfaces: 0, interfaceCounts: null };
window.__viewer = state;

// ---- data: the server's /files/, or the files embedded by --export -------------------------
const embed = window.__MASONRY_EMBED || null;
async function manifest() {
  if (embed) return embed.manifest;
  const r = await fetch('manifest.json');
  if (!r.ok) throw new Error(`manifest.json: HTTP ${r.status}`);
  return r.json();
}
function b64(s) {
  const bin = atob(s), out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
  return out.buffer;
}
async function fileBuffer(name) {
  if (embed) return b64(embed.files[name]);
  const r = await fetch('files/' + encodeURIComponent(name));
  if (!r.ok) throw new Error(`${name}: HTTP ${r.status}`);
  return r.arrayBuffer();
}
async function fileText(name) { return new TextDecoder().decode(await fileBuffer(name)); }

// ---- page ----------------------------------------------------------------------------------
const $ = id => document.getElementById(id);
function showError(msg) {
  state.error = msg;
  const e = $('error');
  e.textContent = msg;
  e.style.display = 'block';
}
const fmt = v => (typeof v === 'number' ? (Number.isInteger(v) ? String(v) : v.toPrecision(4)) : typeof v === 'string' ? v : JSON.stringify(v));

// ---- scene ---------------------------------------------------------------------------------
const canvas = $('canvas');
let renderer;
try {
  // Lambert shading and no MSAA: a software rasteriser (headless Chromium, SwiftShader) keeps 1,000+ blocks fluid
  renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true, powerPreference: 'high-performance' });
} catch (e) {
  showError('WebGL is not available in this browser: ' + (e && e.message || e));
}
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
const controls = renderer ? new OrbitControls(camera, canvas) : null;
scene.add(new THREE.HemisphereLight(0xffffff, 0x606060, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(1, 2, 1.5);
scene.add(sun);

let mixer = null, action = null, playing = false, speed = 1;
// All blocks drawn as ONE merged mesh (one draw call: a software rasteriser stays fluid at 1,000+
// blocks); the blocks' own meshes stay in the scene, hidden, for the animation and for picking.
// The merged vertices are re-baked from the blocks' world matrices whenever the time changes.
const merged = { mesh: null, parts: [] };  // parts: {id, geometry, offset, count}
const blocks = new Map();  // id → {object, material, info}
let parts = new Map();     // id → parts.json entry
let failureTime = new Map();
let blockForce = new Map();  // id → block_forces.json entry (mean_N, max_N, edges)
// interfaces.json drawn as one mesh of polygons (at the designed geometry, t = 0), shown in the
// 'interfaces' mode with the blocks translucent
const overlay = { mesh: null, byBlock: new Map(), data: null };

function resize() {
  if (!renderer) return;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);

function frameCamera(box) {
  const c = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  const r = Math.max(size.length() / 2, 1e-3);
  camera.near = r / 100, camera.far = r * 100;
  camera.position.copy(c).add(new THREE.Vector3(1, 0.75, 1.3).normalize().multiplyScalar(r * 2.4));
  camera.lookAt(c);
  camera.updateProjectionMatrix();
  if (controls) controls.target.copy(c), controls.update();
  // ground: a grid at the lowest point (supports stand on it)
  const grid = new THREE.GridHelper(r * 6, 24, 0x999999, 0xcccccc);
  grid.position.set(c.x, box.min.y - 1e-4, c.z);
  scene.add(grid);
}

// ---- colours -------------------------------------------------------------------------------
const palette = [0x4e79a7, 0xf28e2b, 0xe15759, 0x76b7b2, 0x59a14f, 0xedc948, 0xb07aa1, 0xff9da7, 0x9c755f, 0xbab0ac];
function ramp(t) { return new THREE.Color().setHSL(0.66 * (1 - Math.min(Math.max(t, 0), 1)), 0.75, 0.5); }
function info(id) { return Object.assign({}, blocks.get(id).info, parts.get(id) || {}); }
function colourOf(id, by, range) {
  const i = info(id);
  if (by === 'course' && i.course !== undefined) return new THREE.Color(palette[i.course % palette.length]);
  if (by === 'mass' && i.mass_kg !== undefined) return ramp((i.mass_kg - range.mass[0]) / Math.max(range.mass[1] - range.mass[0], 1e-12));
  if (by === 'supported') return new THREE.Color(i.supported ? 0xe15759 : 0xbab0ac);
  if (by === 'force') {
    const f = blockForce.get(id);
    if (!f) return new THREE.Color(0xd0d0d0);
    const l = Math.log(Math.max(f.mean_N, range.force[0])), lo = Math.log(range.force[0]), hi = Math.log(range.force[1]);
    return ramp((l - lo) / Math.max(hi - lo, 1e-12));
  }
  if (by === 'interfaces') return new THREE.Color(0xbab0ac);
  if (by === 'failure') {
    const t = failureTime.get(id);
    return t === undefined ? new THREE.Color(0xd0d0d0) : ramp((t - range.failure[0]) / Math.max(range.failure[1] - range.failure[0], 1e-9));
  }
  return new THREE.Color(0xc9b79c);
}
function buildMerged() {
  let vertices = 0, indices = 0;
  for (const [id, b] of blocks)
    b.object.traverse(o => {
      if (!o.isMesh) return;
      const g = o.geometry;
      merged.parts.push({ id, mesh: o, offset: vertices, count: g.attributes.position.count });
      vertices += g.attributes.position.count;
      indices += g.index ? g.index.count : g.attributes.position.count;
      o.visible = false;
    });
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * vertices), 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * vertices), 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * vertices), 3));
  const index = new Uint32Array(indices);
  let at = 0;
  for (const p of merged.parts) {
    const g = p.mesh.geometry;
    if (g.index) for (let i = 0; i < g.index.count; ++i) index[at++] = p.offset + g.index.getX(i);
    else for (let i = 0; i < p.count; ++i) index[at++] = p.offset + i;
    if (!g.attributes.normal) g.computeVertexNormals();
  }
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  merged.mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ vertexColors: true }));
  merged.mesh.frustumCulled = false;
  scene.add(merged.mesh);
  bake();
}
const _v = new THREE.Vector3(), _n = new THREE.Matrix3();
// Only blocks whose world matrix changed since the last bake are re-baked (a collapse moves few
// blocks in most frames; a block at rest costs one matrix comparison).
function bake() {
  if (!merged.mesh) return;
  scene.updateMatrixWorld(true);
  const pos = merged.mesh.geometry.attributes.position, nor = merged.mesh.geometry.attributes.normal;
  let changed = 0;
  const ranges = [];
  for (const p of merged.parts) {
    const m = p.mesh.matrixWorld, lp = p.mesh.geometry.attributes.position, ln = p.mesh.geometry.attributes.normal;
    if (p.baked && p.baked.equals(m)) continue;
    p.baked = (p.baked || new THREE.Matrix4()).copy(m);
    ++changed;
    ranges.push([3 * p.offset, 3 * p.count]);
    _n.getNormalMatrix(m);
    for (let i = 0; i < p.count; ++i) {
      _v.fromBufferAttribute(lp, i).applyMatrix4(m);
      pos.setXYZ(p.offset + i, _v.x, _v.y, _v.z);
      _v.fromBufferAttribute(ln, i).applyMatrix3(_n).normalize();
      nor.setXYZ(p.offset + i, _v.x, _v.y, _v.z);
    }
  }
  state.rebaked = changed;
  if (!changed) return;
  // a few blocks moved: upload their vertex ranges only; many: the whole buffers
  for (const a of [pos, nor]) {
    a.clearUpdateRanges();
    if (ranges.length <= 64) for (const [start, count] of ranges) a.addUpdateRange(start, count);
  }
  pos.needsUpdate = true;
  nor.needsUpdate = true;
}

function recolour() {
  const by = state.colourBy;
  const masses = [...blocks.keys()].map(id => info(id).mass_kg).filter(v => v !== undefined);
  const times = [...failureTime.values()];
  const forces = [...blockForce.values()].map(f => f.mean_N).filter(v => v > 0);
  const range = { mass: [Math.min(...masses), Math.max(...masses)], failure: [Math.min(...times), Math.max(...times)],
                  force: [Math.min(...forces), Math.max(...forces)] };
  if (merged.mesh) {
    const m = merged.mesh.material, see = by === 'interfaces';
    if (m.transparent !== see) { m.transparent = see; m.opacity = see ? 0.18 : 1; m.depthWrite = !see; m.needsUpdate = true; }
  }
  if (overlay.mesh) overlay.mesh.visible = by === 'interfaces';
  const colours = new Map();
  for (const id of blocks.keys()) {
    const c = colourOf(id, by, range);
    colours.set(id, state.selected === id ? c.lerp(new THREE.Color(0xffff00), 0.6) : c);
  }
  if (merged.mesh) {
    const col = merged.mesh.geometry.attributes.color;
    for (const p of merged.parts) {
      const c = colours.get(p.id);
      for (let i = 0; i < p.count; ++i) col.setXYZ(p.offset + i, c.r, c.g, c.b);
    }
    col.needsUpdate = true;
  }
  const legend = {
    course: 'colour: course (10 colours, repeating)', mass: `colour: mass ${fmt(range.mass[0])} (blue) … ${fmt(range.mass[1])} kg (red)`,
    supported: 'red: supported blocks',
    force: `colour: force through the block (thrust network of the fit), ${fmt(range.force[0])} N (blue) … ${fmt(range.force[1])} N (red), log scale`,
    interfaces: overlay.data ? `static LP (${overlay.data.load === 'none' ? 'self-weight' : overlay.data.load}, ${overlay.data.status}): ` +
      (overlay.data.forces_valid ? 'red hinge, orange sliding, white unloaded, blue compressed (darker: larger normal force); at t = 0'
                                 : 'no equilibrium: interfaces magenta') : '',
    failure: `colour: time a block first moves 1 % of the span, ${fmt(range.failure[0])} s (blue) … ${fmt(range.failure[1])} s (red); grey: never` };
  $('legend').textContent = legend[by] || '';
}

// failure order: the first time each animated block has moved 1 % of the model's span
function failureOrder(clip, span) {
  const out = new Map();
  for (const track of clip.tracks) {
    if (!track.name.endsWith('.position')) continue;
    const name = track.name.slice(0, -'.position'.length);
    const entry = [...blocks.entries()].find(([, b]) => b.object.name === name || b.object.uuid === name);
    if (!entry) continue;
    const v = track.values, t = track.times;
    for (let k = 0; k < t.length; ++k) {
      const dx = v[3 * k] - v[0], dy = v[3 * k + 1] - v[1], dz = v[3 * k + 2] - v[2];
      if (Math.sqrt(dx * dx + dy * dy + dz * dz) > 0.01 * span) { out.set(entry[0], t[k]); break; }
    }
  }
  return out;
}

// ---- static LP interfaces (interfaces.json, toolkit frame Z up → glTF (x, z, -y)) -----------
function buildInterfaces(data) {
  overlay.data = data;
  const list = data.interfaces || [];
  let tris = 0;
  for (const f of list) tris += Math.max(f.polygon.length - 2, 0);
  const pos = new Float32Array(9 * tris), col = new Float32Array(9 * tris);
  const normals = list.filter(f => f.state === 'compressed').map(f => f.normal_N).filter(v => v > 0);
  const lo = Math.log(Math.min(...normals)), hi = Math.log(Math.max(...normals));
  const counts = {};
  let at = 0;
  for (const f of list) {
    counts[f.state] = (counts[f.state] || 0) + 1;
    for (const id of [f.a, f.b]) if (id !== null && id !== undefined) {
      if (!overlay.byBlock.has(id)) overlay.byBlock.set(id, {});
      const c = overlay.byBlock.get(id); c[f.state] = (c[f.state] || 0) + 1;
    }
    let c;
    if (f.state === 'hinge') c = new THREE.Color(0xd62728);
    else if (f.state === 'sliding') c = new THREE.Color(0xff7f0e);
    else if (f.state === 'unloaded') c = new THREE.Color(0xffffff);
    else if (f.state === 'no_solution') c = new THREE.Color(0xc000c0);
    else c = new THREE.Color().setHSL(0.6, 0.8, 0.78 - 0.5 * (hi > lo ? (Math.log(f.normal_N) - lo) / (hi - lo) : 0.5));
    const P = f.polygon.map(p => [p[0], p[2], -p[1]]);
    for (let k = 1; k + 1 < P.length; ++k)
      for (const q of [P[0], P[k], P[k + 1]]) { pos.set(q, 3 * at); col.set([c.r, c.g, c.b], 3 * at); ++at; }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  overlay.mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }));
  overlay.mesh.visible = false;
  overlay.mesh.renderOrder = -1;  // drawn before the translucent blocks
  scene.add(overlay.mesh);
  state.interfaces = list.length;
  state.interfaceCounts = counts;
}

// ---- selection -----------------------------------------------------------------------------
const raycaster = new THREE.Raycaster();
function pick(clientX, clientY) {
  const r = canvas.getBoundingClientRect();
  const p = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(p, camera);
  const hits = raycaster.intersectObjects([...blocks.values()].map(b => b.object), true);
  select(hits.length ? blockOf(hits[0].object) : null);
}
function blockOf(o) {
  for (let x = o; x; x = x.parent) if (x.userData && x.userData.__block !== undefined) return x.userData.__block;
  return null;
}
function select(id) {
  state.selected = id;
  const el = $('selected');
  if (id === null || id === undefined) el.textContent = 'Click a block.';
  else {
    const i = info(id);
    const keys = ['id', 'name', 'course', 'mass_kg', 'volume_m3', 'neighbours', 'supported', 'convex', 'friction'];
    el.innerHTML = '<table>' + keys.filter(k => i[k] !== undefined).map(k => `<tr><td>${k}</td><td>${fmt(i[k])}</td></tr>`).join('') +
      (failureTime.has(id) ? `<tr><td>moves at</td><td>${fmt(failureTime.get(id))} s</td></tr>` : '') +
      (blockForce.has(id) ? `<tr><td>force (fit)</td><td>${fmt(blockForce.get(id).mean_N)} N mean, ${fmt(blockForce.get(id).max_N)} N max</td></tr>` : '') +
      (overlay.byBlock.has(id) ? `<tr><td>interfaces (LP)</td><td>${Object.entries(overlay.byBlock.get(id)).map(([k, n]) => `${n} ${k}`).join(', ')}</td></tr>` : '') +
      '</table>';
  }
  recolour();
}
canvas.addEventListener('click', e => pick(e.clientX, e.clientY));

// screen position of a block's centre (for tests and scripts)
state.screenOf = id => {
  const b = blocks.get(id);
  if (!b) return null;
  const box = new THREE.Box3().setFromObject(b.object);
  const v = box.getCenter(new THREE.Vector3()).project(camera);
  const r = canvas.getBoundingClientRect();
  return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height };
};

// ---- timeline ------------------------------------------------------------------------------
function setTime(t) {
  state.time = Math.min(Math.max(t, 0), state.animationDuration);
  if (mixer) mixer.setTime(state.time), bake();
  $('scrub').value = String(state.time);
  $('clock').textContent = `${state.time.toFixed(2)} / ${state.animationDuration.toFixed(2)} s`;
}
state.setTime = setTime;
state.setColour = by => { state.colourBy = by; $('colour').value = by; recolour(); };
$('play').addEventListener('click', () => { playing = !playing; $('play').textContent = playing ? 'pause' : 'play'; });
$('scrub').addEventListener('input', e => { playing = false; $('play').textContent = 'play'; setTime(Number(e.target.value)); });
$('speed').addEventListener('change', e => { speed = Number(e.target.value); });
$('colour').addEventListener('change', e => state.setColour(e.target.value));
state.setWide = on => { document.body.classList.toggle('wide', on); $('wide').textContent = on ? 'back to the model' : 'diagrams side by side'; };
$('wide').addEventListener('click', () => state.setWide(!document.body.classList.contains('wide')));

// ---- panels --------------------------------------------------------------------------------
function reportPanel(r) {
  const keys = ['scene', 'command', 'assembly', 'protocol', 'preset', 'blocks', 'unsupported_edges', 'max_relative_residual', 'max_angle_deg',
                'hausdorff', 'stable', 'max_displacement', 'collapse_load_factor', 'critical_tilt_factor', 'static_equilibrium',
                'static_load_factor', 'verdicts_agree', 'time_best_fit_s', 'time_simulation_s'];
  $('report').innerHTML = '<table>' + keys.filter(k => r[k] !== undefined && r[k] !== null).map(k => `<tr><td>${k}</td><td>${fmt(r[k])}</td></tr>`).join('') + '</table>';
}
// form.svg and force.svg draw edge k of Γ and its reciprocal edge k of Γ* as the k-th <line> of
// each file: hovering one highlights both.
const diagramLines = {};
function highlightEdge(k) {
  for (const lines of Object.values(diagramLines))
    lines.forEach((l, i) => l.classList.toggle('hl', i === k));
  state.highlightedEdge = k;
}
state.highlightEdge = highlightEdge;
async function diagramPanels(files) {
  const box = $('diagrams');
  for (const name of ['form.svg', 'force.svg', 'pattern.svg', 'equilibrium.svg']) {
    if (!files.includes(name)) continue;
    const fig = document.createElement('figure');
    fig.innerHTML = `<figcaption>${name}${name === 'form.svg' || name === 'force.svg' ? ' (hover an edge: its reciprocal lights up)' : ''}</figcaption>`;
    box.appendChild(fig);
    const text = await fileText(name);
    if (name === 'form.svg' || name === 'force.svg') {
      const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
      const svg = doc.documentElement;
      if (svg.nodeName !== 'svg') continue;
      svg.removeAttribute('width');
      svg.removeAttribute('height');
      svg.setAttribute('class', 'diagram');
      fig.appendChild(document.importNode(svg, true));
      const lines = [...fig.querySelectorAll('line')];
      diagramLines[name] = lines;
      state.diagramEdges = lines.length;
      lines.forEach((l, i) => l.addEventListener('mouseenter', () => highlightEdge(i)));
    } else {
      const img = document.createElement('img');
      img.alt = name;
      img.src = URL.createObjectURL(new Blob([text], { type: 'image/svg+xml' }));
      fig.appendChild(img);
    }
  }
}

// ---- load ----------------------------------------------------------------------------------
async function load() {
  const m = await manifest();
  state.files = m.files;
  $('title').textContent = m.title || 'masonry';
  if (m.files.includes('report.json')) reportPanel(JSON.parse(await fileText('report.json')));
  if (m.files.includes('parts.json')) {
    const p = JSON.parse(await fileText('parts.json'));
    parts = new Map((p.parts || []).map(x => [x.id, x]));
  }
  if (m.files.includes('block_forces.json')) {
    const f = JSON.parse(await fileText('block_forces.json'));
    blockForce = new Map((f.blocks || []).map(x => [x.id, x]));
  }
  await diagramPanels(m.files);
  const model = m.files.includes('collapse.glb') ? 'collapse.glb' : m.files.includes('blocks.glb') ? 'blocks.glb' : null;
  if (!model) throw new Error('no blocks.glb or collapse.glb in this folder');
  let gltf;
  try {
    gltf = await new GLTFLoader().parseAsync(await fileBuffer(model), '');
  } catch (e) {
    throw new Error(`${model}: the glTF loader says: ${e && e.message || e}`);
  }
  const root = gltf.scene;
  scene.add(root);
  // blocks: nodes carrying extras.id (collider and support nodes do not)
  root.traverse(o => {
    if (o.userData && o.userData.id !== undefined && !blocks.has(o.userData.id) && (o.isMesh || o.children.some(c => c.isMesh))) {
      o.userData.__block = o.userData.id;
      blocks.set(o.userData.id, { object: o, info: Object.assign({}, o.userData) });
    }
  });
  state.blocks = blocks.size;
  root.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(root);
  frameCamera(box);
  if (gltf.animations.length) {
    mixer = new THREE.AnimationMixer(root);
    action = mixer.clipAction(gltf.animations[0]);
    action.play();
    state.animationDuration = gltf.animations[0].duration;
    failureTime = failureOrder(gltf.animations[0], box.getSize(new THREE.Vector3()).length());
    $('scrub').max = String(state.animationDuration);
    $('scrub').step = String(state.animationDuration / 1000);
    $('timeline').style.display = 'flex';
  }
  const hasCourse = [...blocks.keys()].some(id => info(id).course !== undefined);
  state.colourBy = hasCourse ? 'course' : 'mass';
  $('colour').value = state.colourBy;
  for (const opt of $('colour').options) if (opt.value === 'course' && !hasCourse) opt.disabled = true;
  for (const opt of $('colour').options) if (opt.value === 'failure' && !mixer) opt.disabled = true;
  state.forceBlocks = [...blocks.keys()].filter(id => blockForce.has(id)).length;
  for (const opt of $('colour').options) if (opt.value === 'force' && !state.forceBlocks) opt.disabled = true;
  if (m.files.includes('interfaces.json')) buildInterfaces(JSON.parse(await fileText('interfaces.json')));
  for (const opt of $('colour').options) if (opt.value === 'interfaces' && !overlay.mesh) opt.disabled = true;
  buildMerged();
  setTime(0);
  resize();
  recolour();
  select(null);
  $('count').textContent = `${blocks.size} blocks${mixer ? `, ${state.animationDuration.toFixed(2)} s recorded` : ''} · ${model}`;
}

// ---- render loop, fps over the last second -------------------------------------------------
let last = performance.now(), frames = 0, windowStart = last;
function tick(now) {
  const dt = (now - last) / 1000;
  last = now;
  if (playing && mixer) {
    let t = state.time + dt * speed;
    if (t > state.animationDuration) t = 0;
    setTime(t);
  }
  if (renderer) renderer.render(scene, camera);
  ++frames;
  if (now - windowStart >= 1000) { state.fps = frames * 1000 / (now - windowStart); frames = 0; windowStart = now; $('fps').textContent = `${state.fps.toFixed(0)} fps`; }
  requestAnimationFrame(tick);
}

load().then(() => { state.ready = true; }, e => { showError(String(e && e.message || e)); state.ready = true; });
resize();
requestAnimationFrame(tick);
