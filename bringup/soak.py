#!/usr/bin/python3
"""Soak run: the realtime graph for >= 10 minutes, memory and lost samples.

Runs the paper's scenario in realtime mode (time_scale 1, every component in its own
process, as bringup/paper_realtime.yaml) for --duration seconds of sim time (default 600:
6000 control periods), with a monitor process (test/graph/graph_monitor) that checks every
control-path topic's seq for gaps. Samples VmRSS (/proc/PID/status) of every process every
--interval seconds and reports, per process, RSS at start (after --warmup s), at the end,
the maximum and the least-squares slope, plus the deadline misses and input drops every
component prints at the end, and the monitor's gaps.

Lost samples: the plant publishes measured_pose and ground_truth every period, the
trajectory its reference and the observer one state_estimate per input, so a gap in their
seq seen by the monitor is a lost sample. The controller skips a period whose reference and
estimate did not meet in time (a deadline miss), so a gap on wheel_command or
controller_status is a skipped period when there are at most as many as the controller's
deadline misses, and counts as lost beyond that.

Not part of ctest (it takes >= 10 min of wall time). Usage:
  bringup/soak.py [--build build] [--duration 600] [--interval 5] [--out DIR] [--domain N]
The DDS domain is, unless --domain, one of 100-230 claimed with the test suite's lock files
(/tmp/omni-test-domain-N.lock, test/support/domain.hpp) and held for the run, so neither a
test nor another soak shares it.
Exit 0 when every process ended with status 0, no sample was lost, and the RSS slope of
every process after warm-up is below --max-slope-kib-per-min (default 64). The load
average of the machine (/proc/loadavg) is sampled too: the deadline misses depend on it.
"""
import argparse
import fcntl
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def claim_domain():
    """A domain of 100-230 whose lock file we hold (test/support/domain.hpp's protocol)."""
    start = os.getpid() % 131
    for i in range(131):
        d = 100 + (start + i) % 131
        fd = os.open(f"/tmp/omni-test-domain-{d}.lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return d, fd  # keep fd open: the lock lives with us
        except OSError:
            os.close(fd)
    sys.exit("soak.py: every DDS domain 100-230 is claimed; pass --domain")


def slope_per_min(samples):
    """Least-squares slope of (t s, rss KiB) in KiB per minute."""
    n = len(samples)
    if n < 2:
        return 0.0
    mt = sum(t for t, _ in samples) / n
    mr = sum(r for _, r in samples) / n
    den = sum((t - mt) ** 2 for t, _ in samples)
    if den == 0:
        return 0.0
    return 60.0 * sum((t - mt) * (r - mr) for t, r in samples) / den


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory (bin/omni, bin/graph_monitor)")
    ap.add_argument("--duration", type=float, default=600.0, help="sim seconds (= wall seconds at time_scale 1)")
    ap.add_argument("--time-scale", type=float, default=1.0)
    ap.add_argument("--interval", type=float, default=5.0, help="RSS sampling period, s")
    ap.add_argument("--warmup", type=float, default=30.0, help="s after start before the 'start' RSS and the slope")
    ap.add_argument("--controller", default="intelligent", choices=["intelligent", "conventional"])
    ap.add_argument("--out", default="soak_out", help="directory for the launch file, logs, samples and report")
    ap.add_argument("--domain", type=int, default=-1, help="ROS_DOMAIN_ID of the run (default: claim one of 100-230)")
    ap.add_argument("--max-slope-kib-per-min", type=float, default=64.0)
    a = ap.parse_args()
    if a.duration < 1.0 or a.interval <= 0:
        sys.exit("soak.py: --duration must be >= 1 s and --interval > 0")
    omni = os.path.join(a.build, "bin", "omni")
    monitor = os.path.join(a.build, "bin", "graph_monitor")
    for exe in (omni, monitor):
        if not os.access(exe, os.X_OK):
            sys.exit(f"soak.py: {exe} not found (build the omni and graph_monitor targets in --build)")
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)

    # Parameters: the paper's scenario with the soak's duration.
    with open(os.path.join(ROOT, "config", "paper_scenario.yaml")) as f:
        text = f.read()
    if "duration: 60.0" not in text:
        sys.exit("soak.py: config/paper_scenario.yaml has no 'duration: 60.0' to replace")
    params = os.path.join(out, "soak_params.yaml")
    with open(params, "w") as f:
        f.write(text.replace("duration: 60.0", f"duration: {a.duration:.1f}", 1))
    steps = int(round(a.duration * 10))  # 10 Hz control
    rt = f'"*.time_mode=realtime", "*.time_scale={a.time_scale}"'
    launch = "processes:\n"
    for c in ("trajectory", "plant", "observer", "controller"):
        extra = ""
        if c == "plant":  # wait for the monitor's clock reader too, so it sees step 0
            extra = ', "plant.lockstep.min_clock_subscribers=2"'
        if c == "controller":
            extra = f', "controller.type={a.controller}"'
        launch += (f"  - {{name: {c}, type: component, plugin: {c}, namespace: /omni, "
                   f"parameters: [{params}], overrides: [{rt}{extra}]}}\n")
    launch_file = os.path.join(out, "soak_launch.yaml")
    with open(launch_file, "w") as f:
        f.write(launch)

    env = dict(os.environ)
    env.setdefault("OMNI_FASTDDS_PROFILE", os.path.join(ROOT, "config", "fastdds_loopback.xml"))
    domain = a.domain
    if domain < 0:
        domain, _lock = claim_domain()
    env["ROS_DOMAIN_ID"] = str(domain)
    wall = a.duration / a.time_scale
    mon_out = open(os.path.join(out, "monitor.txt"), "w")
    mon = subprocess.Popen([monitor, "/omni", str(steps), str(wall + 120)], stdout=mon_out, stderr=subprocess.STDOUT, env=env)
    time.sleep(1.0)
    launch_txt = os.path.join(out, "launch.txt")
    launch_out = open(launch_txt, "w")
    t0 = time.monotonic()
    graph = subprocess.Popen([omni, "launch", launch_file, "--verbose", "--log-dir", out], stdout=launch_out,
                             stderr=subprocess.STDOUT, env=env)
    procs = {"launch": graph.pid, "graph_monitor": mon.pid}
    samples = {}
    loads = []
    csv = open(os.path.join(out, "rss.csv"), "w")
    csv.write("t_s,process,pid,rss_kib\n")
    try:
        while graph.poll() is None:
            with open(launch_txt) as f:
                for m in re.finditer(r"started '(\w+)' \(pid (\d+)\)", f.read()):
                    procs.setdefault(m.group(1), int(m.group(2)))
            t = time.monotonic() - t0
            for name, pid in procs.items():
                r = rss_kib(pid)
                if r is not None:
                    samples.setdefault(name, []).append((t, r))
                    csv.write(f"{t:.1f},{name},{pid},{r}\n")
            csv.flush()
            with open("/proc/loadavg") as f:
                loads.append(float(f.read().split()[0]))
            time.sleep(a.interval)
    except KeyboardInterrupt:
        graph.terminate()
    graph_rc = graph.wait()
    try:
        mon_rc = mon.wait(timeout=30)
    except subprocess.TimeoutExpired:
        mon.kill()
        mon_rc = mon.wait()
    wall_s = time.monotonic() - t0
    csv.close()
    launch_out.close()
    mon_out.close()

    with open(launch_txt) as f:
        log = f.read()
    with open(os.path.join(out, "monitor.txt")) as f:
        monitor_txt = f.read()
    report = {"domain": domain, "duration_sim_s": a.duration, "time_scale": a.time_scale, "wall_s": round(wall_s, 1),
              "steps": steps, "launch_exit": graph_rc, "monitor_exit": mon_rc, "processes": {}}
    ok = graph_rc == 0  # the monitor exits 1 on any gap, also a skipped period: judged below
    for name, ss in sorted(samples.items()):
        after = [s for s in ss if s[0] >= a.warmup] or ss
        slope = slope_per_min(after)
        report["processes"][name] = {
            "pid": procs[name], "samples": len(ss), "rss_first_kib": ss[0][1], "rss_start_kib": after[0][1],
            "rss_end_kib": ss[-1][1], "rss_max_kib": max(r for _, r in ss), "slope_kib_per_min": round(slope, 2)}
        if name != "graph_monitor" and abs(slope) > a.max_slope_kib_per_min:
            ok = False
    report["deadline_summaries"] = re.findall(r"(/omni/\S+ [^\n]*: \d+ periods[^\n]*deadline misses)", log)
    report["deadline_misses_total"] = sum(int(m) for m in re.findall(r", (\d+) deadline misses", log))
    report["input_drops"] = re.findall(r"(/omni/\S+ input [^\n]*)", log)
    report["watchdog_or_liveliness_stops"] = re.findall(r"(/omni/\S+: (?:no wheel command|no fresh input|wheel_command writer lost|FAULT)[^\n]*)", log)
    gaps = {m.group(1): {"received": int(m.group(2)), "gaps": int(m.group(3))}
            for m in re.finditer(r"^(\w+)\s+received (\d+), .*?gaps (\d+)", monitor_txt, re.M)}
    report["monitor"] = gaps
    report["monitor_gaps_total"] = sum(g["gaps"] for g in gaps.values())
    m = re.search(r"/omni/controller inputs: .*?, (\d+) deadline misses", log)
    controller_misses = int(m.group(1)) if m else 0
    lost = sum(g["gaps"] for t, g in gaps.items() if t not in ("wheel_command", "controller_status"))
    for t in ("wheel_command", "controller_status"):
        lost += max(0, gaps.get(t, {"gaps": 0})["gaps"] - controller_misses)
    report["lost_samples"] = lost
    report["skipped_periods"] = gaps.get("wheel_command", {"gaps": 0})["gaps"]
    report["load_average"] = {"mean": round(sum(loads) / len(loads), 2) if loads else None,
                              "max": max(loads) if loads else None}
    if lost != 0 or len(gaps) < 6:
        ok = False
    report["ok"] = ok
    with open(os.path.join(out, "report.json"), "w") as f:
        json.dump(report, f, indent=2)

    print(f"soak: {a.duration:.0f} s sim at time_scale {a.time_scale} in {wall_s:.0f} s wall, launch exit {graph_rc}, "
          f"monitor exit {mon_rc}")
    print(f"{'process':<14} {'samples':>7} {'RSS start':>10} {'RSS end':>10} {'RSS max':>10} {'slope':>12}")
    for name, p in report["processes"].items():
        print(f"{name:<14} {p['samples']:>7} {p['rss_start_kib']:>7} KiB {p['rss_end_kib']:>7} KiB "
              f"{p['rss_max_kib']:>7} KiB {p['slope_kib_per_min']:>7.1f} KiB/min")
    for s in report["deadline_summaries"]:
        print(s)
    print(f"deadline misses (total): {report['deadline_misses_total']}")
    for s in report["input_drops"]:
        print(s)
    for s in report["watchdog_or_liveliness_stops"]:
        print(s)
    for topic, g in gaps.items():
        print(f"monitor {topic:<18} received {g['received']:>6}, gaps {g['gaps']}")
    print(f"lost samples: {report['lost_samples']}; periods the controller skipped: {report['skipped_periods']}; "
          f"load average mean {report['load_average']['mean']}, max {report['load_average']['max']}")
    print("SOAK OK" if ok else "SOAK FAILED", f"(report: {os.path.join(out, 'report.json')})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
