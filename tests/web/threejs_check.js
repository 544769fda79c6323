#!/usr/bin/env node
// Loads a GLB the way a real web client does: three.js GLTFLoader in headless Chromium (Debian's
// package, driven by playwright-core), served from a throw-away http server on 127.0.0.1 (no CDN).
//
// usage: node threejs_check.js FILE.glb [--parts parts.json] [--expect-up-y] [--screenshot OUT.png]
//
// Prints ONE JSON line on stdout:
//   ok, error, nodes (mesh nodes), names, extras_ids, bbox {min,max} (world, Box3.setFromObject),
//   size {x,y,z}, animations [{name,duration,tracks}], webgl, gl_renderer, rendered, pixel_variance,
//   (--parts) ids_match, parts, first_mismatch, (--expect-up-y) upright, up {...}.
// Exit: 0 ok, 1 a check failed, 2 usage, 77 chromium / node_modules missing (ctest SKIP_RETURN_CODE).
// Env: CHROMIUM_PATH (default /usr/lib/chromium/chromium), THREEJS_CHECK_TIMEOUT_MS (30000),
//      THREEJS_CHECK_ARGS (extra chromium flags, e.g. --disable-webgl to try the no-WebGL path).
// A missing WebGL is reported (webgl: false, webgl_error) and does not fail the check; a blank
// frame does (pixel_variance <= 1).
//
// Upright (glTF is +Y up): the structure rises from its supports along +Y (see checkUp; up.rise gives
// the rise along each axis, so a file written Z-up shows where its up is).
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');

const SKIP = 77;
const TIMEOUT_MS = Number(process.env.THREEJS_CHECK_TIMEOUT_MS) || 30000;
const EXTRA_ARGS = (process.env.THREEJS_CHECK_ARGS || '').split(/\s+/).filter(Boolean);  // debugging: more chromium flags

function usage(msg) {
  if (msg) process.stderr.write(`threejs_check: ${msg}\n`);
  process.stderr.write('usage: node threejs_check.js FILE.glb [--parts parts.json] [--expect-up-y] [--screenshot OUT.png]\n');
  process.exit(2);
}

const args = process.argv.slice(2);
let glb = null, partsFile = null, expectUpY = false, shotFile = null;
for (let i = 0; i < args.length; ++i) {
  const a = args[i];
  if (a === '--parts') { partsFile = args[++i]; if (!partsFile) usage('--parts needs a file'); }
  else if (a === '--expect-up-y') expectUpY = true;
  else if (a === '--screenshot') { shotFile = args[++i]; if (!shotFile) usage('--screenshot needs a file'); }
  else if (a === '-h' || a === '--help') usage();
  else if (a.startsWith('--')) usage(`unknown option ${a}`);
  else if (glb) usage('one GLB at a time');
  else glb = a;
}
if (!glb) usage('no GLB given');

const result = { ok: false, error: null, file: glb };
function finish(code) {
  process.stdout.write(JSON.stringify(result) + '\n');
  process.exit(code);
}
function skip(reason) {
  process.stderr.write(`SKIP: ${reason}\n`);
  process.exit(SKIP);
}

// --- environment: chromium binary, playwright-core, three --------------------------------------
// The real binary, not Debian's /usr/bin/chromium shell wrapper (which adds flags of its own);
// CHROMIUM_PATH overrides.
const chromiumPath = (process.env.CHROMIUM_PATH ? [process.env.CHROMIUM_PATH] : ['/usr/lib/chromium/chromium', '/usr/bin/chromium'])
  .find(p => fs.existsSync(p));
if (!chromiumPath) skip(`no chromium at ${process.env.CHROMIUM_PATH || '/usr/lib/chromium/chromium'} (apt-get install --no-install-recommends chromium)`);
const modules = path.join(__dirname, 'node_modules');
const threeDir = path.join(modules, 'three');
if (!fs.existsSync(path.join(threeDir, 'build', 'three.module.js')) ||
    !fs.existsSync(path.join(threeDir, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')))
  skip(`no three in ${modules} (npm ci in tests/web)`);
let chromium;
try { ({ chromium } = require(path.join(modules, 'playwright-core'))); }
catch (e) { skip(`no playwright-core in ${modules} (npm ci in tests/web)`); }

if (!fs.existsSync(glb)) { result.error = `no such file: ${glb}`; finish(1); }
let parts = null;
if (partsFile) {
  try { parts = JSON.parse(fs.readFileSync(partsFile, 'utf8')).parts; if (!Array.isArray(parts)) throw new Error('no "parts" array'); }
  catch (e) { result.error = `bad parts file ${partsFile}: ${e.message}`; finish(1); }
}

// --- the page ----------------------------------------------------------------------------------
const PAGE = `<!doctype html>
<html><head><meta charset="utf-8"><title>threejs_check</title>
<style>html,body{margin:0;background:#fff}canvas{display:block}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><canvas id="c" width="512" height="512" style="width:512px;height:512px"></canvas>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
const r = { three: THREE.REVISION };
const v3 = v => [v.x, v.y, v.z];
try {
  const gltf = await new GLTFLoader().loadAsync('/model.glb');
  const scene = gltf.scene;
  scene.updateMatrixWorld(true);
  const json = gltf.parser.json, assoc = gltf.parser.associations;
  const meshNodes = [];
  const seen = new Set();
  scene.traverse(o => {
    const a = assoc.get(o);
    if (a && a.nodes !== undefined && json.nodes[a.nodes].mesh !== undefined && !seen.has(o)) { seen.add(o); meshNodes.push([a.nodes, o]); }
  });
  meshNodes.sort((p, q) => p[0] - q[0]);
  r.nodes = meshNodes.length;
  r.names = meshNodes.map(([, o]) => o.name);
  r.extras_ids = meshNodes.filter(([, o]) => o.userData && o.userData.id !== undefined).map(([, o]) => o.userData.id);
  r.node_info = meshNodes.map(([, o]) => {
    const b = new THREE.Box3().setFromObject(o, true);
    return { name: o.name, id: o.userData ? o.userData.id : undefined,
             supported: o.userData ? o.userData.supported : undefined, min: v3(b.min), max: v3(b.max) };
  });
  const box = new THREE.Box3().setFromObject(scene, true);
  r.bbox = { min: v3(box.min), max: v3(box.max) };
  const size = box.getSize(new THREE.Vector3());
  r.size = { x: size.x, y: size.y, z: size.z };
  r.animations = gltf.animations.map(a => ({ name: a.name, duration: a.duration, tracks: a.tracks.length }));
  r.loaded = true;
  // one frame
  try {
    const canvas = document.getElementById('c');
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    const gl = renderer.getContext();
    const dbg = gl.getExtension('WEBGL_debug_renderer_info');
    r.webgl = true;
    r.gl_renderer = dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    renderer.setSize(512, 512, false);
    renderer.setClearColor(0xffffff, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0); sun.position.set(1, 2, 1.5); scene.add(sun);
    const c = box.getCenter(new THREE.Vector3());
    const radius = Math.max(size.length() / 2, 1e-3);
    const cam = new THREE.PerspectiveCamera(40, 1, radius / 100, radius * 100);
    cam.position.copy(c).add(new THREE.Vector3(1, 0.8, 1.2).normalize().multiplyScalar(radius * 2.6));
    cam.lookAt(c);
    renderer.render(scene, cam);
    r.triangles = renderer.info.render.triangles;
    r.rendered = true;
  } catch (e) { r.webgl = false; r.rendered = false; r.webgl_error = String(e && e.message || e); }
} catch (e) { r.loaded = false; r.error = 'GLTFLoader: ' + String(e && e.message || e); }
window.__result = r;
// Screenshot statistics, decoded by the browser: luminance variance (0..255^2) and the share of
// pixels that differ from the white clear colour.
window.__stats = async (b64) => {
  const img = new Image(); img.src = 'data:image/png;base64,' + b64; await img.decode();
  const cv = document.createElement('canvas'); cv.width = img.width; cv.height = img.height;
  const ctx = cv.getContext('2d'); ctx.drawImage(img, 0, 0);
  const d = ctx.getImageData(0, 0, img.width, img.height).data;
  let n = 0, s = 0, s2 = 0, fg = 0;
  for (let i = 0; i < d.length; i += 4) {
    const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
    n++; s += y; s2 += y * y; if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) fg++;
  }
  const m = s / n;
  return { variance: s2 / n - m * m, covered: fg / n, width: img.width, height: img.height };
};
</script></body></html>`;

// --- static server -----------------------------------------------------------------------------
const TYPES = { '.js': 'text/javascript', '.mjs': 'text/javascript', '.json': 'application/json' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split('?')[0]);
  const send = (code, type, body) => { res.writeHead(code, { 'Content-Type': type, 'Cache-Control': 'no-store' }); res.end(body); };
  if (url === '/' || url === '/index.html') return send(200, 'text/html; charset=utf-8', PAGE);
  if (url === '/favicon.ico') return send(204, 'image/x-icon', '');
  if (url === '/model.glb') return fs.readFile(glb, (err, b) => err ? send(500, 'text/plain', String(err)) : send(200, 'model/gltf-binary', b));
  if (url.startsWith('/three/')) {
    const file = path.resolve(threeDir, '.' + url.slice('/three'.length));
    if (!file.startsWith(threeDir + path.sep)) return send(403, 'text/plain', 'forbidden');
    return fs.readFile(file, (err, b) => err ? send(404, 'text/plain', 'not found')
                                             : send(200, TYPES[path.extname(file)] || 'application/octet-stream', b));
  }
  send(404, 'text/plain', 'not found');
});

// --- checks on what the page saw ---------------------------------------------------------------
function checkParts(r) {
  const byId = new Map();
  const dup = [];
  for (const n of r.node_info) if (n.id !== undefined) { if (byId.has(n.id)) dup.push(n.id); byId.set(n.id, n); }
  result.parts = parts.length;
  result.ids_match = true;
  for (const p of parts) {
    const n = byId.get(p.id);
    if (!n || n.name !== p.name) {
      result.ids_match = false;
      result.first_mismatch = { id: p.id, expected_name: p.name, got: n ? n.name : 'no node with userData.id' };
      break;
    }
  }
  if (result.ids_match && dup.length) { result.ids_match = false; result.first_mismatch = { id: dup[0], got: 'duplicate userData.id' }; }
}

function checkUp(r, parts) {
  // Upright = the structure rises from its supports along +Y: the mean centre of the unsupported
  // blocks lies above that of the supported ones along Y, and Y is the axis of the largest such
  // rise (a file written Z-up rises along Z). The supported flag is the node's extras.supported
  // or, for files without it (collapse.glb), parts.json's by id. No ground height is assumed: a
  // user's surface may meet its supports anywhere.
  const supportedById = new Map((parts || []).map(p => [p.id, p.supported]));
  const flag = n => n.supported !== undefined ? n.supported : (n.id !== undefined ? supportedById.get(n.id) : undefined);
  const sup = r.node_info.filter(n => flag(n) === true), free = r.node_info.filter(n => flag(n) === false);
  const centre = n => [0, 1, 2].map(k => 0.5 * (n.min[k] + n.max[k]));
  const mean = list => [0, 1, 2].map(k => list.reduce((s, n) => s + centre(n)[k], 0) / list.length);
  const up = { supported_nodes: sup.length, unsupported_nodes: free.length };
  const why = [];
  if (!sup.length || !free.length) {
    why.push('no supported/unsupported flags to tell the up axis (extras.supported or --parts)');
  } else {
    const ms = mean(sup), mf = mean(free);
    const rise = [0, 1, 2].map(k => mf[k] - ms[k]);
    up.rise = { x: rise[0], y: rise[1], z: rise[2] };
    if (!(rise[1] > 0)) why.push(`the unsupported blocks are not above the supported ones along +Y (rise ${rise[1].toFixed(4)})`);
    else if (Math.abs(rise[0]) > rise[1] || Math.abs(rise[2]) > rise[1])
      why.push(`the structure rises more along ${Math.abs(rise[0]) > Math.abs(rise[2]) ? 'X' : 'Z'} than along Y`);
  }
  result.upright = why.length === 0;
  if (why.length) up.reason = why.join('; ');
  result.up = up;
}

// --- run ---------------------------------------------------------------------------------------
let browser = null;
let done = false;
async function shutdown() {
  if (browser) { const b = browser; browser = null; await b.close().catch(() => {}); }
  server.close();
}
const watchdog = setTimeout(async () => {
  if (done) return;
  done = true;
  result.error = `timed out after ${TIMEOUT_MS / 1000} s`;
  const pid = browser && browser.process && browser.process() && browser.process().pid;
  await Promise.race([shutdown(), new Promise(r => setTimeout(r, 3000))]);
  if (pid) { try { process.kill(pid, 'SIGKILL'); } catch (e) {} }
  finish(1);
}, TIMEOUT_MS);

(async () => {
  await new Promise((res, rej) => { server.once('error', rej); server.listen(0, '127.0.0.1', res); });
  const port = server.address().port;
  result.chromium = chromiumPath;
  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    timeout: TIMEOUT_MS,
    // no GPU here: WebGL through ANGLE on SwiftShader (software Vulkan shipped in Debian's chromium);
    // --enable-unsafe-swiftshader is needed since Chromium 137 for the software WebGL fallback.
    args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', '--disable-dev-shm-usage', '--no-first-run', '--no-default-browser-check',
           ...EXTRA_ARGS],
  });
  const page = await browser.newPage({ viewport: { width: 512, height: 512 } });
  const consoleErrors = [];
  page.on('console', m => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', e => consoleErrors.push(String(e)));
  await page.goto(`http://127.0.0.1:${port}/`, { timeout: TIMEOUT_MS });
  await page.waitForFunction(() => window.__result !== undefined, null, { timeout: TIMEOUT_MS });
  const r = await page.evaluate(() => window.__result);
  Object.assign(result, { three: r.three, loaded: r.loaded });
  if (!r.loaded) {
    result.error = r.error || (consoleErrors[0] ?? 'page did not load the GLB');
  } else {
    for (const k of ['nodes', 'names', 'extras_ids', 'bbox', 'size', 'animations', 'webgl', 'gl_renderer', 'webgl_error', 'rendered', 'triangles'])
      if (r[k] !== undefined) result[k] = r[k];
    if (r.rendered) {
      const png = await page.locator('#c').screenshot({ timeout: TIMEOUT_MS });
      if (shotFile) fs.writeFileSync(shotFile, png);
      const st = await page.evaluate(b64 => window.__stats(b64), png.toString('base64'));
      result.pixel_variance = Number(st.variance.toFixed(2));
      result.covered = Number(st.covered.toFixed(4));
    }
    const failures = [];
    if (r.nodes === 0) failures.push('no mesh nodes');
    if (r.rendered && !(result.pixel_variance > 1)) failures.push('rendered frame is blank');
    if (parts) { checkParts(r); if (!result.ids_match) failures.push('part ids/names do not match the nodes'); }
    if (expectUpY) { checkUp(r, parts); if (!result.upright) failures.push('not an upright (+Y up) structure: ' + result.up.reason); }
    if (consoleErrors.length) result.console_errors = consoleErrors.slice(0, 5);
    result.ok = failures.length === 0;
    if (failures.length) result.error = failures.join('; ');
  }
})().catch(e => { if (!done) { result.ok = false; result.error = String(e && e.message || e).split('\n')[0]; } })
  .then(async () => {
    if (done) return;
    done = true;
    clearTimeout(watchdog);
    await shutdown();
    finish(result.ok ? 0 : 1);
  });
