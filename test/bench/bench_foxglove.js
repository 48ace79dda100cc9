#!/usr/bin/env node
// The Foxglove bridge on a realtime fleet of 1, 10 and 100 robots, side by side in one run.
//
//   NODE_PATH=build/test/foxglove/npm/node_modules ROS_DOMAIN_ID=54 \
//   OMNI_FASTDDS_PROFILE=$PWD/config/fastdds_loopback.xml \
//     node test/bench/bench_foxglove.js --omni build/bin/omni [--robots 1,10,100] [--seconds 30]
//         [--variants default,batch0,best_effort]
//
// For each fleet size and each variant of the bridge (--variants: default; batch0, every
// message sent at once, send_batch_ms=0; best_effort, reliability=best_effort):
// `omni foxglove-bridge --port 0 --clock-topic /robot_0/clock` is started, then `omni launch bringup/fleet.yaml --arg robots=N --arg time_mode=realtime` for
// --seconds of wall time (100 robots: two container processes). One FoxgloveClient
// (@foxglove/ws-protocol over `ws`) subscribes to every channel as it is advertised. Measured:
// messages per second delivered to the client (the busiest 10 s window, once the whole
// fleet runs), the messages it missed (gaps in each topic's seq counter), the bridge's CPU
// percent of one core over that window (utime + stime from /proc), and the latency the bridge
// adds from the DDS receive to the WebSocket send (p50, p99, max: its own count, printed when
// it stops). A benchmark reports; it asserts nothing about speed.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { spawn } = require('child_process');
const { FoxgloveClient } = require('@foxglove/ws-protocol');
const WebSocket = require('ws');
const { parse: parseRosmsg } = require('@foxglove/rosmsg');
const { MessageReader } = require('@foxglove/rosmsg2-serialization');

const opt = { robots: '1,10,100', seconds: '30', variants: 'default,batch0' };
// What each variant sets on the bridge.
const VARIANTS = { default: [], batch0: ['foxglove_bridge.send_batch_ms=0'], best_effort: ['foxglove_bridge.reliability=best_effort'] };
for (let i = 2; i < process.argv.length; i += 2) opt[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
if (!opt.omni) { console.error('usage: bench_foxglove.js --omni BIN [--robots 1,10,100] [--seconds 30]'); process.exit(2); }
const SOURCE = path.resolve(__dirname, '../..');
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function cpuSeconds(pid) {
  const f = fs.readFileSync(`/proc/${pid}/stat`, 'utf8');
  const fields = f.slice(f.lastIndexOf(')') + 2).split(' ');
  return (Number(fields[11]) + Number(fields[12])) / 100;
}

function start(args) {
  const c = spawn(opt.omni, args, { stdio: ['ignore', 'ignore', 'pipe'] });
  c.err = '';
  c.stderr.on('data', (d) => { c.err += d; });
  c.done = new Promise((resolve) => c.on('exit', (code) => resolve(code)));
  return c;
}
process.on('exit', () => { for (const c of live) try { c.kill('SIGKILL'); } catch (_) {} });
const live = new Set();

async function once(robots, variant) {
  const sets = [];
  for (const s of VARIANTS[variant]) sets.push('--set', s);
  const bridge = start(['foxglove-bridge', '--port', '0', '--clock-topic', '/robot_0/clock', ...sets]);
  live.add(bridge);
  while (!/on ws:\/\/[0-9.]+:(\d+)/.test(bridge.err)) await sleep(20);
  const port = bridge.err.match(/on ws:\/\/[0-9.]+:(\d+)/)[1];
  const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const subs = new Map();  // subscription -> {topic, reader, last seq}
  let received = 0;
  let gaps = 0;
  client.on('advertise', (chs) => {
    for (const ch of chs) {
      const reader = new MessageReader(parseRosmsg(ch.schema, { ros2: true }));
      subs.set(client.subscribe(ch.id), { topic: ch.topic, reader, last: -1 });
    }
  });
  const perTopic = {};
  client.on('message', (m) => {
    ++received;
    const s = subs.get(m.subscriptionId);
    if (!s) return;
    perTopic[s.topic] = (perTopic[s.topic] || 0) + 1;
    const msg = s.reader.readMessage(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));
    if (msg.seq === undefined) return;
    const seq = Number(msg.seq);
    if (s.last >= 0 && seq > s.last + 1) gaps += seq - s.last - 1;
    if (seq > s.last) s.last = seq;
  });
  await new Promise((resolve) => client.on('open', resolve));
  const logDir = fs.mkdtempSync(path.join(os.tmpdir(), 'omni-bench-foxglove-'));
  const launch = start(['launch', path.join(SOURCE, 'bringup/fleet.yaml'), '--arg', `robots=${robots}`,
                        '--arg', `processes=${robots >= 100 ? 2 : 1}`, '--arg', 'time_mode=realtime',
                        '--arg', `duration=${opt.seconds}`, '--log-dir', logDir]);
  live.add(launch);
  const samples = [];
  let done = false;
  launch.done.then(() => { done = true; });
  while (!done) {
    samples.push({ t: Date.now() / 1000, n: received, cpu: cpuSeconds(bridge.pid) });
    await sleep(1000);
  }
  const launchCode = await launch.done;
  live.delete(launch);
  await sleep(500);
  // The busiest 10 s window of deliveries.
  let best = { rate: 0, cpu: 0 };
  for (let i = 0; i + 10 < samples.length; ++i) {
    const a = samples[i], b = samples[i + 10];
    const rate = (b.n - a.n) / (b.t - a.t);
    if (rate > best.rate) best = { rate, cpu: (100 * (b.cpu - a.cpu)) / (b.t - a.t) };
  }
  client.close();
  bridge.kill('SIGINT');
  await bridge.done;
  live.delete(bridge);
  fs.rmSync(logDir, { recursive: true, force: true });
  const lat = bridge.err.match(/p50 (\d+) us, p99 (\d+) us, max (\d+) us over (\d+) messages/);
  const dropped = bridge.err.match(/frames sent, (\d+) dropped/);
  return { robots, variant, rate: best.rate, cpu: best.cpu, p50: lat && lat[1], p99: lat && lat[2], max: lat && lat[3],
           received, gaps, dropped: dropped && dropped[1], launchCode, channels: subs.size,
           robot0: Object.fromEntries(Object.entries(perTopic).filter(([t]) => !/^\/robot_[1-9]/.test(t))) };
}

(async () => {
  const rows = [];
  for (const n of opt.robots.split(',').map(Number)) {
    for (const v of opt.variants.split(',')) {
      if (!VARIANTS[v]) { console.error(`unknown variant ${v} (${Object.keys(VARIANTS).join(', ')})`); process.exit(2); }
      const r = await once(n, v);
      console.error(`${n} robots, ${v}: ${JSON.stringify(r)}`);
      rows.push(r);
    }
  }
  console.log('| robots | bridge | channels | msg/s to one client | missed (seq gaps) | dropped (queue full) | bridge CPU % of one core | ' +
              'CPU vs ' + opt.variants.split(',')[0] + ' | latency DDS receive -> WebSocket send p50 / p99 / max (ms) |');
  console.log('|---|---|---|---|---|---|---|---|---|');
  const ms = (us) => (Number(us) / 1000).toFixed(2);
  for (const r of rows) {
    const ref = rows.find((x) => x.robots === r.robots);
    console.log(`| ${r.robots} | ${r.variant} | ${r.channels} | ${r.rate.toFixed(0)} | ${r.gaps} | ${r.dropped} | ${r.cpu.toFixed(1)} | ` +
                `${(r.cpu / ref.cpu).toFixed(2)} | ${ms(r.p50)} / ${ms(r.p99)} / ${ms(r.max)} |`);
  }
  process.exit(0);
})().catch((e) => { console.error(e); process.exit(1); });
