#!/usr/bin/python3
"""The paper's circle on the Robotino emulator over an emulated Wi-Fi link: a latency sweep of
computed torque, the intelligent controller and its robust variant, with and without delay
compensation, side by side in one run.

    /usr/bin/python3 test/bench/bench_robot_link.py [--omni build/bin/omni] [--out DIR]
        [--latencies 0,10,20,40,80] [--jitter-fraction 0.25] [--drop-rate 0.02]
        [--time-scale 4] [--seed 1] [--controllers conventional,intelligent,intelligent_robust]
        [--compensation none,predict] [--runs L:CONTROLLER:COMPENSATION,...]
        [--stall-at S --stall-ms MS] [--set PROCESS:NODE.KEY=VALUE ...]

Each run: `omni robotino-emulator --link-latency-ms L --link-jitter-ms J --link-drop-rate P`
(each direction; J = jitter-fraction x L; no jitter or drops at L = 0) with its --truth-log,
and the four components as `omni run` processes on config/robotino.yaml (5 Hz, move-to-start
from the emulator's start pose onto the circle, 60 s). Columns, over 30-60 s of the run:
E_x, E_y, E_phi (sum of |error| per step, the paper's measure) against the emulator's TRUE
pose at each step's time (not the odometry the controller saw), peak |rpm| commanded, the
bridge's stale reads, and the age of the poses the controller used (p50 / p99, from its
end-of-run summary). --stall-at S --stall-ms MS: the controller process is stopped (SIGSTOP)
for MS ms of wall clock at S s of robot time into the run (after move-to-start), as a busy
machine stalls a process, then continued (SIGCONT). Runs one after the other (two graphs
side by side disturb each other's wall clock on two cores). A benchmark reports; it asserts
nothing.
Needs ROS_DOMAIN_ID (its own domain) and OMNI_FASTDDS_PROFILE (loopback) like the tests.
"""
import argparse
import bisect
import os
import re
import signal
import subprocess
import sys
import threading
import time

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PERIOD = 0.2  # config/robotino.yaml: 5 Hz


def read_truth(path):
    mono, pose = [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if len(p) == 6 and p[0] == 'pose':
                mono.append(float(p[1]))
                pose.append((float(p[3]), float(p[4]), float(p[5])))
    return mono, pose


def truth_at(truth, t):
    mono, pose = truth
    i = bisect.bisect_left(mono, t)
    if i <= 0 or i >= len(mono):
        return None
    a, b = mono[i - 1], mono[i]
    w = (t - a) / (b - a) if b > a else 0.0
    return tuple(pose[i - 1][k] + w * (pose[i][k] - pose[i - 1][k]) for k in range(3))


def read_log(path):
    rows = []
    with open(path) as f:
        for line in f:
            v = line.split('\t')
            if len(v) >= 34:
                rows.append([float(x) for x in v[:34]])
    return rows


def stall_controller(args, d, proc, stalled):
    """SIGSTOPs the controller for args.stall_ms of wall clock at args.stall_at s of robot time
    after the move-to-start arrival (which the bridge prints with its steady clock)."""
    bridge = os.path.join(d, 'robot_bridge.txt')
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and proc.poll() is None:
        m = re.search(r'move_to_start: arrived .*steady clock ([0-9.]+)', open(bridge).read())
        if m:
            at = float(m.group(1)) + args.stall_at / args.time_scale
            time.sleep(max(0.0, at - time.monotonic()))
            if proc.poll() is not None:
                return
            proc.send_signal(signal.SIGSTOP)
            time.sleep(args.stall_ms / 1000.0)
            proc.send_signal(signal.SIGCONT)
            stalled.append(at)
            return
        time.sleep(0.05)


def one_run(args, out, latency, controller, compensation, index):
    name = 'L%g_%s_%s' % (latency, controller, compensation)
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    jitter = args.jitter_fraction * latency
    drop = args.drop_rate if latency > 0 else 0.0
    emu_cmd = [args.omni, 'robotino-emulator', '--port', '0', '--time-scale', str(args.time_scale),
               '--initial-pose', '0.6,0.1,-1.3', '--seed', str(args.seed + index),
               '--truth-log', os.path.join(d, 'truth.log'), '--command-log', os.path.join(d, 'cmd.log')]
    if latency > 0:
        emu_cmd += ['--link-latency-ms', str(latency), '--link-jitter-ms', str(jitter), '--link-drop-rate', str(drop)]
    emu = subprocess.Popen(emu_cmd, stdout=subprocess.PIPE, stderr=open(os.path.join(d, 'emu.txt'), 'w'), text=True)
    line = emu.stdout.readline()
    m = re.search(r'listening on 127\.0\.0\.1:(\d+)', line)
    if not m:
        emu.kill()
        raise RuntimeError('emulator did not start: ' + line)
    port = m.group(1)
    common = ['--params', os.path.join(SOURCE, 'config/robotino.yaml'), '--set', '*.time_scale=%g' % args.time_scale]
    procs = {}
    extra = {
        'robot_bridge': ['--set', 'hardware.robotino.port=' + port, '--set', 'hardware.move_to_start.enabled=true',
                         '--set', 'hardware.initial_pose=odometry'],
        'trajectory': [], 'observer': [],
        'controller': ['--set', 'controller.type=' + controller, '--set', 'controller.delay_compensation=' + compensation,
                       '--log-dir', d] + (['--set', 'controller.delay_compensation_lead=%g' % args.lead]
                                          if compensation == 'predict' else []),
    }
    for kv in getattr(args, 'set', None) or []:
        node, _, rest = kv.partition(':')
        extra[node] += ['--set', rest]
    for plugin in ['robot_bridge', 'trajectory', 'observer', 'controller']:
        procs[plugin] = subprocess.Popen([args.omni, 'run', plugin] + common + extra[plugin],
                                         stdout=subprocess.DEVNULL,
                                         stderr=open(os.path.join(d, plugin + '.txt'), 'w'))
    stalled = []
    if getattr(args, 'stall_ms', 0) > 0:
        stall = threading.Thread(target=stall_controller, args=(args, d, procs['controller'], stalled), daemon=True)
        stall.start()
    try:
        procs['controller'].wait(timeout=60.0 / args.time_scale + 120)
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.terminate()
        for p in procs.values():
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
        emu.terminate()
        emu.wait(timeout=10)
    bridge = open(os.path.join(d, 'robot_bridge.txt')).read()
    ctrl = open(os.path.join(d, 'controller.txt')).read()
    r = {'latency': latency, 'jitter': jitter, 'drop': drop, 'controller': controller, 'compensation': compensation}
    if getattr(args, 'stall_ms', 0) > 0 and not stalled:
        r['failed'] = 'the stall was never injected'
        return r
    m = re.search(r'([0-9]+) watchdog stops', bridge)
    r['watchdog_stops'] = int(m.group(1)) if m else -1
    # The controller's own stops: its inputs went stale or its state_estimate deadline passed
    # (after a stall of its own process, its timers may fire before the queued inputs).
    r['controller_stops'] = len(re.findall(r'commanding zero', ctrl))
    m = re.search(r'move_to_start: arrived .*steady clock ([0-9.]+)', bridge)
    log_path = os.path.join(d, 'omni.log')
    if not m or not os.path.exists(log_path):
        r['failed'] = 'no move-to-start arrival' if not m else 'no log'
        return r
    step0 = float(m.group(1))
    truth = read_truth(os.path.join(d, 'truth.log'))
    e = [0.0, 0.0, 0.0]
    n = 0
    peak = 0.0
    windows = {}  # 4 s windows of robot time: the peak |rpm| in each (does a disturbance die out?)
    for row in read_log(log_path):
        t = row[0]
        rpm = max(abs(row[28 + k]) for k in range(3))
        peak = max(peak, rpm)
        w = int(t // 4.0) * 4
        windows[w] = max(windows.get(w, 0.0), rpm)
        if t < 30.0 - 1e-9 or t > 60.0 + 1e-9:
            continue
        q = truth_at(truth, step0 + t / args.time_scale)
        if q is None:
            continue
        for k in range(3):
            e[k] += abs(q[k] - row[7 + k])
        n += 1
    r.update({'E': e, 'samples': n, 'peak_rpm': peak, 'window_peaks': windows})
    m = re.search(r'([0-9]+) stale reads', bridge)
    r['stale'] = int(m.group(1)) if m else -1
    m = re.search(r'poses used[^,]*, age p50 ([0-9.]+) ms, p99 ([0-9.]+) ms, max ([0-9.]+) ms; ([0-9]+) late', ctrl)
    r['age'] = (float(m.group(1)), float(m.group(2))) if m else (float('nan'), float('nan'))
    r['late'] = int(m.group(4)) if m else -1
    return r


def plan(args):
    """The runs, as (latency, controller, compensation)."""
    if args.runs:
        out = []
        for r in args.runs.split(','):
            p = r.split(':')
            if len(p) != 3:
                sys.exit('bench_robot_link: --runs: %r is not LATENCY:CONTROLLER:COMPENSATION' % r)
            out.append((float(p[0]), p[1], p[2]))
        return out
    return [(float(latency), controller, compensation) for latency in args.latencies.split(',')
            for controller in args.controllers.split(',') for compensation in args.compensation.split(',')]


def run_all(args, runs):
    """The runs, one after the other: (latency, controller, compensation), or with a fourth
    element, a dict of this run's own settings over args (e.g. {'stall_ms': 200})."""
    results = []
    for i, run in enumerate(runs):
        latency, controller, compensation = run[:3]
        run_args = argparse.Namespace(**dict(vars(args), **(run[3] if len(run) > 3 else {})))
        stall = getattr(run_args, 'stall_ms', 0)
        t0 = time.time()
        r = one_run(run_args, run_args.out, latency, controller, compensation, i)
        results.append(r)
        name = 'L=%g %s %s' % (latency, controller, compensation)
        if stall > 0:
            name += ', stalled %g ms at %g s' % (stall, run_args.stall_at)
        print('%-45s %s (%.0f s)' % (name, r.get('failed') or 'E %.2f %.2f %.2f, peak %.0f rpm' % (
            tuple(r['E']) + (r['peak_rpm'],)), time.time() - t0), flush=True)
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--omni', default=os.path.join(SOURCE, 'build/bin/omni'))
    ap.add_argument('--out', default='out/bench_robot_link')
    ap.add_argument('--latencies', default='0,10,20,40,80')
    ap.add_argument('--jitter-fraction', type=float, default=0.25)
    ap.add_argument('--drop-rate', type=float, default=0.02)
    ap.add_argument('--time-scale', type=float, default=4.0)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--controllers', default='conventional,intelligent,intelligent_robust')
    ap.add_argument('--compensation', default='none,predict')
    ap.add_argument('--lead', type=float, default=-1.0, help='controller.delay_compensation_lead (s) with predict; -1: auto')
    ap.add_argument('--stall-at', type=float, default=20.0, help='robot s into the run of the controller\'s stall')
    ap.add_argument('--stall-ms', type=float, default=0.0, help='wall ms the controller is stopped for (0: no stall)')
    ap.add_argument('--set', action='append', metavar='PROCESS:NODE.KEY=VALUE',
                    help='one more parameter for one process (robot_bridge, trajectory, observer, controller), '
                    'e.g. robot_bridge:hardware.limits.max_linear_accel=1.0; repeatable')
    ap.add_argument('--runs', default='', help='only these runs, e.g. 0:intelligent:none,40:intelligent:predict '
                    '(instead of every latency x controller x compensation)')
    args = ap.parse_args()
    if 'ROS_DOMAIN_ID' not in os.environ:
        sys.exit('bench_robot_link: set ROS_DOMAIN_ID (a domain of its own) and OMNI_FASTDDS_PROFILE')
    os.makedirs(args.out, exist_ok=True)
    results = run_all(args, plan(args))
    lines = ['| one-way latency (ms) | jitter (ms) | drops | controller | compensation | E_x | E_y | E_phi | '
             'peak rpm | stale reads | pose age p50 / p99 (ms) | late inputs |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for r in results:
        if 'failed' in r:
            lines.append('| %g | %g | %g %% | %s | %s | %s |  |  |  |  |  |  |' % (
                r['latency'], r['jitter'], 100 * r['drop'], r['controller'], r['compensation'], r['failed']))
            continue
        lines.append('| %g | %g | %g %% | %s | %s | %.2f | %.2f | %.2f | %.0f | %d | %.0f / %.0f | %d |' % (
            r['latency'], r['jitter'], 100 * r['drop'], r['controller'], r['compensation'], r['E'][0], r['E'][1],
            r['E'][2], r['peak_rpm'], r['stale'], r['age'][0], r['age'][1], r['late']))
    table = '\n'.join(lines) + '\n'
    with open(os.path.join(args.out, 'bench.md'), 'w') as f:
        f.write(table)
    print(table)


if __name__ == '__main__':
    main()
