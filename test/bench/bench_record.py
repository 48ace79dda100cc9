#!/usr/bin/python3
"""omni record on a realtime fleet, per chunk compression mode, side by side in one run.

    /usr/bin/python3 test/bench/bench_record.py [--omni build/bin/omni] [--robots 100]
        [--processes 2] [--seconds 60] [--scales 1,2,4] [--modes none,zstd,lz4] [--out DIR]

For each time scale (sim seconds per wall second: 1 is the fleet at 10 Hz control, 2 twice
the message rate, ...) and each mode, one run: `omni record --compression MODE --ns
/robot_0 ... --ns /robot_<N-1>` is started, then `omni launch bringup/fleet.yaml --arg
robots=N --arg time_mode=realtime` for --seconds of wall time per robot. Measured on the recorder:
messages per second over the span it recorded, drops (`omni bag info`'s seq gaps: gaps in
the seq counter that every omni_msgs message carries, per topic: samples a publisher wrote
and the recorder never got), CPU percent of one core (utime + stime from /proc, sampled every second: the busiest
10 s, with the whole fleet running; the mean over the recorder's life, start-up included,
is printed too) and CPU microseconds per message (busiest CPU over busiest rate), peak RSS,
file bytes per message. The table prints, per mode, the highest rate sustained with zero
drops. A benchmark reports; it asserts nothing about speed.
Needs ROS_DOMAIN_ID (its own domain) and OMNI_FASTDDS_PROFILE (loopback) like the tests.
"""
import argparse
import os
import signal
import struct
import subprocess
import sys
import time

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def cpu_seconds(pid):
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    ticks = os.sysconf('SC_CLK_TCK')
    return (int(fields[11]) + int(fields[12])) / ticks  # utime, stime


def peak_rss_mib(pid):
    with open('/proc/%d/status' % pid) as f:
        for line in f:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024.0
    return 0.0


def record_once(args, mode, scale, out_dir):
    name = os.path.join(out_dir, 'fleet_%s_x%s.mcap' % (mode, scale))
    for f in os.listdir(out_dir):
        if f.startswith(os.path.basename(name)):
            os.remove(os.path.join(out_dir, f))
    ns = []
    for i in range(args.robots):
        ns += ['--ns', '/robot_%d' % i]
    r, w = os.pipe()
    rec = subprocess.Popen([args.omni, 'record', name, '--compression', mode, '--quiet', '--ready-fd', str(w)] + ns,
                           pass_fds=(w,), stderr=subprocess.PIPE, text=True)
    os.close(w)
    ready = os.read(r, 64)
    os.close(r)
    if not ready:
        sys.exit('omni record did not start: ' + rec.stderr.read())
    t0 = time.monotonic()
    # stderr to a file: a pipe nobody reads while it runs would stall the launch once full.
    launch_log = open(os.path.join(out_dir, 'launch_%s_x%s.err' % (mode, scale)), 'w+')
    launch = subprocess.Popen([args.omni, 'launch', os.path.join(SOURCE, 'bringup/fleet.yaml'),
                               '--arg', 'robots=%d' % args.robots, '--arg', 'processes=%d' % args.processes,
                               '--arg', 'time_mode=realtime', '--arg', 'time_scale=%s' % scale,
                               '--arg', 'duration=%g' % (args.seconds * float(scale)),
                               '--log-dir', os.path.join(out_dir, 'logs')],
                              stdout=subprocess.DEVNULL, stderr=launch_log)
    # The recorder's CPU time once a second: its load while the whole fleet runs is the
    # busiest window (the robots start one after the other).
    samples = [(time.monotonic(), cpu_seconds(rec.pid))]
    while launch.poll() is None:
        time.sleep(1.0)
        samples.append((time.monotonic(), cpu_seconds(rec.pid)))
    launch_log.seek(0)
    launch_err = launch_log.read()
    launch_log.close()
    if launch.returncode != 0:
        print('omni launch failed (%d): %s' % (launch.returncode, launch_err.strip()[-500:]), file=sys.stderr)
    time.sleep(1.0)  # the last samples reach the recorder
    cpu = cpu_seconds(rec.pid)
    rss = peak_rss_mib(rec.pid)
    wall = time.monotonic() - t0
    window = 10.0
    busiest_cpu = 0.0
    for i, (ta, ca) in enumerate(samples):
        for tb, cb in samples[i + 1:]:
            if tb - ta >= window:
                busiest_cpu = max(busiest_cpu, 100.0 * (cb - ca) / (tb - ta))
                break
    rec.send_signal(signal.SIGINT)
    _, err = rec.communicate(timeout=120)
    if rec.returncode != 0:
        sys.exit('omni record failed (%d): %s' % (rec.returncode, err))
    info = subprocess.run([args.omni, 'bag', 'info', name], capture_output=True, text=True)
    if info.returncode != 0:
        sys.exit('omni bag info %s failed: %s' % (name, info.stderr))
    stats = {}
    for line in info.stdout.splitlines():
        key, _, value = line.partition(':')
        stats.setdefault(key.strip(), value.strip())
    messages = int(stats['Messages'])
    span = float(stats['Duration'].rstrip('s'))
    drops = int(stats['Seq gaps'].split()[0])
    busiest = int(stats['Rate'].split(', ')[1].split()[0])
    return {
        'mode': mode, 'scale': scale, 'messages': messages, 'span': span,
        'rate': busiest, 'mean': messages / span if span > 0 else 0.0, 'drops': drops,
        'cpu': busiest_cpu, 'cpu_mean': 100.0 * cpu / wall,
        'us_per_msg': 1e4 * busiest_cpu / busiest if busiest else 0.0, 'rss': rss, 'bytes': os.path.getsize(name),
        'bytes_per_msg': os.path.getsize(name) / max(messages, 1),
        'launch_ok': launch.returncode == 0,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--omni', default=os.path.join(SOURCE, 'build/bin/omni'))
    ap.add_argument('--robots', type=int, default=100)
    ap.add_argument('--processes', type=int, default=2)
    ap.add_argument('--seconds', type=float, default=60.0,
                    help='wall seconds each robot runs (robot time = seconds x time scale)')
    ap.add_argument('--scales', default='1,2,4')
    ap.add_argument('--modes', default='none,zstd,lz4')
    ap.add_argument('--out', default='/tmp/omni_bench_record')
    args = ap.parse_args()
    for var in ('ROS_DOMAIN_ID', 'OMNI_FASTDDS_PROFILE'):
        if not os.environ.get(var):
            sys.exit('set %s (a domain of its own, the loopback profile)' % var)
    os.makedirs(os.path.join(args.out, 'logs'), exist_ok=True)
    modes = args.modes.split(',')
    rows = []
    for scale in args.scales.split(','):
        for mode in modes:  # interleaved: each scale measures every mode under the same conditions
            r = record_once(args, mode, scale, args.out)
            rows.append(r)
            print('x%-4s %-5s %8d msgs %7.1f s %8.0f msg/s peak (%6.0f mean) drops %-5d cpu %5.1f %% busiest 10 s, %5.1f %% mean (%.1f us/msg) rss %6.1f MiB %7.1f B/msg%s' % (
                scale, mode, r['messages'], r['span'], r['rate'], r['mean'], r['drops'], r['cpu'], r['cpu_mean'], r['us_per_msg'], r['rss'], r['bytes_per_msg'],
                '' if r['launch_ok'] else ' (launch failed)'), flush=True)
    print('\n## omni record, %d-robot realtime fleet (%d processes), each robot %g s of wall time per run\n' % (
        args.robots, args.processes, args.seconds))
    print('| time scale | ' + ' | '.join('%s msg/s | %s drops | %s CPU %% | %s us/msg | %s B/msg' % (m, m, m, m, m)
                                         for m in modes) + ' |')
    print('|---:|' + '---:|' * (5 * len(modes)))
    for scale in args.scales.split(','):
        cells = []
        for m in modes:
            r = next(x for x in rows if x['scale'] == scale and x['mode'] == m)
            cells += ['%.0f' % r['rate'], '%d' % r['drops'], '%.1f' % r['cpu'], '%.1f' % r['us_per_msg'],
                      '%.1f' % r['bytes_per_msg']]
        print('| x%s | %s |' % (scale, ' | '.join(cells)))
    print('\nHighest rate sustained with zero drops:')
    for m in modes:
        ok = [x for x in rows if x['mode'] == m and x['drops'] == 0]
        best = max(ok, key=lambda x: x['rate']) if ok else None
        if best:
            print('  %-5s %8.0f msg/s (time scale x%s), CPU %.1f %% (%.1f us/msg), %.1f B/msg, %.1f MiB file' % (
                m, best['rate'], best['scale'], best['cpu'], best['us_per_msg'], best['bytes_per_msg'], best['bytes'] / 2**20))
        else:
            print('  %-5s drops at every scale tried' % m)


if __name__ == '__main__':
    main()
