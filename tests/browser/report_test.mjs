// The report in a real browser: headless Chromium (through playwright-core) opens report.html from file://
// and checks what a person would look at.
//
//   node tests/browser/report_test.mjs REPORT.html SUMMARY.json SCREENSHOT.png     (run from report/)
//
// Checks: no console errors and no request that leaves the file; the 3D canvas draws the robot where the
// camera sees it; the slider moves the replay (pixels change) and the plots' cursor; a click on a plot
// moves the replay there; play advances time; the plots hold the run's data (their extremes equal
// summary.json's); the summary table has every summary key; the region badge follows the frames. Saves a
// screenshot. Exits 1 with the failed checks listed.
import { createRequire } from 'node:module';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [reportArg, summaryArg, screenshotArg] = process.argv.slice(2);
if (!reportArg || !summaryArg || !screenshotArg) {
  console.error('usage: node tests/browser/report_test.mjs REPORT.html SUMMARY.json SCREENSHOT.png (from report/)');
  process.exit(2);
}
// playwright-core is one of the viewer's npm packages (report/node_modules): resolve it from the cwd.
const require = createRequire(join(process.cwd(), 'package.json'));
const { chromium } = require('playwright-core');

const summary = JSON.parse(readFileSync(summaryArg, 'utf8'));
const url = pathToFileURL(resolve(reportArg)).href;
const chromiumPath = process.env.RISKSPACE_CHROMIUM || '/usr/bin/chromium';

// A run folder's CSV (numbers, no quoted fields): column(name) -> numbers (NaN where empty).
function readCsv(path) {
  const lines = readFileSync(path, 'utf8').split('\n').filter((l) => l.length);
  const header = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(','));
  return {
    rows: rows.length,
    column(name) {
      const c = header.indexOf(name);
      if (c < 0) throw new Error(`${path}: no column ${name}`);
      return rows.map((r) => (r[c] === '' ? NaN : Number(r[c])));
    },
  };
}

// The SSM margin is plotted when some person was visible (a finite margin in timeseries.csv).
const ssmPlotted = readCsv(join(dirname(resolve(summaryArg)), 'timeseries.csv')).column('ssm_margin').some(Number.isFinite);
const plotCount = ssmPlotted ? 6 : 5;

const failures = [];
let checks = 0;
function check(ok, what, detail = '') {
  ++checks;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${detail ? ` — ${detail}` : ''}`);
  if (!ok) failures.push(what);
}

const profile = mkdtempSync(join(tmpdir(), 'riskspace-report-test-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: chromiumPath,
  headless: true,
  viewport: { width: 1400, height: 1000 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--enable-unsafe-swiftshader'],
});
try {
  const page = context.pages()[0] || (await context.newPage());
  const consoleErrors = [];
  const foreign = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) foreign.push(r.url()); });

  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => document.body.dataset.ready === '1' || document.body.dataset.ready === 'error', null, { timeout: 30000 });
  const ready = await page.evaluate(() => document.body.dataset.ready);
  check(ready === '1', 'the viewer starts', `data-ready=${ready}`);
  if (ready !== '1') throw new Error('the viewer did not start');
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

  // ---- the 3D view draws the robot where the camera sees it ----
  // Projects the centre of every visible robot body with the viewer's camera and samples the canvas there.
  const robotPixels = () => page.evaluate(() => {
    const R = window.riskspaceReport;
    const rep = R.replay;
    const canvas = R.renderer.domElement;
    rep.render();
    const w = canvas.width;
    const h = canvas.height;
    const c2 = document.createElement('canvas');
    c2.width = w;
    c2.height = h;
    const g = c2.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const img = g.getImageData(0, 0, w, h).data;
    const bg = [0x1b, 0x1f, 0x26];
    const differs = (x, y) => {
      const o = (y * w + x) * 4;
      return Math.abs(img[o] - bg[0]) + Math.abs(img[o + 1] - bg[1]) + Math.abs(img[o + 2] - bg[2]) > 30;
    };
    rep.camera.updateMatrixWorld();
    const P = rep.camera.projectionMatrix.elements;
    const V = rep.camera.matrixWorldInverse.elements;
    const mul = (M, v) => [0, 1, 2, 3].map((r) => M[r] * v[0] + M[4 + r] * v[1] + M[8 + r] * v[2] + M[12 + r] * v[3]);
    const f = R.data.frames;
    const B = R.data.bodies.length;
    const k = R.frameIndex();
    let seen = 0;
    let drawn = 0;
    let x0 = w;
    let x1 = 0;
    let y0 = h;
    let y1 = 0;
    R.data.bodies.forEach((body, i) => {
      if (body.group !== 'robot' || (f.visible && !f.visible[k * B + i])) return;
      const o = (k * B + i) * 3;
      const p = [0.5 * (f.a[o] + f.b[o]), 0.5 * (f.a[o + 1] + f.b[o + 1]), 0.5 * (f.a[o + 2] + f.b[o + 2]), 1];
      const c = mul(P, mul(V, p));
      if (c[3] <= 0) return;
      const x = Math.round((0.5 + 0.5 * c[0] / c[3]) * w);
      const y = Math.round((0.5 - 0.5 * c[1] / c[3]) * h);
      if (x < 1 || y < 1 || x >= w - 1 || y >= h - 1) return;
      ++seen;
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      let n = 0;
      for (let dy = -1; dy <= 1; ++dy) for (let dx = -1; dx <= 1; ++dx) n += differs(x + dx, y + dy) ? 1 : 0;
      if (n >= 7) ++drawn;
    });
    let box = 0;
    let boxDrawn = 0;
    for (let y = y0; y <= y1; ++y) for (let x = x0; x <= x1; ++x) { ++box; boxDrawn += differs(x, y) ? 1 : 0; }
    let all = 0;
    for (let y = 0; y < h; y += 2) for (let x = 0; x < w; x += 2) all += differs(x, y) ? 1 : 0;
    const robots = R.data.bodies.filter((b) => b.group === 'robot').length;
    return { robots, seen, drawn, boxFraction: box ? boxDrawn / box : 0, allFraction: all / (Math.ceil(w / 2) * Math.ceil(h / 2)), w, h };
  });
  const px = await robotPixels();
  check(px.robots > 0 && px.seen === px.robots, 'the view starts framed on the robot (every robot body in view)', `${px.seen} of ${px.robots} robot bodies in the ${px.w}×${px.h} canvas`);
  check(px.drawn >= Math.max(1, Math.ceil(0.8 * px.seen)), 'the robot is drawn where its bodies project', `${px.drawn} of ${px.seen} body centres drawn`);
  check(px.boxFraction > 0.2 && px.allFraction < 0.9, 'non-background pixels in the robot\'s region', `${(100 * px.boxFraction).toFixed(1)} % of the robot's box, ${(100 * px.allFraction).toFixed(1)} % of the canvas`);

  // ---- the slider moves the replay and the plots' cursor ----
  const canvasHash = () => page.evaluate(() => {
    const R = window.riskspaceReport;
    R.replay.render();
    const c = R.renderer.domElement;
    const c2 = document.createElement('canvas');
    c2.width = c.width;
    c2.height = c.height;
    const g = c2.getContext('2d');
    g.drawImage(c, 0, 0);
    return Array.from(g.getImageData(0, 0, c.width, c.height).data.filter((_, i) => i % 4 !== 3));
  });
  const cursorState = () => page.evaluate(() => {
    const R = window.riskspaceReport;
    const out = {};
    for (const [name, u] of Object.entries(R.plots)) {
      const el = u.over.querySelector('.rs-time-cursor');
      out[name] = { left: parseFloat(el.style.left), expected: u.valToPos(R.getTime(), 'x'), shown: el.style.display !== 'none' };
    }
    return out;
  });
  const before = { time: await page.evaluate(() => window.riskspaceReport.getTime()), frame: await page.evaluate(() => window.riskspaceReport.frameIndex()), pixels: await canvasHash(), cursor: await cursorState() };
  const slider = await page.locator('.rs-slider').boundingBox();
  await page.mouse.click(slider.x + 0.62 * slider.width, slider.y + slider.height / 2);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const after = { time: await page.evaluate(() => window.riskspaceReport.getTime()), frame: await page.evaluate(() => window.riskspaceReport.frameIndex()), pixels: await canvasHash(), cursor: await cursorState() };
  const t1 = await page.evaluate(() => { const t = window.riskspaceReport.data.frames.t; return [t[0], t[t.length - 1]]; });
  const expectedT = t1[0] + 0.62 * (t1[1] - t1[0]);
  check(Math.abs(after.time - expectedT) < 0.05 * (t1[1] - t1[0]), 'a click on the slider moves the replay time', `${before.time.toFixed(3)} → ${after.time.toFixed(3)} s (clicked at ~${expectedT.toFixed(2)} s), frame ${before.frame} → ${after.frame}`);
  let changed = 0;
  for (let i = 0; i < after.pixels.length; ++i) if (Math.abs(after.pixels[i] - before.pixels[i]) > 8) ++changed;
  check(changed > 500, 'moving the slider changes the drawn pose', `${changed} colour channels changed`);
  const names = Object.keys(after.cursor);
  check(names.length === plotCount && names.includes('min_joint_margin') && names.includes('ssm_margin') === ssmPlotted,
    `${plotCount} plots (distances, joint margin, ‖r₊‖, tracking error, σ_min${ssmPlotted ? ', SSM margin' : ''})`, names.join(', '));
  const ticks = await page.evaluate(() => Object.fromEntries(Object.entries(window.riskspaceReport.plots).map(([n, u]) => [n, (u.axes[1]._values || []).filter((v) => v !== '')])));
  // ... that read back as evenly spaced values on the linear axes (no "0, 0, 0", no "0.20, 0.23, 0.25").
  const even = (v) => {
    const x = v.map(Number);
    return x.every(Number.isFinite) && x.slice(2).every((_, i) => Math.abs((x[i + 2] - x[i + 1]) - (x[i + 1] - x[i])) <= 1e-9 * Math.max(...x.map(Math.abs)));
  };
  check(Object.entries(ticks).every(([n, v]) => v.length >= 2 && new Set(v).size === v.length && (n === 'sigma_min' || even(v))),
    'every plot\'s y axis has at least two distinct, evenly spaced tick labels',
    Object.entries(ticks).map(([n, v]) => `${n}: ${v.join(' ')}`).join('; '));
  const cursorOk = names.every((n) => after.cursor[n].shown && Math.abs(after.cursor[n].left - after.cursor[n].expected) < 1.5 && after.cursor[n].left - before.cursor[n].left > 20);
  check(cursorOk, 'the plots\' cursors follow the slider', names.map((n) => `${n} ${before.cursor[n].left.toFixed(0)} → ${after.cursor[n].left.toFixed(0)} px`).join(', '));

  // ---- a click on a plot moves the replay there ----
  const plotBox = await page.locator('[data-plot="r_plus_norm"] .u-over').boundingBox();
  const clickT = await page.evaluate((fx) => { const u = window.riskspaceReport.plots.r_plus_norm; return u.posToVal(fx * u.over.clientWidth, 'x'); }, 0.3);
  await page.mouse.click(plotBox.x + 0.3 * plotBox.width, plotBox.y + plotBox.height / 2);
  const seekT = await page.evaluate(() => window.riskspaceReport.getTime());
  check(Math.abs(seekT - clickT) < 0.02 * (t1[1] - t1[0]), 'a click on a plot moves the replay there', `clicked ${clickT.toFixed(3)} s, replay at ${seekT.toFixed(3)} s`);

  // ---- the region badge follows the frames ----
  const badge = await page.evaluate(() => {
    const R = window.riskspaceReport;
    const names = ['S_O', 'S_P', 'S_B'];
    const f = R.data.frames;
    const results = [];
    for (const want of [0, 1, 2]) {
      const k = f.region.indexOf(want);
      if (k < 0) continue;
      R.setTime(f.t[k]);
      results.push([names[want], document.querySelector('.rs-region').dataset.region, R.frameIndex() === k]);
    }
    return results;
  });
  check(badge.length > 0 && badge.every(([want, got, k]) => want === got && k), 'the region badge shows the frame\'s region', badge.map(([w, g]) => `${w}: ${g}`).join(', '));

  // ---- play advances time ----
  await page.evaluate(() => { window.riskspaceReport.setTime(window.riskspaceReport.data.frames.t[0]); });
  // Played time against the wall time between the clicks (a loaded machine stretches the clicks themselves):
  // at 1× it lies between the time from the first click's end to the second's start and the time from the
  // first click's start to the second's end.
  const playClicked = Date.now();
  await page.locator('.rs-play').click();
  const started = Date.now();
  await page.waitForTimeout(700);
  const stopping = Date.now();
  await page.locator('.rs-play').click();
  const paused = Date.now();
  const played = await page.evaluate(() => window.riskspaceReport.getTime() - window.riskspaceReport.data.frames.t[0]);
  const lo = (stopping - started) / 1000, hi = (paused - playClicked) / 1000;
  check(played > 0.2 && played >= 0.8 * lo && played <= 1.2 * hi + 0.05, 'play advances the replay and pause stops it',
        `${played.toFixed(3)} s played between the clicks, ${lo.toFixed(3)} to ${hi.toFixed(3)} s of wall time, at 1×`);

  // ---- the plots hold the run's data ----
  const extremes = await page.evaluate(() => {
    const out = {};
    for (const [name, u] of Object.entries(window.riskspaceReport.plots)) {
      const y = u.data[1].filter((v) => v !== null && Number.isFinite(v));
      out[name] = { n: y.length, min: Math.min(...y), max: Math.max(...y), tn: u.data[0].length };
    }
    return out;
  });
  const near = (a, b, tol) => Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= tol;
  check(near(extremes.min_distance.min, summary.min_distance_m, 1e-4), 'the distance plot\'s minimum is summary.json\'s min_distance_m',
    `${extremes.min_distance.min} vs ${summary.min_distance_m} (${extremes.min_distance.n} points)`);
  // The same plot's second series is the robot's distance to itself; the margin plot the joint-limit margin.
  const more = await page.evaluate(() => {
    const u = window.riskspaceReport.plots.min_distance;
    const m = window.riskspaceReport.plots.min_joint_margin;
    const fin = (a) => a.filter((v) => v !== null && Number.isFinite(v));
    return { self: Math.min(...fin(u.data[2])), label: u.series[2].label, margin: Math.min(...fin(m.data[1])) };
  });
  if (summary.min_self_distance_m !== null && summary.min_self_distance_m !== undefined) {
    check(more.label === 'to itself' && near(more.self, summary.min_self_distance_m, 1e-4), 'the distance plot shows the robot\'s distance to itself, its minimum summary.json\'s',
      `${more.label}: ${more.self} vs ${summary.min_self_distance_m}`);
  }
  if (summary.min_joint_limit_margin_rad !== null && summary.min_joint_limit_margin_rad !== undefined) {
    check(near(more.margin, summary.min_joint_limit_margin_rad, 1e-4), 'the joint-margin plot\'s minimum is summary.json\'s min_joint_limit_margin_rad',
      `${more.margin} vs ${summary.min_joint_limit_margin_rad}`);
  }
  // summary.json's max_risk_norm is over every control cycle, the plot over the logged rows
  // (timeseries.csv, at the command rate): the plot's maximum is the log's, and at most the summary's.
  const log = readCsv(join(dirname(resolve(summaryArg)), 'timeseries.csv'));
  const logged = (name, pick) => pick(...log.column(name).filter(Number.isFinite));
  check(near(extremes.r_plus_norm.max, logged('r_plus_norm', Math.max), 1e-6) && extremes.r_plus_norm.max <= summary.max_risk_norm + 1e-9,
    'the ‖r₊‖ plot\'s maximum is timeseries.csv\'s (and ≤ summary.json\'s max_risk_norm)',
    `${extremes.r_plus_norm.max} vs ${logged('r_plus_norm', Math.max)} (summary, every cycle: ${summary.max_risk_norm})`);
  // σ_min is on a log axis of at most 12 decades: smaller values sit on its floor.
  const sigmaFloor = await page.evaluate(() => window.riskspaceReport.plots.sigma_min.scales.y.min);
  const sigmaLogged = Math.max(sigmaFloor, logged('sigma_min', (...v) => Math.min(...v.filter((x) => x > 0))));
  check(near(extremes.sigma_min.min, sigmaLogged, 1e-6 * sigmaLogged), 'the σ_min plot\'s minimum is timeseries.csv\'s (or the log axis floor)',
    `${extremes.sigma_min.min} vs ${sigmaLogged} (axis from ${sigmaFloor})`);
  check(log.rows <= 20000 ? extremes.min_distance.tn === log.rows : extremes.min_distance.tn <= 20000, 'the plots hold every logged row (or at most 20 000 points)',
    `${extremes.min_distance.tn} points, ${log.rows} logged rows`);
  if (summary.tracking_error_max_m !== undefined) {
    check(near(extremes.tracking_error.max, summary.tracking_error_max_m, 1e-4), 'the tracking error plot\'s maximum is summary.json\'s tracking_error_max_m',
      `${extremes.tracking_error.max} vs ${summary.tracking_error_max_m}`);
  }
  const shaded = await page.evaluate(() => (window.riskspaceReport.data.boundary_layer_intervals_s || []).length);
  const inLayer = (summary.time_in_region_s || {}).S_B || 0;
  check((inLayer > 0) === (shaded > 0), 'boundary-layer intervals are there when the run was in S_B', `${shaded} intervals, ${inLayer} s in S_B`);

  // ---- the summary table and the scenario ----
  const leaves = [];
  const walk = (o, p) => { for (const [k, v] of Object.entries(o)) { const q = p ? `${p}.${k}` : k; if (v && typeof v === 'object' && !Array.isArray(v)) walk(v, q); else leaves.push(q); } };
  walk(summary, '');
  const rows = await page.evaluate(() => Array.from(document.querySelectorAll('.rs-summary tbody tr')).map((r) => r.dataset.key));
  const missing = leaves.filter((k) => !rows.includes(k));
  check(missing.length === 0 && rows.length === leaves.length, 'the summary table has every summary.json value', missing.length ? `missing ${missing.join(', ')}` : `${rows.length} rows`);
  const yaml = await page.evaluate(() => document.querySelector('.rs-yaml').textContent);
  check(yaml.length > 20 && !yaml.startsWith('(no scenario)'), 'the scenario is shown', `${yaml.split('\n').length} lines`);

  // ---- the screenshot: the view at the closest approach ----
  const closest = await page.evaluate(() => {
    const u = window.riskspaceReport.plots.min_distance;
    let best = 0;
    u.data[1].forEach((v, i) => { if (v !== null && (u.data[1][best] === null || v < u.data[1][best])) best = i; });
    return u.data[0][best];
  });

  // ---- the active-pair list at the frame of the highest pair r₊: pairs.csv's rows of that frame, named as in run.json ----
  await page.evaluate(() => {
    const R = window.riskspaceReport;
    const f = R.data.frames;
    let best = 0;
    let bestR = -1;
    for (let k = 0; k + 1 < f.pair_offsets.length; ++k) {
      for (let p = f.pair_offsets[k]; p < f.pair_offsets[k + 1]; ++p) if (f.pair_data[7 * p + 6] > bestR) { bestR = f.pair_data[7 * p + 6]; best = k; }
    }
    R.setTime(f.t[best]);
  });
  const runDir = dirname(resolve(summaryArg));
  const runJson = JSON.parse(readFileSync(join(runDir, 'run.json'), 'utf8'));
  const shownPairs = await page.evaluate(() => ({
    t: window.riskspaceReport.data.frames.t[window.riskspaceReport.frameIndex()],
    rows: Array.from(document.querySelectorAll('.rs-pairlist tbody tr[data-pair]')).map((r) => [r.dataset.pair, Number(r.lastChild.textContent)]), // shown to 3 digits
  }));
  const pc = readCsv(join(runDir, 'pairs.csv'));
  const [pt, pp, pr] = [pc.column('t'), pc.column('pair'), pc.column('r_plus')];
  const atFrame = [];
  for (let i = 0; i < pt.length; ++i) if (Math.abs(pt[i] - shownPairs.t) < 1e-9) atFrame.push([runJson.pairs[pp[i]].name, pr[i]]);
  atFrame.sort((a, b) => b[1] - a[1]);
  const expectedPairs = atFrame.slice(0, 8);
  check(expectedPairs.length > 0 && shownPairs.rows.length === expectedPairs.length &&
        shownPairs.rows.every(([name, r], j) => name === expectedPairs[j][0] && Math.abs(r - expectedPairs[j][1]) <= 5e-3 * expectedPairs[j][1] + 1e-12),
  'the active-pair list is pairs.csv\'s at that frame, highest r₊ first, named as in run.json',
  `t = ${shownPairs.t}: ${shownPairs.rows.map(([n, r]) => `${n} ${r}`).join('; ')} (expected ${expectedPairs.length} rows)`);
  await page.evaluate((t) => { window.riskspaceReport.setTime(t); }, closest);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await page.screenshot({ path: screenshotArg, fullPage: false });
  console.log(`screenshot (t = ${closest.toFixed(3)} s, the closest approach): ${screenshotArg}`);

  check(consoleErrors.length === 0, 'no console errors', consoleErrors.slice(0, 5).join(' | '));
  check(foreign.length === 0, 'no request leaves the file', foreign.slice(0, 5).join(' '));

  // ---- without WebGL (a remote desktop, a locked-down browser): the plots and the rest still work ----
  await context.close();
  const profile2 = mkdtempSync(join(tmpdir(), 'riskspace-report-test-'));
  const plain = await chromium.launchPersistentContext(profile2, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-webgl', '--disable-3d-apis', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  try {
    const p2 = plain.pages()[0] || (await plain.newPage());
    const pageErrors = [];
    p2.on('pageerror', (e) => pageErrors.push(String(e)));
    await p2.goto(url, { waitUntil: 'load' });
    await p2.waitForFunction(() => document.body.dataset.ready, null, { timeout: 30000 });
    const noGl = await p2.evaluate(() => {
      const R = window.riskspaceReport;
      const t = R.data.frames.t[Math.floor(R.data.frames.t.length / 2)];
      R.setTime(t);
      const u = R.plots.min_distance;
      const cursor = parseFloat(u.over.querySelector('.rs-time-cursor').style.left);
      return {
        ready: document.body.dataset.ready, replay: R.replay, plots: Object.keys(R.plots).length,
        message: (document.querySelector('.rs-center') || {}).textContent || '', timeOk: Math.abs(R.getTime() - t) < 1e-9,
        cursorOk: Math.abs(cursor - u.valToPos(t, 'x')) < 1.5, summaryRows: document.querySelectorAll('.rs-summary tbody tr').length,
      };
    });
    check(noGl.ready === '1' && noGl.replay === null && /3D view unavailable/.test(noGl.message) && noGl.plots === plotCount && noGl.timeOk &&
          noGl.cursorOk && noGl.summaryRows === leaves.length && pageErrors.length === 0,
    'without WebGL the page says so and the plots, their cursor and the summary still work',
    `${noGl.message}; ${noGl.plots} plots, cursor ${noGl.cursorOk ? 'follows' : 'does not follow'}, ${noGl.summaryRows} summary rows, ${pageErrors.length} page errors`);
  } finally {
    await plain.close();
    rmSync(profile2, { recursive: true, force: true });
  }
} catch (e) {
  failures.push(`exception: ${e && e.stack ? e.stack : e}`);
  console.log(`FAIL ${e && e.stack ? e.stack : e}`);
} finally {
  await context.close().catch(() => {});
  rmSync(profile, { recursive: true, force: true });
}
console.log(`${checks - failures.length} of ${checks} checks passed`);
process.exit(failures.length ? 1 : 0);
