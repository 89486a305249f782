// An MCAP file written by `riskspace export`, read back by an independent reader (@mcap/core, the
// format's reference TypeScript library) and checked against the run folder it came from.
// Usage (from report/, where the npm packages are): node mcap_reader_test.mjs FILE.mcap RUN_DIR SCENE_RATE
// (SCENE_RATE: the export's --scene-rate, 0 for every row)
import { createRequire } from 'node:module';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';

const require = createRequire(join(process.cwd(), 'package.json'));
const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
const { crc32 } = require('@foxglove/crc');

const [file, runDir, sceneRateArg] = process.argv.slice(2);
const sceneRate = Number(sceneRateArg ?? '50');
let failures = 0;
function check(ok, what) {
  if (!ok) {
    failures++;
    console.error(`FAIL: ${what}`);
  }
}
function near(a, b, tol, what) {
  const ok = (a === null && (b === null || Number.isNaN(b))) || (typeof a === 'number' && Math.abs(a - b) <= tol * Math.max(1, Math.abs(b)));
  check(ok, `${what}: ${a} vs ${b}`);
}

// The run folder: timeseries.csv by column, pairs.csv rows, summary.json, run.json.
function csv(path) {
  const lines = readFileSync(path, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(','));
  const col = (name) => {
    const i = header.indexOf(name);
    if (i < 0) throw new Error(`${path}: no column ${name}`);
    return rows.map((r) => (r[i] === '' ? NaN : Number(r[i])));
  };
  return { header, rows, col };
}
const ts = csv(join(runDir, 'timeseries.csv'));
const pairs = existsSync(join(runDir, 'pairs.csv')) ? csv(join(runDir, 'pairs.csv')) : null;
const summary = JSON.parse(readFileSync(join(runDir, 'summary.json'), 'utf8'));
const run = JSON.parse(readFileSync(join(runDir, 'run.json'), 'utf8'));
const n = ts.rows.length;
const t = ts.col('t');
// The scene topics' rows: every stride-th (the log rate over the scene rate) and the last.
const stride = sceneRate > 0 ? Math.max(1, Math.round(run.rates.log / sceneRate)) : 1;
const sceneRows = t.filter((_, i) => i % stride === 0 || i === n - 1).length;
const SCENE = new Set(['/robot/bodies', '/people/bodies', '/environment/bodies', '/tf', '/risk/pairs']);

const bytes = new Uint8Array(readFileSync(file));
const magic = [0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a];
check(magic.every((b, i) => bytes[i] === b), 'leading magic');
check(magic.every((b, i) => bytes[bytes.length - 8 + i] === b), 'trailing magic');

const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
// Initialize checks the footer, the summary section and its CRC.
const reader = await McapIndexedReader.Initialize({ readable });
check(reader.header.library === 'riskspace', `header library ${reader.header.library}`);
check(reader.dataSectionCrc !== undefined && crc32(bytes.subarray(0, Number(reader.dataEndOffset))) === reader.dataSectionCrc,
  'data section CRC');
const stats = reader.statistics;
check(stats !== undefined, 'statistics record');
check(stats.chunkCount === reader.chunkIndexes.length && stats.chunkCount > 0, `chunk count ${stats.chunkCount}`);
check(stats.channelCount === reader.channelsById.size, 'channel count');
check(stats.schemaCount === reader.schemasById.size, 'schema count');

// Channels: topic -> schema name, every schema JSON Schema whose title is its name, every message JSON.
const expectSchema = {
  '/robot/bodies': 'foxglove.SceneUpdate',
  '/people/bodies': 'foxglove.SceneUpdate',
  '/tf': 'foxglove.FrameTransforms',
  '/risk/pairs': 'foxglove.SceneUpdate',
  '/series/distance': 'riskspace.series.distance',
  '/series/risk': 'riskspace.series.risk',
  '/series/singular_values': 'riskspace.series.singular_values',
  '/series/tracking': 'riskspace.series.tracking',
  '/series/ssm': 'riskspace.series.ssm',
  '/series/joints': 'riskspace.series.joints',
  '/summary': 'riskspace.summary',
  '/run': 'riskspace.run',
};
const topicOf = new Map();
const countOf = new Map();
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  topicOf.set(id, ch.topic);
  check(ch.messageEncoding === 'json', `${ch.topic}: message encoding ${ch.messageEncoding}`);
  check(schema && schema.encoding === 'jsonschema', `${ch.topic}: schema encoding`);
  check(JSON.parse(new TextDecoder().decode(schema.data)).title === schema.name, `${ch.topic}: schema title`);
  if (expectSchema[ch.topic]) check(schema.name === expectSchema[ch.topic], `${ch.topic}: schema ${schema.name}`);
  countOf.set(ch.topic, Number(stats.channelMessageCounts.get(id) ?? 0n));
}
// The topics this run must have: people when it has people, witness lines when it recorded pairs.
for (const topic of Object.keys(expectSchema)) {
  if (topic === '/people/bodies' && run.humans.length === 0) check(!countOf.has(topic), 'a /people/bodies channel without people');
  else if (topic === '/risk/pairs' && !pairs) check(!countOf.has(topic), 'a /risk/pairs channel without pairs.csv');
  else check(countOf.has(topic), `channel ${topic} missing`);
}
for (const [topic, count] of countOf) {
  const expected = topic === '/summary' || topic === '/run' ? 1 : SCENE.has(topic) ? sceneRows : n;
  check(count === expected, `${topic}: ${count} messages in the statistics, ${expected} expected`);
}

// Every message, in log time order, decoded; a sample compared with the run folder.
const rowOf = new Map(t.map((v, i) => [BigInt(Math.round(v * 1e9)), i]));
const pairsAt = new Map();
if (pairs) pairs.col('t').forEach((v) => pairsAt.set(v, (pairsAt.get(v) ?? 0) + 1));
let peopleBodies = -1;
const seen = new Map();
let last = -1n, compared = 0;
const dofs = run.dof_names;
for await (const m of reader.readMessages()) {
  const topic = topicOf.get(m.channelId);
  seen.set(topic, (seen.get(topic) ?? 0) + 1);
  check(m.logTime >= last, `log time order at ${topic}`);
  last = m.logTime;
  const msg = JSON.parse(new TextDecoder().decode(m.data));
  const row = rowOf.get(m.logTime);
  if (topic === '/summary') {
    check(msg.scenario === summary.scenario && msg.min_distance_m === summary.min_distance_m, '/summary equals summary.json');
    continue;
  }
  if (topic === '/run') {
    check(JSON.stringify(msg.pairs) === JSON.stringify(run.pairs), '/run equals run.json');
    continue;
  }
  check(row !== undefined, `${topic}: log time ${m.logTime} is no row of timeseries.csv`);
  if (row !== undefined && SCENE.has(topic)) check(row % stride === 0 || row === n - 1, `${topic} at row ${row}, not a scene row`);
  if (row === undefined || row % (25 * stride) !== 0) continue;
  compared++;
  if (topic === '/series/distance') {
    near(msg.min_distance, ts.col('min_distance')[row], 1e-12, `min_distance at row ${row}`);
    near(msg.min_joint_margin, ts.col('min_joint_margin')[row], 1e-12, `min_joint_margin at row ${row}`);
  } else if (topic === '/series/ssm') {
    near(msg.ssm_margin, ts.col('ssm_margin')[row], 1e-12, `ssm_margin at row ${row}`);
  } else if (topic === '/series/risk') {
    near(msg.r_plus_norm, ts.col('r_plus_norm')[row], 1e-12, `r_plus_norm at row ${row}`);
    check(msg.region === ts.rows[row][ts.header.indexOf('region')], `region at row ${row}`);
  } else if (topic === '/series/joints') {
    for (const d of dofs) near(msg.q[d], ts.col('q_' + d)[row], 1e-12, `q_${d} at row ${row}`);
  } else if (topic === '/series/tracking') {
    near(msg.tracking_error, ts.col('tracking_error')[row], 1e-12, `tracking_error at row ${row}`);
  } else if (topic === '/tf') {
    check(msg.transforms.length > 0 && msg.transforms.every((x) => x.parent_frame_id === 'world'), `/tf at row ${row}`);
  } else if (topic === '/robot/bodies') {
    check(msg.entities.length > 0 && msg.entities.every((e) => e.frame_id === 'world' && e.cylinders.length + e.spheres.length + e.cubes.length + e.triangles.length > 0),
      `/robot/bodies at row ${row}`);
    // A capsule: one cylinder, two spheres of its diameter at the cylinder's ends.
    for (const e of msg.entities.filter((x) => x.cylinders.length === 1)) {
      const c = e.cylinders[0], [s0, s1] = e.spheres;
      const mid = ['x', 'y', 'z'].map((k) => (s0.pose.position[k] + s1.pose.position[k]) / 2);
      near(c.pose.position.x, mid[0], 2e-5, `${e.id}: cylinder centre x`);
      near(Math.hypot(...['x', 'y', 'z'].map((k) => s0.pose.position[k] - s1.pose.position[k])), c.size.z, 3e-5, `${e.id}: cylinder length`);
      near(s0.size.x, c.size.x, 1e-12, `${e.id}: sphere diameter`);
    }
  } else if (topic === '/people/bodies') {
    // Each shown body at its logged place: a capsule's cylinder centre is the middle of its two end points.
    for (const e of msg.entities) {
      if (e.cylinders.length !== 1) continue;
      const ax = ts.col(e.id + '_ax')[row], bx = ts.col(e.id + '_bx')[row];
      near(e.cylinders[0].pose.position.x, (ax + bx) / 2, 1e-5, `${e.id} centre x at row ${row}`);  // geometry to 10 µm
    }
    for (const d of msg.deletions) check(ts.col(d.id + '_visible')[row] === 0, `${d.id} deleted while visible at row ${row}`);
    // Every person's body in every message, shown or deleted.
    if (peopleBodies < 0) peopleBodies = msg.entities.length + msg.deletions.length;
    check(peopleBodies > 0 && msg.entities.length + msg.deletions.length === peopleBodies,
      `/people/bodies: ${msg.entities.length} shown + ${msg.deletions.length} deleted at row ${row}, ${peopleBodies} before`);
  } else if (topic === '/risk/pairs') {
    const lines = msg.entities[0].lines[0];
    check(lines.points.length === 2 * (pairsAt.get(t[row]) ?? 0), `/risk/pairs: ${lines.points.length} points at row ${row}, pairs.csv has ${pairsAt.get(t[row]) ?? 0} pairs`);
  }
}
for (const [topic, count] of countOf) check(seen.get(topic) === count, `${topic}: read ${seen.get(topic)}, statistics ${count}`);

// The stream reader, record by record, from the magic to the footer.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const ops = new Map();
let streamed = 0;
for (let r; (r = stream.nextRecord());) {
  ops.set(r.type, (ops.get(r.type) ?? 0) + 1);
  if (r.type === 'Message') streamed++;
}
check(stream.done(), 'the stream reader reached the end');
check(streamed === Number(stats.messageCount), `stream reader: ${streamed} messages, statistics ${stats.messageCount}`);
check(ops.get('Footer') === 1 && ops.get('DataEnd') === 1 && ops.get('Header') === 1, 'one header, data end and footer');

console.log(`${file}: ${bytes.length} bytes, ${stats.messageCount} messages in ${stats.chunkCount} chunks on ${reader.channelsById.size} channels; ` +
  `${n} rows, ${compared} messages compared with the run folder; records: ${JSON.stringify(Object.fromEntries(ops))}`);
if (failures) {
  console.error(`${failures} checks failed`);
  process.exit(1);
}
