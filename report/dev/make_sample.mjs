// Development tool: writes a synthetic report (OUTDIR/report.html) and its summary (OUTDIR/summary.json),
// following docs/report.md (schema riskspace.report/1), so that the viewer and its browser test can be
// worked on without a riskspace build. A 6-capsule arm swings; a sphere passes in front of it; a person
// (capsules, a sphere head) steps in and reaches; a box and a convex body stand by.
//
//   node report/dev/make_sample.mjs OUTDIR [BUNDLEDIR]
//
// BUNDLEDIR holds report_viewer.js and report_viewer.css (from `node report/build.mjs BUNDLEDIR`); without
// it the bundle is built into OUTDIR/bundle first. The HTML is assembled the way `riskspace report` does.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const [outArg, bundleArg] = process.argv.slice(2);
if (!outArg) {
  console.error('usage: node report/dev/make_sample.mjs OUTDIR [BUNDLEDIR]');
  process.exit(2);
}
const out = resolve(outArg);
mkdirSync(out, { recursive: true });
let bundle = bundleArg ? resolve(bundleArg) : join(out, 'bundle');
if (!bundleArg) execFileSync(process.execPath, [join(here, '..', 'build.mjs'), bundle], { stdio: 'inherit' });

// ---- small vector helpers ----
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const norm = (a) => Math.sqrt(dot(a, a));
const r4 = (v) => Math.round(v * 1e4) / 1e4;
const sig = (v) => Number(v.toPrecision(6));

// Rotation matrices (row-major 3x3) and their products.
const rotZ = (q) => [[Math.cos(q), -Math.sin(q), 0], [Math.sin(q), Math.cos(q), 0], [0, 0, 1]];
const rotY = (q) => [[Math.cos(q), 0, Math.sin(q)], [0, 1, 0], [-Math.sin(q), 0, Math.cos(q)]];
const mm = (A, B) => A.map((row) => [0, 1, 2].map((j) => row[0] * B[0][j] + row[1] * B[1][j] + row[2] * B[2][j]));
const mv = (A, v) => A.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]);
function quatOf(R) { // (w, x, y, z)
  const tr = R[0][0] + R[1][1] + R[2][2];
  let w, x, y, z;
  if (tr > 0) {
    const s = Math.sqrt(tr + 1) * 2;
    w = s / 4; x = (R[2][1] - R[1][2]) / s; y = (R[0][2] - R[2][0]) / s; z = (R[1][0] - R[0][1]) / s;
  } else if (R[0][0] > R[1][1] && R[0][0] > R[2][2]) {
    const s = Math.sqrt(1 + R[0][0] - R[1][1] - R[2][2]) * 2;
    w = (R[2][1] - R[1][2]) / s; x = s / 4; y = (R[0][1] + R[1][0]) / s; z = (R[0][2] + R[2][0]) / s;
  } else if (R[1][1] > R[2][2]) {
    const s = Math.sqrt(1 + R[1][1] - R[0][0] - R[2][2]) * 2;
    w = (R[0][2] - R[2][0]) / s; x = (R[0][1] + R[1][0]) / s; y = s / 4; z = (R[1][2] + R[2][1]) / s;
  } else {
    const s = Math.sqrt(1 + R[2][2] - R[0][0] - R[1][1]) * 2;
    w = (R[1][0] - R[0][1]) / s; x = (R[0][2] + R[2][0]) / s; y = (R[1][2] + R[2][1]) / s; z = s / 4;
  }
  return [w, x, y, z];
}

// ---- the scene ----
const duration = 6;
const dC = 0.25;
const sigmaThre = 0.01;
const bodies = [
  { name: 'base', group: 'robot', kind: 'capsule', radius: 0.075 },
  { name: 'shoulder', group: 'robot', kind: 'capsule', radius: 0.065 },
  { name: 'upper_arm', group: 'robot', kind: 'capsule', radius: 0.055 },
  { name: 'forearm', group: 'robot', kind: 'capsule', radius: 0.048 },
  { name: 'wrist', group: 'robot', kind: 'capsule', radius: 0.042 },
  { name: 'tool', group: 'robot', kind: 'capsule', radius: 0.032 },
  { name: 'ball', group: 'environment', kind: 'sphere', radius: 0.08 },
  { name: 'table', group: 'environment', kind: 'box', radius: 0, half: [0.3, 0.45, 0.02] },
  { name: 'cone', group: 'environment', kind: 'convex', radius: 0,
    vertices: [[0.1, 0, 0], [-0.05, 0.087, 0], [-0.05, -0.087, 0], [0, 0, 0.25], [0.02, 0.02, 0.22]] },
  { name: 'person/torso', group: 'human', kind: 'capsule', radius: 0.14 },
  { name: 'person/upper_arm', group: 'human', kind: 'capsule', radius: 0.05 },
  { name: 'person/forearm', group: 'human', kind: 'capsule', radius: 0.045 },
  { name: 'person/head', group: 'human', kind: 'sphere', radius: 0.11 },
  { name: 'person/hand', group: 'human', kind: 'point', radius: 0 },
];
const links = ['base_link', 'shoulder_link', 'upper_arm_link', 'forearm_link', 'wrist_link', 'tool0'];

function robotAt(t) {
  const q0 = 0.9 * Math.sin(0.8 * t);
  const q1 = -0.5 + 0.35 * Math.sin(1.3 * t + 0.4);
  const q2 = 1.1 + 0.4 * Math.sin(1.1 * t);
  const q3 = 0.5 + 0.3 * Math.cos(1.7 * t);
  const Rb = rotZ(q0);
  const p0 = [0, 0, 0];
  const p1 = [0, 0, 0.16];
  const p2 = [0, 0, 0.38];
  const R2 = mm(Rb, rotY(Math.PI / 2 + q1)); // the upper arm's z axis points along the link
  const p3 = add(p2, mv(R2, [0, 0, 0.42]));
  const R3 = mm(R2, rotY(q2));
  const p4 = add(p3, mv(R3, [0, 0, 0.36]));
  const R4 = mm(R3, rotY(q3));
  const p5 = add(p4, mv(R4, [0, 0, 0.1]));
  const p6 = add(p5, mv(R4, [0, 0, 0.09]));
  const segs = [[p0, p1], [p1, p2], [p2, p3], [p3, p4], [p4, p5], [p5, p6]];
  const frames = [[p0, rotZ(0)], [p1, Rb], [p2, R2], [p3, R3], [p4, R4], [p6, R4]];
  return { segs, frames };
}

function ballAt(t) {
  return [0.62, -0.9 + 1.8 * (0.5 - 0.5 * Math.cos((2 * Math.PI * t) / duration)), 0.45 + 0.1 * Math.sin(2 * t)];
}

function personAt(t) {
  const x = 1.35 - 0.25 * Math.min(1, Math.max(0, (t - 1) / 1.5));
  const torso = [[x, 0.25, 0.9], [x, 0.25, 1.4]];
  const shoulder = [x - 0.05, 0.1, 1.38];
  const reach = Math.max(0, Math.sin(Math.PI * Math.min(1, Math.max(0, (t - 2.5) / 2.5))));
  const elbow = add(shoulder, [-0.12 - 0.12 * reach, -0.05, -0.22 + 0.12 * reach]);
  const hand = add(elbow, [-0.1 - 0.2 * reach, -0.03, -0.2 + 0.22 * reach]);
  return { torso, upper: [shoulder, elbow], fore: [elbow, hand], head: [x, 0.25, 1.62], hand };
}

// Closest points of segments [p0, p1] and [q0, q1] (clamped parametric solution).
function closestSegSeg(p0, p1, q0, q1) {
  const d1 = sub(p1, p0);
  const d2 = sub(q1, q0);
  const r = sub(p0, q0);
  const a = dot(d1, d1);
  const e = dot(d2, d2);
  const f = dot(d2, r);
  let s = 0;
  let u = 0;
  const clamp = (v) => Math.min(1, Math.max(0, v));
  if (a <= 1e-12 && e <= 1e-12) return [p0, q0];
  if (a <= 1e-12) {
    u = clamp(f / e);
  } else {
    const c = dot(d1, r);
    if (e <= 1e-12) {
      s = clamp(-c / a);
    } else {
      const b = dot(d1, d2);
      const den = a * e - b * b;
      s = den > 1e-12 ? clamp((b * f - c * e) / den) : 0;
      u = (b * s + f) / e;
      if (u < 0) { u = 0; s = clamp(-c / a); } else if (u > 1) { u = 1; s = clamp((b - c) / a); }
    }
  }
  return [add(p0, mul(d1, s)), add(q0, mul(d2, u))];
}

// Distance and witness points between two capsules (spheres and points are capsules of zero length).
function capsulePair(a0, a1, ra, b0, b1, rb) {
  const [pa, pb] = closestSegSeg(a0, a1, b0, b1);
  const d = sub(pb, pa);
  const len = norm(d);
  const n = len > 1e-9 ? mul(d, 1 / len) : [1, 0, 0];
  return { distance: len - ra - rb, wa: add(pa, mul(n, ra)), wb: sub(pb, mul(n, rb)) };
}

function stateAt(t) {
  const robot = robotAt(t);
  const ball = ballAt(t);
  const person = personAt(t);
  const ballVisible = !(t >= 4.2 && t < 4.6); // the sensor loses the ball for a while
  const personVisible = t >= 0.8;
  const table = { c: [0.55, 0.05, 0.1], q: quatOf(rotZ(0.15)) };
  const cone = { c: [-0.45, 0.5, 0], q: quatOf(rotZ(0.4)) };
  const others = [];
  if (ballVisible) others.push({ a: ball, b: ball, r: 0.08 });
  if (personVisible) {
    others.push({ a: person.torso[0], b: person.torso[1], r: 0.14 });
    others.push({ a: person.upper[0], b: person.upper[1], r: 0.05 });
    others.push({ a: person.fore[0], b: person.fore[1], r: 0.045 });
    others.push({ a: person.head, b: person.head, r: 0.11 });
    others.push({ a: person.hand, b: person.hand, r: 0 });
  }
  let minD = Infinity;
  const pairs = [];
  robot.segs.forEach(([a0, a1], i) => {
    if (i < 2) return; // base and shoulder do not move
    for (const o of others) {
      const p = capsulePair(a0, a1, bodies[i].radius, o.a, o.b, o.r);
      minD = Math.min(minD, p.distance);
      if (p.distance < dC) {
        const x = (dC - p.distance) / dC;
        pairs.push({ ...p, r: (x * x * x) / 3 * 2.2 });
      }
    }
  });
  const rn = Math.sqrt(pairs.reduce((s, p) => s + p.r * p.r, 0));
  const sigma = t > 3.3 && t < 3.5 ? null : 0.25 * Math.exp(-9 * rn) * (1 + 0.3 * Math.sin(3 * t)) + 2e-4;
  const region = pairs.length === 0 ? 0 : sigma !== null && sigma < sigmaThre ? 2 : 1;
  return { robot, ball, ballVisible, person, personVisible, table, cone, pairs, minD, rn, sigma, region };
}

// ---- frames (30 per second) ----
const fps = 30;
const N = Math.round(duration * fps) + 1;
const B = bodies.length;
const L = links.length;
const frames = { t: [], region: [], visible: [], a: [], b: [], q: [], link_pose: [], pair_offsets: [0], pair_data: [] };
for (let k = 0; k < N; ++k) {
  const t = k / fps;
  const s = stateAt(t);
  frames.t.push(r4(t));
  frames.region.push(s.region);
  const place = [
    ...s.robot.segs.map(([a, b]) => ({ a, b, q: [1, 0, 0, 0], v: 1 })),
    { a: s.ball, b: s.ball, q: [1, 0, 0, 0], v: s.ballVisible ? 1 : 0 },
    { a: s.table.c, b: s.table.c, q: s.table.q, v: 1 },
    { a: s.cone.c, b: s.cone.c, q: s.cone.q, v: 1 },
    { a: s.person.torso[0], b: s.person.torso[1], q: [1, 0, 0, 0], v: s.personVisible ? 1 : 0 },
    { a: s.person.upper[0], b: s.person.upper[1], q: [1, 0, 0, 0], v: s.personVisible ? 1 : 0 },
    { a: s.person.fore[0], b: s.person.fore[1], q: [1, 0, 0, 0], v: s.personVisible ? 1 : 0 },
    { a: s.person.head, b: s.person.head, q: [1, 0, 0, 0], v: s.personVisible ? 1 : 0 },
    { a: s.person.hand, b: s.person.hand, q: [1, 0, 0, 0], v: s.personVisible ? 1 : 0 },
  ];
  if (place.length !== B) throw new Error('body count');
  for (const p of place) {
    frames.visible.push(p.v);
    frames.a.push(...p.a.map(r4));
    frames.b.push(...p.b.map(r4));
    frames.q.push(...p.q.map(r4));
  }
  for (const [p, R] of s.robot.frames) frames.link_pose.push(...p.map(r4), ...quatOf(R).map(r4));
  for (const p of s.pairs) frames.pair_data.push(...p.wa.map(r4), ...p.wb.map(r4), sig(p.r));
  frames.pair_offsets.push(frames.pair_offsets[k] + s.pairs.length);
}

// ---- series (200 per second) and the boundary-layer intervals ----
const rate = 200;
const series = { t: [], min_distance: [], r_plus_norm: [], tracking_error: [], sigma_min: [] };
const intervals = [];
let layerStart = null;
let minDistance = Infinity;
let minDistanceTime = 0;
const timeInRegion = [0, 0, 0];
let maxRisk = 0;
for (let i = 0; i <= duration * rate; ++i) {
  const t = i / rate;
  const s = stateAt(t);
  const d = Number.isFinite(s.minD) ? r4(s.minD) : null;
  series.t.push(r4(t));
  series.min_distance.push(d);
  series.r_plus_norm.push(sig(s.rn));
  series.tracking_error.push(r4(0.004 + 0.06 * Math.tanh(2 * s.rn) + 0.002 * Math.sin(7 * t)));
  series.sigma_min.push(s.sigma === null ? null : sig(s.sigma));
  if (Number.isFinite(s.minD) && s.minD < minDistance) { minDistance = s.minD; minDistanceTime = t; }
  maxRisk = Math.max(maxRisk, s.rn);
  if (i > 0) timeInRegion[s.region] += 1 / rate;
  if (s.region === 2 && layerStart === null) layerStart = t;
  if (s.region !== 2 && layerStart !== null) { intervals.push([r4(layerStart), r4(t)]); layerStart = null; }
}
if (layerStart !== null) intervals.push([r4(layerStart), r4(duration)]);

const summary = {
  collisions: 0,
  control_cycles: duration * 20000 + 1,
  controller: 'vic',
  cycle_time_us: { max: 41.7, median: 3.2, p99: 12.9 },
  duration_s: duration,
  max_risk_norm: maxRisk,
  min_distance_m: minDistance,
  min_distance_time_s: minDistanceTime,
  plant: 'kinematic',
  robot: 'sample_arm',
  scenario: 'sample',
  time_in_buffer_s: timeInRegion[1] + timeInRegion[2],
  time_in_region_s: { S_B: timeInRegion[2], S_O: timeInRegion[0], S_P: timeInRegion[1] },
  tracking_error_max_m: Math.max(...series.tracking_error),
};

const scenarioYaml = `# Synthetic sample for the report viewer (report/dev/make_sample.mjs); not a riskspace scenario.
name: sample
description: a 6-capsule arm swings while a ball passes and a person reaches <in> & out
duration: ${duration}
risk:
  cartesian_buffer: ${dC}
controller:
  type: vic
  sigma_threshold: ${sigmaThre}
`;

const data = {
  schema: 'riskspace.report/1',
  title: 'sample',
  summary,
  scenario_yaml: scenarioYaml,
  cartesian_buffer_m: dC,
  sigma_threshold: sigmaThre,
  bodies,
  links,
  frames,
  series,
  boundary_layer_intervals_s: intervals,
};

// JSON inside <script>: escape "<" so that no "</script>" or "<!--" can end or confuse the element.
const json = JSON.stringify(data).replace(/</g, '\\u003c');
const escapeHtml = (s) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
const css = readFileSync(join(bundle, 'report_viewer.css'), 'utf8');
const js = readFileSync(join(bundle, 'report_viewer.js'), 'utf8');
const html = `<!doctype html><html><head><meta charset="utf-8"><title>${escapeHtml(`riskspace report: ${data.title}`)}</title><style>${css}</style></head><body><div id="riskspace-report"></div><script id="riskspace-data" type="application/json">${json}</script><script>${js}</script></body></html>`;
writeFileSync(join(out, 'report.html'), html);
writeFileSync(join(out, 'summary.json'), JSON.stringify(summary, null, 2) + '\n');
console.log(`${join(out, 'report.html')}: ${html.length} bytes; ${N} frames, ${frames.pair_offsets[N]} pairs, ` +
  `${series.t.length} samples, ${intervals.length} boundary-layer intervals, min distance ${minDistance.toFixed(4)} m at ${minDistanceTime} s`);
