#!/usr/bin/env node
// Recording and report tests of omni, checked with the ecosystem's own readers:
// @mcap/core (Foxglove's MCAP library) reads the files, @foxglove/ros2idl-parser parses
// the ros2idl schemas and @foxglove/rosmsg2-serialization decodes every CDR message.
//
//   node check_recording.js MODE --omni BIN --source DIR --work DIR
//   MODE: launch_record | report_reference | sigterm | replay
//
// Every child process is killed and reaped on every path (see `children`).
'use strict';
const fs = require('fs');
const path = require('path');
const { spawn } = require('child_process');

function requirePackage(name) {
  try {
    return require(name);
  } catch (e) {
    fail(`npm package ${name} is missing (${e.message}); test/recording/CMakeLists.txt installs it at ` +
         'configure time with `npm install --prefix <build>/test/recording/npm`: re-run cmake with npm available');
  }
}

function fail(msg) {
  console.error('FAIL: ' + msg);
  process.exitCode = 1;
  throw new Error(msg);
}
function check(cond, msg) { if (!cond) fail(msg); }

// --- arguments ---------------------------------------------------------------
const mode = process.argv[2];
const opt = {};
for (let i = 3; i < process.argv.length; i += 2) opt[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const k of ['omni', 'source', 'work']) if (!opt[k]) { console.error(`missing --${k}`); process.exit(2); }
if (!process.env.OMNI_FASTDDS_PROFILE) { console.error('OMNI_FASTDDS_PROFILE must be set (loopback only)'); process.exit(2); }

const { McapIndexedReader, McapStreamReader } = requirePackage('@mcap/core');
const { parseRos2idl } = requirePackage('@foxglove/ros2idl-parser');
const { MessageReader } = requirePackage('@foxglove/rosmsg2-serialization');

// --- child processes -----------------------------------------------------------
const children = new Set();
process.on('exit', () => { for (const c of children) try { c.kill('SIGKILL'); } catch (_) {} });

function start(args, extra = {}) {
  const c = spawn(opt.omni, args, { stdio: extra.stdio || ['ignore', 'pipe', 'inherit'] });
  children.add(c);
  c.stdoutText = '';
  if (c.stdout) c.stdout.on('data', (d) => { c.stdoutText += d; });
  c.done = new Promise((resolve) => c.on('exit', (code, signal) => { children.delete(c); resolve({ code, signal }); }));
  return c;
}
async function finish(c, what, timeoutMs = 60000) {
  let timer;
  const timeout = new Promise((resolve) => { timer = setTimeout(() => resolve(null), timeoutMs); });
  const r = await Promise.race([c.done, timeout]);
  clearTimeout(timer);
  if (r === null) { c.kill('SIGKILL'); await c.done; fail(`${what} did not finish within ${timeoutMs} ms`); }
  return r;
}
async function run(args, what) {
  const c = start(args);
  const r = await finish(c, what);
  check(r.code === 0, `${what} exited with ${r.code} (signal ${r.signal})`);
  return c.stdoutText;
}
// `omni record` with --ready-fd 3: resolves once its readers exist.
async function startRecorder(file, extraArgs = []) {
  const c = start(['record', file, '--ready-fd', '3', ...extraArgs], { stdio: ['ignore', 'inherit', 'inherit', 'pipe'] });
  await new Promise((resolve, reject) => {
    c.stdio[3].once('data', resolve);
    c.once('exit', () => reject(new Error('omni record exited before it was ready')));
  }).catch((e) => fail(e.message));
  return c;
}

// --- MCAP helpers ----------------------------------------------------------------
class BufferReadable {
  constructor(buf) { this.buf = buf; }
  async size() { return BigInt(this.buf.length); }
  async read(offset, length) { return this.buf.subarray(Number(offset), Number(offset + length)); }
}
async function openIndexed(file) {
  return McapIndexedReader.Initialize({ readable: new BufferReadable(fs.readFileSync(file)) });
}
// All messages, decoded with Foxglove's parsers: [{topic, schema, sequence, logTime, publishTime, data, msg}]
async function decodeAll(file) {
  const reader = await openIndexed(file);
  check(reader.header.profile === 'ros2', `${file}: profile '${reader.header.profile}', expected ros2`);
  const decoders = new Map();
  const out = [];
  for await (const m of reader.readMessages()) {
    const ch = reader.channelsById.get(m.channelId);
    if (!decoders.has(ch.id)) {
      const sc = reader.schemasById.get(ch.schemaId);
      check(sc && sc.encoding === 'ros2idl', `${ch.topic}: schema encoding ${sc && sc.encoding}`);
      check(ch.messageEncoding === 'cdr', `${ch.topic}: message encoding ${ch.messageEncoding}`);
      decoders.set(ch.id, { schema: sc.name, reader: new MessageReader(parseRos2idl(new TextDecoder().decode(sc.data))) });
    }
    const d = decoders.get(ch.id);
    out.push({ topic: ch.topic, schema: d.schema, sequence: m.sequence, logTime: m.logTime,
               publishTime: m.publishTime, data: m.data, msg: d.reader.readMessage(m.data) });
  }
  return { reader, messages: out };
}

function readLog(file) {
  return fs.readFileSync(file, 'utf8').split('\n').map((l) => l.trim()).filter((l) => l.length)
    .map((l) => l.split(/\s+/).map(Number));
}
function byTopic(messages, topic) { return messages.filter((m) => m.topic === topic); }
function firstBySeq(list, what) {
  const m = new Map();
  for (const x of list) { const k = Number(x.msg.seq); if (!m.has(k)) m.set(k, x.msg); }
  return m;
}
function sameArray(a, log, col, what) {
  for (let i = 0; i < 3; ++i) {
    if (a[i] !== log[col + i]) fail(`${what}[${i}] = ${a[i]} in the recording, ${log[col + i]} in the log`);
  }
}

// --- tests ------------------------------------------------------------------------
const launchFile = path.join(opt.source, 'bringup/paper_container.yaml');

// Both layouts: one container process, and one process per component (where a writer in
// another process must also be matched with the recorder before its first sample).
async function launchRecord() {
  for (const file of ['paper_container.yaml', 'paper_processes.yaml']) await launchRecordOne(file);
}

async function launchRecordOne(launchName) {
  const launchFile = path.join(opt.source, 'bringup', launchName);
  const dir = path.join(opt.work, 'launch_record', launchName);
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const file = path.join(dir, 'run.mcap');
  await run(['launch', launchFile, '--log-dir', dir, '--record', file], 'omni launch --record');
  check(!fs.existsSync(file + '.active'), 'the .active file was left behind');
  const log = readLog(path.join(dir, 'omni.log'));
  const n = log.length;
  check(n > 100, `only ${n} log rows`);
  const { reader, messages } = await decodeAll(file);
  check(BigInt(messages.length) === reader.statistics.messageCount,
        `read ${messages.length} messages, Statistics says ${reader.statistics.messageCount}`);
  const expect = {
    '/omni/reference': ['omni_msgs/msg/Reference', n], '/omni/state_estimate': ['omni_msgs/msg/StateEstimate', n],
    '/omni/controller_status': ['omni_msgs/msg/ControllerStatus', n], '/omni/wheel_command': ['omni_msgs/msg/WheelCommand', n],
    '/omni/measured_pose': ['omni_msgs/msg/MeasuredPose', n + 1], '/omni/ground_truth': ['omni_msgs/msg/GroundTruth', n + 1],
    '/clock': ['rosgraph_msgs/msg/Clock', n + 1],
  };
  for (const [topic, [schema, count]] of Object.entries(expect)) {
    const list = byTopic(messages, topic);
    check(list.length > 0, `no messages on ${topic}`);
    check(list[0].schema === schema, `${topic}: schema ${list[0].schema}, expected ${schema}`);
    if (topic === '/clock') {
      // builtin_interfaces/Time decodes as {sec, nsec} in Foxglove's readers.
      const stamps = new Set(list.map((m) => m.msg.clock.sec * 1e9 + (m.msg.clock.nsec ?? m.msg.clock.nanosec)));
      check(stamps.size === count, `/clock: ${stamps.size} distinct stamps, expected ${count}`);
      continue;
    }
    // Every seq from 0 on, no gap: the controller's outputs exactly one per logged step; the
    // other components may also answer the final step (N), which the controller does not log.
    const seqs = firstBySeq(list);
    for (let k = 0; k < seqs.size; ++k) check(seqs.has(k), `${topic}: seq ${k} missing (of ${seqs.size})`);
    if (topic === '/omni/controller_status' || topic === '/omni/wheel_command')
      check(seqs.size === count, `${topic}: ${seqs.size} distinct seqs, expected ${count}`);
    else
      check(seqs.size === n || seqs.size === n + 1, `${topic}: ${seqs.size} distinct seqs, expected ${n} or ${n + 1}`);
  }
  for (const m of messages) check(m.logTime > 0n && m.publishTime > 0n && m.publishTime <= m.logTime + 1000000000n,
                                  `${m.topic}: implausible log/publish time ${m.logTime}/${m.publishTime}`);
  // Values: every step as the controller logged it (34-column log, %.17g round-trips).
  const status = firstBySeq(byTopic(messages, '/omni/controller_status'));
  const command = firstBySeq(byTopic(messages, '/omni/wheel_command'));
  const reference = firstBySeq(byTopic(messages, '/omni/reference'));
  const estimate = firstBySeq(byTopic(messages, '/omni/state_estimate'));
  for (let k = 0; k < n; ++k) {
    const row = log[k];
    check(status.get(k).t === row[0], `step ${k}: t ${status.get(k).t} vs ${row[0]}`);
    sameArray(estimate.get(k).q, row, 1, `state_estimate(${k}).q`);
    sameArray(reference.get(k).q, row, 7, `reference(${k}).q`);
    sameArray(status.get(k).q_err, row, 16, `controller_status(${k}).q_err`);
    sameArray(status.get(k).s, row, 22, `controller_status(${k}).s`);
    sameArray(command.get(k).torque, row, 25, `wheel_command(${k}).torque`);
    sameArray(command.get(k).wheel_speed_rpm, row, 28, `wheel_command(${k}).wheel_speed_rpm`);
    sameArray(status.get(k).d_hat, row, 31, `controller_status(${k}).d_hat`);
  }
  // omni's own decoder: the recording turns back into the very same log, byte for byte.
  const out = path.join(dir, 'report');
  await run(['report', file, file, '--out', out], 'omni report on the recording');
  check(fs.readFileSync(path.join(out, 'intelligent.log')).equals(fs.readFileSync(path.join(dir, 'omni.log'))),
        'omni report: the log decoded from the recording differs from the controller\'s log');
  console.log(`ok: ${launchName}: ${messages.length} messages on ${Object.keys(expect).length} topics, ${n} steps equal to the log`);
}

function pngSize(file) {
  const b = fs.readFileSync(file);
  check(b.length > 1000 && b.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])),
        `${file} is not a PNG`);
  check(b.toString('ascii', 12, 16) === 'IHDR', `${file}: no IHDR chunk`);
  return [b.readUInt32BE(16), b.readUInt32BE(20)];
}

async function reportReference() {
  const dir = path.join(opt.work, 'report_reference');
  fs.rmSync(dir, { recursive: true, force: true });
  const ref = path.join(opt.source, '../shared/reference-data');
  const text = await run(['report', path.join(ref, 'robotino_conventional.txt'), path.join(ref, 'robotino_intelligent.txt'),
                          '--out', dir], 'omni report --out');
  // The plain report is unchanged by --out.
  const plain = await run(['report', path.join(ref, 'robotino_conventional.txt'), path.join(ref, 'robotino_intelligent.txt')],
                          'omni report');
  check(text === plain, 'omni report prints something else with --out');
  const table = { E_x: ['32.39', '1.35', '95.83'], E_y: ['32.32', '1.23', '96.19'], E_phi: ['397.45', '1.09', '99.73'] };
  const md = fs.readFileSync(path.join(dir, 'report.md'), 'utf8');
  for (const [row, v] of Object.entries(table)) {
    const m = text.match(new RegExp(`^${row}\\s+(\\S+)\\s+(\\S+)\\s+(\\S+)`, 'm'));
    check(m && m[1] === v[0] && m[2] === v[1] && m[3] === v[2], `${row}: got ${m && m.slice(1)}, expected ${v}`);
    check(md.includes(`| ${row} | ${v[0]} | ${v[1]} | ${v[2]} |`), `report.md lacks the ${row} row`);
  }
  const figures = JSON.parse(fs.readFileSync(path.join(dir, 'figures.json'), 'utf8')).figures;
  const expected = { 'fig5a_trajectory.png': [640, 480, 1, 3], 'fig5b_tracking_error.png': [640, 480, 1, 6],
                     'fig5c_control.png': [640, 480, 1, 6], 'fig5d_d_hat.png': [640, 480, 1, 6], 'fig5.png': [1280, 960, 4, null] };
  for (const [file, [w, h, axes, lines]] of Object.entries(expected)) {
    const f = figures.find((x) => x.file === file);
    check(f, `figures.json lacks ${file}`);
    const [pw, ph] = pngSize(path.join(dir, file));
    check(pw === w && ph === h && f.width === w && f.height === h, `${file}: ${pw}x${ph}, expected ${w}x${h}`);
    check(f.axes === axes, `${file}: ${f.axes} axes, expected ${axes}`);
    if (lines !== null) check(f.lines[0] === lines, `${file}: ${f.lines[0]} lines, expected ${lines}`);
    else check(f.lines.join() === '3,6,6,6', `fig5.png lines per panel ${f.lines}`);
    if (file !== 'fig5.png') check(md.includes(`](${file})`), `report.md does not show ${file}`);
  }
  console.log('ok: Table 1 to two decimals, 5 PNGs (4 panels + 2x2 figure), report.md');
}

// A recording to play back into a recorder under test: the replayer waits until every
// topic has a subscriber, so the recorder gets messages deterministically.
async function makeSource(dir) {
  const source = path.join(dir, 'source.mcap');
  await run(['launch', launchFile, '--record', source], 'omni launch --record');
  return source;
}

async function sigterm() {
  const dir = path.join(opt.work, 'sigterm');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const source = await makeSource(dir);
  // (a) SIGTERM in the middle of a replay slowed down 20 times: the recorder stops, closes
  // the file (summary + footer) and renames it.
  const file = path.join(dir, 'term.mcap');
  const rec = await startRecorder(file);
  const player = start(['replay', source, '--rate', '0.05']);
  await new Promise((res) => setTimeout(res, 1500));
  rec.kill('SIGTERM');
  const r = await finish(rec, 'omni record after SIGTERM', 20000);
  player.kill('SIGINT');
  await finish(player, 'omni replay after SIGINT', 20000);
  check(r.code === 0, `omni record exited with ${r.code}/${r.signal} on SIGTERM`);
  check(fs.existsSync(file) && !fs.existsSync(file + '.active'), 'SIGTERM: no finished file (or .active left)');
  const { reader, messages } = await decodeAll(file);  // the indexed reader needs summary and footer
  check(reader.footer.summaryStart > 0n && reader.chunkIndexes.length > 0, 'no summary / chunk index');
  check(BigInt(messages.length) === reader.statistics.messageCount,
        `SIGTERM: read ${messages.length} messages, Statistics says ${reader.statistics.messageCount}`);
  const total = (await decodeAll(source)).messages.length;
  check(messages.length > 0 && messages.length < total,
        `SIGTERM: ${messages.length} of ${total} messages: the recording was not interrupted mid-stream`);
  // (b) SIGKILL (a crash): FILE.mcap never appears; FILE.mcap.active says so and still holds
  // the flushed chunks, readable with the streaming reader.
  const killed = path.join(dir, 'killed.mcap');
  const rec2 = await startRecorder(killed);
  await run(['replay', source], 'omni replay');
  await new Promise((res) => setTimeout(res, 1500));  // the recorder flushes once a second
  rec2.kill('SIGKILL');
  await finish(rec2, 'omni record after SIGKILL');
  check(!fs.existsSync(killed), 'SIGKILL: an unfinished recording carries the final name');
  const stream = new McapStreamReader();
  stream.append(fs.readFileSync(killed + '.active'));
  let count = 0, footer = false, record;
  while ((record = stream.nextRecord()) !== undefined) {
    if (record.type === 'Message') ++count;
    if (record.type === 'Footer') footer = true;
  }
  check(count === total && !footer, `SIGKILL: ${count} of ${total} messages in the .active file, footer ${footer}`);
  console.log(`ok: SIGTERM -> complete file (${messages.length} of ${total} messages); ` +
              `SIGKILL -> .active with all ${count} messages recoverable`);
}

async function replay() {
  const dir = path.join(opt.work, 'replay');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const original = await makeSource(dir);
  const copy = path.join(dir, 'replayed.mcap');
  const rec = await startRecorder(copy);
  const t0 = Date.now();
  await run(['replay', original, '--rate', '2'], 'omni replay');
  const elapsed = Date.now() - t0;
  rec.kill('SIGINT');
  const r = await finish(rec, 'omni record after SIGINT', 20000);
  check(r.code === 0, `omni record exited with ${r.code}`);
  const a = (await decodeAll(original)).messages, b = (await decodeAll(copy)).messages;
  const topics = [...new Set(a.map((m) => m.topic))];
  // Arrival order per topic is the MCAP sequence (log times of one topic can tie or
  // interleave across Fast DDS receive threads; readMessages() sorts by log time).
  const inOrder = (list) => list.sort((p, q) => p.sequence - q.sequence);
  for (const t of topics) {
    const x = inOrder(byTopic(a, t)), y = inOrder(byTopic(b, t));
    check(x.length === y.length, `${t}: ${x.length} recorded, ${y.length} received from the replay`);
    for (let i = 0; i < x.length; ++i) check(Buffer.from(x[i].data).equals(Buffer.from(y[i].data)), `${t}: message ${i} differs`);
  }
  // Pace: at --rate 2 the replay takes about half the recorded span (and not much less).
  const span = Number(a[a.length - 1].logTime - a[0].logTime) / 1e6;
  check(elapsed >= span / 2 * 0.9, `replay took ${elapsed} ms for a ${span.toFixed(0)} ms recording at rate 2`);
  console.log(`ok: ${b.length} messages on ${topics.length} topics replayed byte for byte (span ${span.toFixed(0)} ms, replay ${elapsed} ms)`);
}

const modes = { launch_record: launchRecord, report_reference: reportReference, sigterm, replay };
if (!modes[mode]) { console.error(`unknown mode ${mode}; one of ${Object.keys(modes)}`); process.exit(2); }
modes[mode]().then(() => process.exit(process.exitCode || 0), (e) => { if (!process.exitCode) console.error(e); process.exit(1); });
