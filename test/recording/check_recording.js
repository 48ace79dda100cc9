#!/usr/bin/env node
// Recording and report tests of omni, checked with the ecosystem's own readers:
// @mcap/core (Foxglove's MCAP library, with @foxglove/wasm-zstd and @foxglove/wasm-lz4 for
// compressed chunks) reads the files, @foxglove/rosmsg parses the ros2msg schemas
// (parse(text, {ros2: true})) and @foxglove/ros2idl-parser the ros2idl ones,
// @foxglove/rosmsg2-serialization decodes every CDR message from those definitions alone,
// and `yaml` parses offered_qos_profiles and the rosbag2 metadata.
//
//   node check_recording.js MODE --omni BIN --source DIR --work DIR
//   MODE: launch_record | realtime_record | ros_topics | report_reference | sigterm | replay | replay_options |
//         compression | split | cli_errors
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
const { parse: parseRosmsg } = requirePackage('@foxglove/rosmsg');
const { MessageReader } = requirePackage('@foxglove/rosmsg2-serialization');
const zstd = requirePackage('@foxglove/wasm-zstd');
const lz4 = requirePackage('@foxglove/wasm-lz4');
const YAML = requirePackage('yaml');
const decompressHandlers = {
  zstd: (buf, size) => zstd.decompress(buf, Number(size)),
  lz4: (buf, size) => lz4(buf, Number(size)),
};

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
  await zstd.isLoaded;
  await lz4.isLoaded;
  return McapIndexedReader.Initialize({ readable: new BufferReadable(fs.readFileSync(file)), decompressHandlers });
}
// The message definitions of a schema, parsed from its text alone.
function definitions(sc) {
  const text = new TextDecoder().decode(sc.data);
  if (sc.encoding === 'ros2msg') return parseRosmsg(text, { ros2: true });
  if (sc.encoding === 'ros2idl') return parseRos2idl(text);
  fail(`${sc.name}: schema encoding ${sc.encoding}`);
}
// All messages (CRCs validated), decoded with Foxglove's parsers:
// [{topic, schema, sequence, logTime, publishTime, data, msg}]
async function decodeAll(file, encoding = 'ros2msg') {
  const reader = await openIndexed(file);
  check(reader.header.profile === 'ros2', `${file}: profile '${reader.header.profile}', expected ros2`);
  const decoders = new Map();
  const out = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const ch = reader.channelsById.get(m.channelId);
    if (!decoders.has(ch.id)) {
      const sc = reader.schemasById.get(ch.schemaId);
      check(sc && sc.encoding === encoding, `${ch.topic}: schema encoding ${sc && sc.encoding}, expected ${encoding}`);
      check(ch.messageEncoding === 'cdr', `${ch.topic}: message encoding ${ch.messageEncoding}`);
      decoders.set(ch.id, { schema: sc.name, reader: new MessageReader(definitions(sc)) });
    }
    const d = decoders.get(ch.id);
    out.push({ topic: ch.topic, schema: d.schema, sequence: m.sequence, logTime: m.logTime,
               publishTime: m.publishTime, data: m.data, msg: d.reader.readMessage(m.data) });
  }
  return { reader, messages: out };
}

// offered_qos_profiles of every channel: YAML, one entry per publisher, rosbag2's keys with
// Humble's integer enums; returns {topic: [profiles]}.
const QOS_KEYS = ['history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan', 'liveliness',
                  'liveliness_lease_duration', 'avoid_ros_namespace_conventions'];
function offeredQos(reader) {
  const out = {};
  for (const ch of reader.channelsById.values()) {
    const text = ch.metadata.get('offered_qos_profiles');
    check(text !== undefined, `${ch.topic}: no offered_qos_profiles metadata`);
    const profiles = YAML.parse(text);
    check(Array.isArray(profiles) && profiles.length >= 1, `${ch.topic}: offered_qos_profiles is not a list of publishers: ${text}`);
    for (const p of profiles) {
      for (const k of QOS_KEYS) check(k in p, `${ch.topic}: offered_qos_profiles lacks ${k}`);
      for (const k of ['deadline', 'lifespan', 'liveliness_lease_duration'])
        check(Number.isInteger(p[k].sec) && Number.isInteger(p[k].nsec), `${ch.topic}: ${k} is not {sec, nsec}`);
    }
    out[ch.topic] = profiles;
  }
  return out;
}

// The rosbag2 Metadata record (Humble's ROS_DISTRO, later distributions' serialized_metadata).
async function rosbag2Metadata(reader) {
  check(reader.metadataIndexes.some((m) => m.name === 'rosbag2'), 'no rosbag2 Metadata record in the summary');
  const records = [];
  for await (const m of reader.readMetadata({ name: 'rosbag2' })) records.push(m);
  check(records.length === 1, `${records.length} rosbag2 Metadata records`);
  const md = records[0].metadata;
  check(md.get('ROS_DISTRO') === 'humble', `rosbag2 ROS_DISTRO ${md.get('ROS_DISTRO')}`);
  const bag = YAML.parse(md.get('serialized_metadata'));
  check(bag.version === 5 && bag.storage_identifier === 'mcap', 'serialized_metadata is not rosbag2 BagMetadata v5');
  check(BigInt(bag.message_count) === reader.statistics.messageCount,
        `serialized_metadata message_count ${bag.message_count} vs Statistics ${reader.statistics.messageCount}`);
  return bag;
}

// A seek by time through the summary (chunk indexes): exactly the messages of the window.
async function checkSeek(reader, all, startTime, endTime) {
  let n = 0;
  for await (const m of reader.readMessages({ startTime, endTime })) {
    check(m.logTime >= startTime && m.logTime <= endTime, `seek [${startTime}, ${endTime}] returned log time ${m.logTime}`);
    ++n;
  }
  const expected = all.filter((m) => m.logTime >= startTime && m.logTime <= endTime).length;
  check(n === expected && n > 0, `seek [${startTime}, ${endTime}]: ${n} messages, expected ${expected}`);
  return n;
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
const NS = 1000000000n;
const stampNs = (t) => BigInt(t.sec) * NS + BigInt(t.nsec ?? t.nanosec);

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
  const { reader, messages } = await decodeAll(file);  // ros2msg: parsed by @foxglove/rosmsg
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
      // builtin_interfaces/Time decodes as {sec, nanosec} (ros2msg) or {sec, nsec}.
      const stamps = new Set(list.map((m) => stampNs(m.msg.clock)));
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
  // Time: lockstep, so log time is the sim time of each message's step (its stamp) and the
  // recording spans the simulated duration within one control period; publish time is the
  // wall clock.
  const period = log[1][0] - log[0][0];
  let first = messages[0].logTime, last = messages[0].logTime;
  for (const m of messages) {
    if (m.logTime < first) first = m.logTime;
    if (m.logTime > last) last = m.logTime;
    check(m.publishTime > 1600000000n * NS, `${m.topic}: publish time ${m.publishTime} is not the wall clock`);
    const stamp = m.msg.stamp ?? m.msg.clock;
    if (stamp && m.topic !== '/diagnostics')
      check(m.logTime === stampNs(stamp), `${m.topic}: log time ${m.logTime} is not its step's sim time ${stampNs(stamp)}`);
  }
  const span = Number(last - first) / 1e9, simulated = n * period;
  check(Math.abs(span - simulated) <= period + 1e-9,
        `the recording spans ${span} s of log time; the run simulated ${simulated} s (control period ${period} s)`);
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
  // QoS: the control path's writers offer RELIABLE, VOLATILE, AUTOMATIC liveliness, infinite
  // deadline (lockstep); history and depth are not announced by discovery (Humble: 3, 0).
  const qos = offeredQos(reader);
  for (const topic of Object.keys(expect)) {
    for (const p of qos[topic]) {
      check(p.reliability === 1 && p.durability === 2 && p.liveliness === 1 && p.history === 3 && p.depth === 0 &&
            p.deadline.sec === 9223372036 && p.deadline.nsec === 854775807 && p.avoid_ros_namespace_conventions === false,
            `${topic}: offered QoS ${JSON.stringify(p)} is not the control path's`);
    }
  }
  const bag = await rosbag2Metadata(reader);
  check(bag.topics_with_message_count.length === reader.channelsById.size, 'serialized_metadata lists other topics');
  const seek = await checkSeek(reader, messages, 30n * NS, 31n * NS);
  // omni bag info, like ros2 bag info.
  const info = await run(['bag', 'info', file], 'omni bag info');
  check(info.includes(`Messages:          ${messages.length}\n`), `omni bag info: message count missing:\n${info}`);
  check(/Status: +complete/.test(info) && /Compression: +none/.test(info) && /Schema encoding: +ros2msg/.test(info),
        `omni bag info: status/compression/encoding:\n${info}`);
  check(new RegExp(`Duration: +${span.toFixed(1)}`).test(info), `omni bag info: duration is not ${span}:\n${info}`);
  for (const [topic, [schema]] of Object.entries(expect)) {
    const count = byTopic(messages, topic).length;
    check(info.includes(`Topic: ${topic} | Type: ${schema} | Count: ${count} | Frequency: `) &&
          new RegExp(`Topic: ${topic} [^\n]*QoS: \\d+ publishers?, reliable, volatile`).test(info),
          `omni bag info: ${topic} line wrong:\n${info}`);
  }
  // omni's own decoder: the recording turns back into the very same log, byte for byte.
  const out = path.join(dir, 'report');
  await run(['report', file, file, '--out', out], 'omni report on the recording');
  check(fs.readFileSync(path.join(out, 'intelligent.log')).equals(fs.readFileSync(path.join(dir, 'omni.log'))),
        'omni report: the log decoded from the recording differs from the controller\'s log');
  console.log(`ok: ${launchName}: ${messages.length} messages on ${reader.channelsById.size} topics, ${n} steps equal ` +
              `to the log, log time spans ${span} s (simulated ${simulated.toFixed(1)} s), ${seek} messages in a 1 s seek`);
}

// A realtime run keeps the wall clock as log time, and its writers' QoS (the realtime
// control path's DEADLINE, the wheel_command writer's liveliness lease) is in
// offered_qos_profiles.
async function realtimeRecord() {
  const dir = path.join(opt.work, 'realtime_record');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const file = path.join(dir, 'run.mcap');
  const scale = 10;
  const before = BigInt(Date.now()) * 1000000n;
  await run(['launch', path.join(opt.source, 'bringup/paper_realtime.yaml'), '--arg', `time_scale=${scale}`,
             '--log-dir', dir, '--record', file], 'omni launch paper_realtime.yaml --record');
  const after = BigInt(Date.now()) * 1000000n;
  const { reader, messages } = await decodeAll(file);
  check(messages.length > 1000, `only ${messages.length} messages`);
  for (const m of messages)
    check(m.logTime >= before && m.logTime <= after, `${m.topic}: log time ${m.logTime} is not the wall clock of the run`);
  const qos = offeredQos(reader);
  const deadline = 1.5 * 0.1 / scale;  // 1.5 control periods of wall time (timing.hpp)
  const ns = (d) => d.sec * 1e9 + d.nsec;
  for (const topic of ['/omni/wheel_command', '/omni/state_estimate']) {
    check(qos[topic].length === 1 && Math.abs(ns(qos[topic][0].deadline) - deadline * 1e9) < 1000,
          `${topic}: offered deadline ${JSON.stringify(qos[topic][0].deadline)}, expected ${deadline} s`);
  }
  const cmd = qos['/omni/wheel_command'][0];
  check(cmd.liveliness === 1 && ns(cmd.liveliness_lease_duration) === 0.1e9,
        `wheel_command liveliness ${cmd.liveliness}, lease ${JSON.stringify(cmd.liveliness_lease_duration)}: expected AUTOMATIC, 0.1 s`);
  const span = Number(reader.statistics.messageEndTime - reader.statistics.messageStartTime) / 1e9;
  console.log(`ok: paper_realtime.yaml at x${scale}: ${messages.length} messages over ${span.toFixed(2)} s of wall-clock ` +
              `log time; wheel_command offers deadline ${deadline * 1e3} ms and a 0.1 s liveliness lease`);
}

// bringup/paper_ros.yaml: the ROS 2 types are recorded by default (/tf, /omni/odom,
// /omni/reference_path, /diagnostics), decoded from their ros2msg schemas.
async function rosTopics() {
  const dir = path.join(opt.work, 'ros_topics');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const file = path.join(dir, 'run.mcap');
  await run(['launch', path.join(opt.source, 'bringup/paper_ros.yaml'), '--log-dir', dir, '--record', file],
            'omni launch paper_ros.yaml --record');
  const log = readLog(path.join(dir, 'omni.log'));
  const { reader, messages } = await decodeAll(file);
  const types = { '/tf': 'tf2_msgs/msg/TFMessage', '/omni/odom': 'nav_msgs/msg/Odometry',
                  '/omni/reference_path': 'nav_msgs/msg/Path', '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray' };
  for (const [topic, type] of Object.entries(types)) {
    const list = byTopic(messages, topic);
    check(list.length > 0 && list[0].schema === type, `${topic}: ${list.length} messages of ${list[0] && list[0].schema}`);
  }
  // Odometry k is the state estimate of step k, from its first sample on (sim-time stamps).
  const odom = byTopic(messages, '/omni/odom');
  check(odom.length >= log.length, `/omni/odom: ${odom.length} messages for ${log.length} steps`);
  for (let k = 0; k < log.length; ++k) {
    const o = odom[k].msg;
    check(o.pose.pose.position.x === log[k][1] && o.pose.pose.position.y === log[k][2],
          `odom ${k}: position ${o.pose.pose.position.x}, ${o.pose.pose.position.y} vs the log's ${log[k][1]}, ${log[k][2]}`);
    check(odom[k].logTime === stampNs(o.header.stamp), `odom ${k}: log time is not its sim-time stamp`);
    check(o.header.frame_id === 'omni/odom' && o.child_frame_id === 'omni/base_link', `odom ${k}: frames`);
  }
  const tf = byTopic(messages, '/tf');
  check(tf[0].msg.transforms[0].transform.translation.x === log[0][1], '/tf: first transform is not step 0');
  const path0 = byTopic(messages, '/omni/reference_path').pop().msg;
  check(path0.poses.length > 0 && path0.poses[0].pose.position.x === log[0][7], '/omni/reference_path: first pose');
  const diag = byTopic(messages, '/diagnostics');
  check(diag.every((d) => d.msg.status.length > 0 && d.msg.status[0].name.startsWith('/omni/')), '/diagnostics: statuses');
  const qos = offeredQos(reader);
  check(qos['/omni/reference_path'].every((p) => p.reliability === 1 && p.durability === 2), 'reference_path QoS');
  console.log(`ok: paper_ros.yaml: ${Object.keys(types).map((t) => `${t} ${byTopic(messages, t).length}`).join(', ')} ` +
              `of ${messages.length} messages on ${reader.channelsById.size} topics`);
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
  // Per figure: pixels, axes, lines per axes. (b): x/y (mm) beside phi (rad) above two log
  // |error| axes; (d): x/y (m/s^2) above phi (rad/s^2) (issue 20: one unit per axis).
  const expected = { 'fig5a_trajectory.png': [640, 480, 1, '3'], 'fig5b_tracking_error.png': [640, 480, 4, '4,2,2,2'],
                     'fig5c_control.png': [640, 480, 1, '6'], 'fig5d_d_hat.png': [640, 480, 2, '4,2'],
                     'fig5.png': [1280, 960, 8, '3,4,2,2,2,6,4,2'] };
  for (const [file, [w, h, axes, lines]] of Object.entries(expected)) {
    const f = figures.find((x) => x.file === file);
    check(f, `figures.json lacks ${file}`);
    const [pw, ph] = pngSize(path.join(dir, file));
    check(pw === w && ph === h && f.width === w && f.height === h, `${file}: ${pw}x${ph}, expected ${w}x${h}`);
    check(f.axes === axes, `${file}: ${f.axes} axes, expected ${axes}`);
    check(f.lines.join() === lines, `${file}: lines per axes ${f.lines}, expected ${lines}`);
    if (file !== 'fig5.png') check(md.includes(`](${file})`), `report.md does not show ${file}`);
  }
  // The robot experiment is the paper's Fig. 7: --figure 7 names and titles it so.
  const dir7 = path.join(opt.work, 'report_reference_fig7');
  fs.rmSync(dir7, { recursive: true, force: true });
  await run(['report', path.join(ref, 'robotino_conventional.txt'), path.join(ref, 'robotino_intelligent.txt'),
             '--out', dir7, '--figure', '7'], 'omni report --figure 7');
  const files7 = JSON.parse(fs.readFileSync(path.join(dir7, 'figures.json'), 'utf8')).figures.map((f) => f.file);
  check(files7.join() === 'fig7a_trajectory.png,fig7b_tracking_error.png,fig7c_control.png,fig7d_d_hat.png,fig7.png',
        `--figure 7 wrote ${files7}`);
  for (const f of files7) pngSize(path.join(dir7, f));
  check(fs.readFileSync(path.join(dir7, 'report.md'), 'utf8').includes('](fig7b_tracking_error.png)'),
        'report.md of --figure 7 does not show fig7b');
  console.log('ok: Table 1 to two decimals, 5 PNGs (4 panels + 2x2 figure), report.md; --figure 7 names Fig. 7');
}


// A recording to play back into a recorder under test: the replayer waits until every
// topic has a subscriber, so the recorder gets messages deterministically.
async function makeSource(dir) {
  const source = path.join(dir, 'source.mcap');
  await run(['launch', launchFile, '--record', source], 'omni launch --record');
  return source;
}

function streamCount(file) {
  const stream = new McapStreamReader({ decompressHandlers });
  stream.append(fs.readFileSync(file));
  let count = 0, footer = false, record;
  while ((record = stream.nextRecord()) !== undefined) {
    if (record.type === 'Message') ++count;
    if (record.type === 'Footer') footer = true;
  }
  return { count, footer };
}

async function sigterm() {
  const dir = path.join(opt.work, 'sigterm');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const source = await makeSource(dir);
  const total = (await decodeAll(source)).messages.length;
  // (a) SIGTERM in the middle of a replay slowed down (the 60 s run at rate 0.5): the
  // recorder stops, closes the file (summary + footer) and renames it.
  const file = path.join(dir, 'term.mcap');
  const rec = await startRecorder(file);
  const player = start(['replay', source, '--rate', '0.5']);
  await new Promise((res) => setTimeout(res, 4000));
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
  check(messages.length > 0 && messages.length < total,
        `SIGTERM: ${messages.length} of ${total} messages: the recording was not interrupted mid-stream`);
  // (b) SIGKILL (a crash), compressed: FILE.mcap never appears; FILE.mcap.active says so and
  // still holds the flushed chunks. omni bag info calls it recoverable; omni bag reindex
  // turns it into a complete FILE.mcap that the indexed (seeking) reader opens whole.
  const killed = path.join(dir, 'killed.mcap');
  const rec2 = await startRecorder(killed, ['--compression', 'zstd']);
  await run(['replay', source, '--rate', '0'], 'omni replay --rate 0');
  await new Promise((res) => setTimeout(res, 1500));  // the recorder flushes once a second
  rec2.kill('SIGKILL');
  await finish(rec2, 'omni record after SIGKILL');
  check(!fs.existsSync(killed), 'SIGKILL: an unfinished recording carries the final name');
  const s = streamCount(killed + '.active');
  check(s.count === total && !s.footer, `SIGKILL: ${s.count} of ${total} messages in the .active file, footer ${s.footer}`);
  const info = await run(['bag', 'info', killed + '.active'], 'omni bag info on the .active file');
  check(/Status: +recoverable/.test(info) && info.includes(`Messages:          ${total}\n`),
        `omni bag info does not report a recoverable file of ${total} messages:\n${info}`);
  await run(['bag', 'reindex', killed + '.active'], 'omni bag reindex');
  check(fs.existsSync(killed) && !fs.existsSync(killed + '.active'), 'reindex: FILE.mcap missing or .active left');
  const fixed = await decodeAll(killed);
  check(fixed.messages.length === total && fixed.reader.statistics.messageCount === BigInt(total),
        `reindexed: ${fixed.messages.length} of ${total} messages`);
  check(fixed.reader.chunkIndexes.every((c) => c.compression === 'zstd'), 'reindexed chunks lost their compression');
  await checkSeek(fixed.reader, fixed.messages, fixed.messages[0].logTime, fixed.messages[0].logTime + NS);
  console.log(`ok: SIGTERM -> complete file (${messages.length} of ${total} messages); ` +
              `SIGKILL -> .active with all ${s.count} messages, recoverable; reindexed into a complete file read whole`);
}

// Messages of a topic in arrival order (the MCAP sequence: log times of one topic can tie).
const inOrder = (list) => list.sort((p, q) => p.sequence - q.sequence);
function sameMessages(a, b, topics, what) {
  for (const t of topics) {
    const x = inOrder(byTopic(a, t)), y = inOrder(byTopic(b, t));
    check(x.length === y.length, `${what}: ${t}: ${x.length} recorded, ${y.length} received`);
    for (let i = 0; i < x.length; ++i) check(Buffer.from(x[i].data).equals(Buffer.from(y[i].data)), `${what}: ${t}: message ${i} differs`);
  }
}

// Record what a replay publishes: [{messages, reader}] of the recorder's file.
async function recordReplay(dir, name, replayArgs, recordArgs = []) {
  const file = path.join(dir, name);
  const rec = await startRecorder(file, recordArgs);
  const t0 = Date.now();
  await run(['replay', ...replayArgs], `omni replay ${replayArgs.join(' ')}`);
  const elapsed = Date.now() - t0;
  rec.kill('SIGINT');
  const r = await finish(rec, 'omni record after SIGINT', 20000);
  check(r.code === 0, `omni record exited with ${r.code}`);
  return { file, elapsed, ...(await decodeAll(file, recordArgs.includes('ros2idl') ? 'ros2idl' : 'ros2msg')) };
}

// Pace and bytes: a lockstep recording replays at its robot pace (log time = sim time), here
// its last 6 s (--start-offset) at rate 1; --rate 0 replays everything byte for byte.
async function replay() {
  const dir = path.join(opt.work, 'replay');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const original = await makeSource(dir);
  const a = (await decodeAll(original)).messages;
  const topics = [...new Set(a.map((m) => m.topic))];
  const fast = await recordReplay(dir, 'fast.mcap', [original, '--rate', '0']);
  sameMessages(a, fast.messages, topics, '--rate 0');
  const span = Number(a[a.length - 1].logTime - a[0].logTime) / 1e9;
  const offset = span - 6;
  const tail = await recordReplay(dir, 'tail.mcap', [original, '--start-offset', String(offset)]);
  const expected = a.filter((m) => m.logTime >= a[0].logTime + BigInt(Math.round(offset * 1e9)));
  check(tail.messages.length === expected.length, `--start-offset ${offset}: ${tail.messages.length} messages, expected ${expected.length}`);
  check(tail.elapsed >= 6000 * 0.9, `the last 6 s of robot time replayed in ${tail.elapsed} ms at rate 1`);
  console.log(`ok: --rate 0: ${fast.messages.length} messages on ${topics.length} topics byte for byte in ${fast.elapsed} ms; ` +
              `--start-offset ${offset.toFixed(1)}: the last 6 s of a ${span.toFixed(1)} s lockstep run in ${tail.elapsed} ms`);
}

// --topics, --remap (the remapped topic is recorded from discovery), --exclude, --clock, --loop,
// and --schema-encoding ros2idl.
async function replayOptions() {
  const dir = path.join(opt.work, 'replay_options');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const original = await makeSource(dir);
  const a = (await decodeAll(original)).messages;
  const refs = byTopic(a, '/omni/reference');
  // --topics + --remap: only /omni/reference, published as /replayed/reference, which the
  // recorder (every topic by default) picks up from discovery; --exclude drops /omni/*.
  const r1 = await recordReplay(dir, 'remap.mcap',
    [original, '--rate', '0', '--topics', '/omni/reference', '--remap', '/omni/reference:=/replayed/reference'],
    ['--exclude', '^/omni/']);
  const got = byTopic(r1.messages, '/replayed/reference');
  check(r1.messages.every((m) => m.topic === '/replayed/reference'), `remap: other topics recorded: ${[...new Set(r1.messages.map((m) => m.topic))]}`);
  check(got.length > 0 && got.length <= refs.length, `remap: ${got.length} of ${refs.length} references recorded from discovery`);
  // Recorded from the moment the writer is matched: the tail of the stream, byte for byte.
  const tail = inOrder(refs).slice(refs.length - got.length);
  inOrder(got).forEach((m, i) => check(Buffer.from(m.data).equals(Buffer.from(tail[i].data)), `remap: message ${i} differs`));
  // --clock: /clock with the recording's time (ros2 bag play --clock), not the recorded one.
  const span = Number(a[a.length - 1].logTime - a[0].logTime) / 1e9;
  const r2 = await recordReplay(dir, 'clock.mcap',
    [original, '--clock', '20', '--start-offset', String(span - 2), '--topics', '/omni/reference'],
    ['--topic', '/clock', '--topic', '/omni/reference', '--schema-encoding', 'ros2idl']);
  const clocks = byTopic(r2.messages, '/clock').map((m) => Number(stampNs(m.msg.clock)) / 1e9);
  check(clocks.length >= 20, `--clock 20 for 2 s: ${clocks.length} clock messages`);
  check(clocks.every((t, i) => t >= span - 2 - 1e-6 && t <= span + 0.1 && (i === 0 || t >= clocks[i - 1])),
        `--clock: times ${clocks.slice(0, 5)}... outside [${span - 2}, ${span}] or not increasing`);
  check(!byTopic(r2.messages, '/clock').some((m) => m.msg.clock.sec === 0), '--clock: the recorded /clock was replayed too');
  // --loop: more than one pass until SIGINT.
  const file = path.join(dir, 'loop.mcap');
  const rec = await startRecorder(file, ['--topic', '/omni/reference']);
  const player = start(['replay', original, '--rate', '0', '--loop', '--topics', '/omni/reference']);
  // Until the .active file (flushed every second) holds more than two passes, at most 30 s.
  for (let i = 0; i < 60; ++i) {
    await new Promise((res) => setTimeout(res, 500));
    const c = start(['bag', 'info', file + '.active']);
    const r = await finish(c, 'omni bag info');
    const m = c.stdoutText.match(/Messages: +(\d+)/);
    if (r.code === 0 && m && Number(m[1]) > 2 * refs.length) break;
  }
  player.kill('SIGINT');
  const pr = await finish(player, 'omni replay --loop after SIGINT', 20000);
  rec.kill('SIGINT');
  await finish(rec, 'omni record after SIGINT', 20000);
  check(pr.code === 130, `omni replay --loop exited with ${pr.code} on SIGINT`);
  const loopCount = (await decodeAll(file)).messages.length;
  check(loopCount > 2 * refs.length, `--loop: ${loopCount} messages, not more than two passes of ${refs.length}`);
  console.log(`ok: --topics/--remap/--exclude: ${got.length} of ${refs.length} references on /replayed/reference; ` +
              `--clock 20: ${clocks.length} clocks in [${clocks[0]}, ${clocks[clocks.length - 1]}] (ros2idl schemas); --loop: ${loopCount}`);
}

// Chunk compression: the same replay recorded three ways, read by @mcap/core with Foxglove's
// wasm decompressors; sizes reported.
async function compression() {
  const dir = path.join(opt.work, 'compression');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const original = await makeSource(dir);
  const a = (await decodeAll(original)).messages;
  const topics = [...new Set(a.map((m) => m.topic))];
  const sizes = {};
  for (const mode of ['none', 'zstd', 'lz4']) {
    const r = await recordReplay(dir, `${mode}.mcap`, [original, '--rate', '0'], ['--compression', mode]);
    sameMessages(a, r.messages, topics, `--compression ${mode}`);
    const want = mode === 'none' ? '' : mode;
    check(r.reader.chunkIndexes.length > 0 && r.reader.chunkIndexes.every((c) => c.compression === want),
          `--compression ${mode}: chunks ${[...new Set(r.reader.chunkIndexes.map((c) => c.compression))]}`);
    await checkSeek(r.reader, r.messages, r.messages[0].logTime, r.messages[0].logTime + NS / 2n);
    const info = await run(['bag', 'info', r.file], 'omni bag info');
    check(new RegExp(`Compression: +${mode} `).test(info), `omni bag info: compression of ${mode}:\n${info}`);
    sizes[mode] = fs.statSync(r.file).size;
  }
  check(sizes.zstd < sizes.none && sizes.lz4 < sizes.none, `compressed files are not smaller: ${JSON.stringify(sizes)}`);
  console.log(`ok: ${a.length} messages each; bytes: none ${sizes.none}, zstd ${sizes.zstd} ` +
              `(${(sizes.none / sizes.zstd).toFixed(1)}x), lz4 ${sizes.lz4} (${(sizes.none / sizes.lz4).toFixed(1)}x)`);
}

// Splitting: --max-bag-duration on sim time (the replayed /clock) and --max-bag-size.
async function split() {
  const dir = path.join(opt.work, 'split');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const original = await makeSource(dir);
  const a = (await decodeAll(original)).messages;
  const summary = [];
  for (const [name, args] of [['by_duration', ['--max-bag-duration', '20', '--use-sim-time']],
                              ['by_size', ['--max-bag-size', '100000', '--compression', 'lz4']]]) {
    const base = path.join(dir, `${name}.mcap`);
    const rec = await startRecorder(base, args);
    await run(['replay', original, '--rate', '0'], 'omni replay');
    rec.kill('SIGINT');
    check((await finish(rec, 'omni record after SIGINT', 20000)).code === 0, 'omni record failed');
    const files = fs.readdirSync(dir).filter((f) => f.startsWith(name + '_')).sort((x, y) => parseInt(x.slice(name.length + 1)) - parseInt(y.slice(name.length + 1)));
    check(files.length >= 3, `${name}: ${files.length} files (${files})`);
    check(files.every((f, i) => f === `${name}_${i}.mcap`), `${name}: files are not numbered from 0: ${files}`);
    let total = 0;
    for (const f of files) {
      const { reader, messages } = await decodeAll(path.join(dir, f));
      total += messages.length;
      const bag = await rosbag2Metadata(reader);
      check(bag.relative_file_paths[0] === f, `${f}: rosbag2 metadata names ${bag.relative_file_paths}`);
      if (name === 'by_duration') {
        const span = Number(reader.statistics.messageEndTime - reader.statistics.messageStartTime) / 1e9;
        // Samples of different topics may arrive slightly out of order: a control period's slack.
        check(span < 20.1, `${f} spans ${span} s of sim time, more than --max-bag-duration 20`);
      } else {
        check(fs.statSync(path.join(dir, f)).size < 100000 + 1100000, `${f} is far larger than --max-bag-size`);
      }
    }
    check(total === a.length, `${name}: ${total} messages over ${files.length} files, recorded ${a.length}`);
    summary.push(`${name}: ${files.length} files`);
  }
  console.log(`ok: ${a.length} messages; ${summary.join(', ')}`);
}

// Bad input: a clear error naming the file or the option, exit code 2.
async function cliErrors() {
  const dir = path.join(opt.work, 'cli_errors');
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(dir, { recursive: true });
  const junk = path.join(dir, 'junk.mcap');
  fs.writeFileSync(junk, 'hello, not a recording');
  const cases = [
    [['bag', 'info', junk], junk], [['bag', 'reindex', junk], junk], [['bag', 'info', path.join(dir, 'none.mcap')], 'none.mcap'],
    [['replay', junk], junk], [['record', path.join(dir, 'x.mcap'), '--compression', 'gzip'], 'gzip'],
    [['record', path.join(dir, 'x.mcap'), '--schema-encoding', 'json'], 'json'],
    [['record', path.join(dir, 'x.mcap'), '--exclude', '('], '--exclude'],
    [['record', path.join(dir, 'x.mcap'), '--max-bag-size', '-1'], '--max-bag-size'],
    [['replay', junk, '--remap', 'a=b'], '--remap'], [['replay', junk, '--rate', '-1'], '--rate'],
    [['bag', 'frobnicate', junk], 'info'],
  ];
  for (const [args, needle] of cases) {
    const c = spawn(opt.omni, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    children.add(c);
    let err = '';
    c.stderr.on('data', (d) => { err += d; });
    const code = await new Promise((res) => c.on('exit', (code) => { children.delete(c); res(code); }));
    check(code === 2 && err.includes(needle), `omni ${args.join(' ')}: exit ${code}, stderr '${err.trim()}' (expected 2 naming ${needle})`);
  }
  check(!fs.existsSync(path.join(dir, 'x.mcap.active')) && !fs.existsSync(path.join(dir, 'x.mcap')), 'a refused record left a file');
  console.log(`ok: ${cases.length} bad command lines refused with exit code 2`);
}

const modes = { launch_record: launchRecord, realtime_record: realtimeRecord, ros_topics: rosTopics, report_reference: reportReference, sigterm, replay,
                replay_options: replayOptions, compression, split, cli_errors: cliErrors };
if (!modes[mode]) { console.error(`unknown mode ${mode}; one of ${Object.keys(modes)}`); process.exit(2); }
modes[mode]().then(() => process.exit(process.exitCode || 0), (e) => { if (!process.exitCode) console.error(e); process.exit(1); });
