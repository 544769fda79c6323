#!/usr/bin/env node
// The browser viewer (issue 17) in a real browser: `masonry view DIR --port 0` (or the file of
// `--export`) opened in Debian's headless Chromium through playwright-core.
//
// usage: node viewer_check.js MASONRY DIR [--export] [--expect-blocks N | --parts parts.json]
//                             [--expect-error TEXT] [--screenshot OUT.png] [--fps-seconds S]
//                             [--colour course|mass|supported|failure|force|interfaces] [--time FRACTION] [--diagram-shot OUT.png] [--play]
// (the last three set up the screenshot: colour mode, time as a fraction of the recording, and a
// picture of the diagram panel; --play measures fps while the recording plays)
// Checks: window.__viewer is ready without error; its block count is N (or parts.json's); with a
// recorded collapse the duration is > 0 and a scrubbed frame differs from frame 0; a click at a
// block's projected centre selects that block; the picture is not blank (luminance variance).
// With block_forces.json / interfaces.json in DIR: every block has its force, the interface
// count and the counts by state are the file's, and each of the two modes changes the picture.
// --expect-error: the page must instead show an error containing TEXT (malformed GLB).
// Prints ONE JSON line; exit 0 ok, 1 a check failed, 2 usage, 77 chromium / node_modules missing.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { spawn } = require('child_process');

const SKIP = 77;
const TIMEOUT_MS = Number(process.env.VIEWER_CHECK_TIMEOUT_MS) || 120000;
const args = process.argv.slice(2);
if (args.length < 2) { process.stderr.write('usage: node viewer_check.js MASONRY DIR [options]\n'); process.exit(2); }
const [masonry, dir] = args;
let exportMode = false, expectBlocks = null, partsFile = null, expectError = null, shotFile = null, fpsSeconds = 3;
let shotColour = null, shotTime = null, diagramShot = null, playFps = false;
for (let i = 2; i < args.length; ++i) {
  const a = args[i];
  if (a === '--export') exportMode = true;
  else if (a === '--expect-blocks') expectBlocks = Number(args[++i]);
  else if (a === '--parts') partsFile = args[++i];
  else if (a === '--expect-error') expectError = args[++i];
  else if (a === '--screenshot') shotFile = args[++i];
  else if (a === '--fps-seconds') fpsSeconds = Number(args[++i]);
  else if (a === '--colour') shotColour = args[++i];
  else if (a === '--time') shotTime = Number(args[++i]);
  else if (a === '--diagram-shot') diagramShot = args[++i];
  else if (a === '--play') playFps = true;
  else { process.stderr.write(`viewer_check: unknown option ${a}\n`); process.exit(2); }
}
if (partsFile) expectBlocks = JSON.parse(fs.readFileSync(partsFile, 'utf8')).parts.length;

const result = { ok: false, dir, mode: exportMode ? 'export' : 'served', checks: [] };
const failures = [];
function check(cond, what) { result.checks.push(what); if (!cond) failures.push(what); }
function finish(code) { process.stdout.write(JSON.stringify(result) + '\n'); process.exit(code); }
function skip(reason) { process.stderr.write(`SKIP: ${reason}\n`); process.exit(SKIP); }

const chromiumPath = (process.env.CHROMIUM_PATH ? [process.env.CHROMIUM_PATH] : ['/usr/lib/chromium/chromium', '/usr/bin/chromium'])
  .find(p => fs.existsSync(p));
if (!chromiumPath) skip('no chromium (apt-get install --no-install-recommends chromium)');
let chromium;
try { ({ chromium } = require(path.join(__dirname, 'node_modules', 'playwright-core'))); }
catch (e) { skip('no playwright-core in tests/web/node_modules (npm ci in tests/web)'); }

let server = null, browser = null;
async function shutdown() {
  if (browser) await browser.close().catch(() => {});
  if (server) server.kill('SIGINT');
}
const watchdog = setTimeout(async () => { result.error = `timed out after ${TIMEOUT_MS / 1000} s`; await shutdown(); finish(1); }, TIMEOUT_MS);

// `masonry view DIR --port 0`: the URL is on its first stdout line
function serve() {
  return new Promise((resolve, reject) => {
    server = spawn(masonry, ['view', dir, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    server.stdout.on('data', d => { out += d; const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//); if (m) resolve(m[0]); });
    server.stderr.on('data', d => { err += d; });
    server.on('exit', code => reject(new Error(`masonry view exited ${code}: ${err.trim()}`)));
  });
}

function exportPage() {
  const file = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'masonry-view-')), 'page.html');
  return new Promise((resolve, reject) => {
    const p = spawn(masonry, ['view', dir, '--export', file], { stdio: ['ignore', 'ignore', 'pipe'] });
    let err = '';
    p.stderr.on('data', d => { err += d; });
    p.on('exit', code => code === 0 ? resolve('file://' + file) : reject(new Error(`masonry view --export exited ${code}: ${err.trim()}`)));
  });
}

// luminance variance of what the canvas shows, and a coarse fingerprint to compare frames
async function picture(page) {
  return page.evaluate(() => new Promise(res => requestAnimationFrame(() => requestAnimationFrame(() => {
    const c = document.getElementById('canvas');
    const cv = document.createElement('canvas'); cv.width = c.width; cv.height = c.height;
    const ctx = cv.getContext('2d'); ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let n = 0, s = 0, s2 = 0; const grey = [];
    for (let i = 0; i < d.length; i += 4) { const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2]; n++; s += y; s2 += y * y; grey.push(y); }
    const m = s / n;
    res({ variance: s2 / n - m * m, grey });
  }))));
}

(async () => {
  const url = exportMode ? await exportPage() : await serve();
  result.url = url;
  browser = await chromium.launch({
    executablePath: chromiumPath, headless: true, timeout: TIMEOUT_MS,
    args: ['--no-sandbox', '--headless=new', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
           '--disable-dev-shm-usage', '--no-first-run', '--no-default-browser-check', '--allow-file-access-from-files'],
  });
  const page = await browser.newPage({ viewport: { width: 960, height: 640 } });
  const consoleErrors = [];
  page.on('pageerror', e => consoleErrors.push(String(e)));
  await page.goto(url, { timeout: TIMEOUT_MS });
  await page.waitForFunction(() => window.__viewer && window.__viewer.ready, null, { timeout: TIMEOUT_MS });
  const v = await page.evaluate(() => ({ blocks: window.__viewer.blocks, duration: window.__viewer.animationDuration, error: window.__viewer.error,
                                         shown: getComputedStyle(document.getElementById('error')).display !== 'none',
                                         text: document.getElementById('error').textContent }));
  Object.assign(result, { blocks: v.blocks, animationDuration: v.duration, error: v.error });
  if (expectError !== null) {
    check(v.error && v.error.includes(expectError) && v.shown && v.text.includes(expectError), `the page shows an error containing '${expectError}'`);
  } else {
    check(!v.error, `no error (${v.error})`);
    check(consoleErrors.length === 0, `no page errors (${consoleErrors.slice(0, 2).join('; ')})`);
    if (expectBlocks !== null) check(v.blocks === expectBlocks, `${expectBlocks} blocks (viewer: ${v.blocks})`);
    check(v.blocks > 0, 'some blocks');
    const p0 = await picture(page);
    result.pixel_variance = p0.variance;
    check(p0.variance > 20, `not blank (luminance variance ${p0.variance.toFixed(1)})`);
    // a click at the projected centre of the blocks nearest the camera selects that block
    const candidates = await page.evaluate(() => {
      const v = window.__viewer, out = [];
      for (let id = 0; id < v.blocks; ++id) { const s = v.screenOf(id); if (s) out.push({ id, ...s }); }
      return out;
    });
    const r = await page.evaluate(() => { const b = document.getElementById('canvas').getBoundingClientRect(); return { x: b.left, y: b.top, w: b.width, h: b.height }; });
    const inside = candidates.filter(c => c.x > r.x + 5 && c.x < r.x + r.w - 5 && c.y > r.y + 5 && c.y < r.y + r.h - 5);
    let picked = null;
    for (const c of inside.slice(0, 400).sort((a, b) => a.id - b.id).filter((_, i) => i % Math.max(1, Math.floor(inside.length / 12)) === 0)) {
      await page.mouse.click(c.x, c.y);
      const sel = await page.evaluate(() => window.__viewer.selected);
      if (sel === c.id) { picked = c.id; break; }
    }
    result.picked = picked;
    check(picked !== null, 'a click at a block\'s projected centre selects it');
    if (picked !== null) {
      const panel = await page.evaluate(() => document.getElementById('selected').textContent);
      check(panel.includes('mass_kg'), 'the block panel shows its mass');
    }
    if (v.duration > 0) {
      await page.evaluate(() => window.__viewer.setTime(0));
      const a = await picture(page);
      await page.evaluate(() => window.__viewer.setTime(window.__viewer.animationDuration * 0.95));
      const b = await picture(page);
      let changed = 0;
      for (let i = 0; i < a.grey.length; ++i) if (Math.abs(a.grey[i] - b.grey[i]) > 12) ++changed;
      result.scrub_changed_pixels = changed;
      check(changed >= 100, `a scrubbed frame differs from frame 0 (${changed} pixels changed by > 12 levels)`);
      await page.evaluate(() => window.__viewer.setColour('failure'));
    }
    // the fit's force through each block, and the static LP per interface
    const course = await (async () => { await page.evaluate(() => window.__viewer.setColour('course')); return picture(page); })();
    const differs = (a, b) => { let n = 0; for (let i = 0; i < a.grey.length; ++i) if (Math.abs(a.grey[i] - b.grey[i]) > 12) ++n; return n; };
    const forcesFile = path.join(dir, 'block_forces.json');
    if (fs.existsSync(forcesFile)) {
      const f = JSON.parse(fs.readFileSync(forcesFile, 'utf8'));
      const n = await page.evaluate(() => window.__viewer.forceBlocks);
      check(n === v.blocks && f.blocks.length === v.blocks, `every block has its force through it (${n} of ${v.blocks}; file ${f.blocks.length})`);
      await page.evaluate(() => window.__viewer.setColour('force'));
      const changed = differs(course, await picture(page));
      result.force_changed_pixels = changed;
      check(changed >= 100, `colouring by force changes the picture (${changed} pixels)`);
    }
    const ifFile = path.join(dir, 'interfaces.json');
    if (fs.existsSync(ifFile)) {
      const f = JSON.parse(fs.readFileSync(ifFile, 'utf8'));
      const w = await page.evaluate(() => ({ n: window.__viewer.interfaces, counts: window.__viewer.interfaceCounts }));
      const want = {};
      for (const x of f.interfaces) want[x.state] = (want[x.state] || 0) + 1;
      result.interface_counts = w.counts;
      check(w.n === f.interfaces.length && w.n > 0, `${f.interfaces.length} interfaces drawn (viewer: ${w.n})`);
      check(JSON.stringify(Object.entries(w.counts || {}).sort()) === JSON.stringify(Object.entries(want).sort()),
            `interface states as in the file (${JSON.stringify(want)})`);
      await page.evaluate(() => window.__viewer.setColour('interfaces'));
      const changed = differs(course, await picture(page));
      result.interfaces_changed_pixels = changed;
      check(changed >= 100, `the interface view changes the picture (${changed} pixels)`);
    }
    await page.evaluate(() => window.__viewer.setColour('course'));
    // reciprocal diagrams: hovering edge k of the form diagram lights edge k of the force diagram
    const d = await page.evaluate(() => {
      const figs = [...document.querySelectorAll('#diagrams figure')];
      const lines = name => { const f = figs.find(x => x.querySelector('figcaption').textContent.startsWith(name)); return f ? [...f.querySelectorAll('line')] : null; };
      const form = lines('form.svg'), force = lines('force.svg');
      if (!form || !force) return null;
      const k = Math.floor(form.length / 2);
      form[k].dispatchEvent(new MouseEvent('mouseenter'));
      return { form: form.length, force: force.length, k, lit: force.map((l, i) => l.classList.contains('hl') ? i : -1).filter(i => i >= 0) };
    });
    if (d) {
      result.diagrams = d;
      check(d.form === d.force && d.form > 0, `form and force diagrams have the same edge count (${d.form}, ${d.force})`);
      check(d.lit.length === 1 && d.lit[0] === d.k, `hovering form edge ${d.k} lights force edge ${d.k} only (lit: ${d.lit.slice(0, 3)})`);
    }
    if (playFps && v.duration > 0) await page.click('#play');
    await page.waitForTimeout(fpsSeconds * 1000);
    result.fps = await page.evaluate(() => window.__viewer.fps);
    result.fps_while = playFps && v.duration > 0 ? 'playing' : 'still';
    if (shotColour) await page.evaluate(c => window.__viewer.setColour(c), shotColour);
    if (shotTime !== null) await page.evaluate(f => window.__viewer.setTime(f * window.__viewer.animationDuration), shotTime);
    await picture(page);
    if (shotFile) await page.screenshot({ path: shotFile });
    if (diagramShot) {
      await page.evaluate(() => { window.__viewer.setWide(true); window.__viewer.highlightEdge(Math.floor(window.__viewer.diagramEdges / 3)); });
      await page.screenshot({ path: diagramShot });
    }
  }
  clearTimeout(watchdog);
  await shutdown();
  result.failures = failures;
  result.ok = failures.length === 0;
  finish(result.ok ? 0 : 1);
})().catch(async e => { result.error = String(e && e.message || e); clearTimeout(watchdog); await shutdown(); finish(1); });
