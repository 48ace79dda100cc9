#!/usr/bin/python3
"""The scaling study (issue "Scale"): one table, side by side in one run, of what the graph
costs and how the cost grows.

    /usr/bin/python3 tools/omni_bench.py [--build build] [--out out/bench] [--quick]
        [--sections steps,hops,lockstep,realtime,fleet] [--hop-rounds 5] [--lockstep-rounds 11]
        [--max-robots 1000] [--baseline OTHER_BUILD]

Sections (each measured here, now, on this machine):
  steps      controller / observer / plant step (omni_bench_algorithms, Google Benchmark)
  hops       one-way hop p50 / p99: in a container, across processes with data sharing,
             shared memory, UDP (omni_bench_latency)
  lockstep   the paper's 60 s scenario: direct runner, one container, four processes (both
             dispatch modes, writers on demand, pinned to CPUs): median of interleaved runs
  realtime   deadline misses at 100, 500 and 1000 Hz control (plant at 4x the rate),
             four processes, wall clock
  fleet      lockstep fleet (bringup/fleet.yaml) for N = 1, 10, 100, 1000 in three layouts
             (one container, two processes, one process per robot up to 100): wall time,
             robot-seconds simulated per second, launch to every robot's step 0 (start-up
             and discovery); realtime fleet (10 Hz control, 400 Hz plant) at 50, 100, 200
             robots per layout: deadline misses, the largest N under 0.1 %
--baseline OTHER_BUILD runs the lockstep cases of another build (e.g. of an earlier commit)
interleaved with this one's, and adds the ratio ours / baseline per case. When OTHER_BUILD lies
in a source tree (OTHER_BUILD/../config/paper_scenario.yaml exists), that build reads the
parameter and launch files of its own tree, which its loaders understand.
Writes OUT/bench.md (the table) and OUT/fleet_cost.png (cost versus N).
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class RunFailed(Exception):
    def __init__(self, cmd, code, out):
        super().__init__("%s failed (exit %d)" % (" ".join(cmd), code))
        self.code, self.out = code, out


def run(cmd, env=None, timeout=900, raise_on_failure=False):
    t0 = time.monotonic()
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        if raise_on_failure:
            raise RunFailed(cmd, p.returncode, p.stdout)
        sys.exit("omni_bench: %s failed (exit %d):\n%s" % (" ".join(cmd), p.returncode, p.stdout[-3000:]))
    return p.stdout, wall


def build_version(build):
    """`omni --version` of a build, or, for a build older than that option, its tree's commit."""
    p = subprocess.run([os.path.join(build, "bin", "omni"), "--version"], stdout=subprocess.PIPE,
                       stderr=subprocess.DEVNULL, text=True)
    if p.returncode == 0:
        return p.stdout.strip()
    g = subprocess.run(["git", "-C", os.path.dirname(os.path.abspath(build)), "rev-parse", "--short=12", "HEAD"],
                       stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    return "commit " + g.stdout.strip() if g.returncode == 0 and g.stdout.strip() else "version unknown"


def why_failed(out):
    """The first line of a failed launch that names its cause (a Fast DDS assertion, a signal)."""
    for line in out.splitlines():
        if "Assertion" in line or "killed by signal" in line or (
                "exited with status" in line and "status 0" not in line and "status 143" not in line):
            return line.strip()
    return "no cause printed"


def dds_env(domain):
    env = dict(os.environ)
    env["OMNI_FASTDDS_PROFILE"] = os.path.join(ROOT, "config", "fastdds_loopback.xml")
    env["ROS_DOMAIN_ID"] = str(domain)
    return env


def steps(build, quick):
    out, _ = run([os.path.join(build, "bin", "omni_bench_algorithms"), "--benchmark_format=json",
                  "--benchmark_min_time=%s" % ("0.05" if quick else "0.3")])
    rows = []
    for b in json.loads(out[out.index("{"):])["benchmarks"]:
        unit = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b["time_unit"]]
        rows.append((b["name"], b["real_time"] * unit))
    return rows


def hops(build, rounds):
    out, _ = run([os.path.join(build, "bin", "omni_bench_latency"), "--rounds", str(rounds), "--skip-scenario"],
                 env=dds_env(91), timeout=3600)
    rows = []
    for line in out.splitlines():
        if line.startswith("| inside") or line.startswith("| between"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            num = lambda c: float(c) if c not in ("-", "", "n/a") else float("nan")
            # hop, ours p50/p99, raw listener p50/p99, ours - raw listener (cell 6), raw WaitSet
            # p50/p99 (cells 7-8), ours - WaitSet (cell 9); differences: medians within rounds
            rows.append((cells[0], num(cells[1]), num(cells[2]), num(cells[3]), num(cells[4]), num(cells[6]),
                         num(cells[7]), num(cells[8]), num(cells[9])))
    return rows


TIMING = re.compile(r"^omni-timing \S+ .*run_ms=([0-9.]+) .*first_publish_steady_ms=([0-9.]+)", re.M)


def timing_spans(out):
    """(first step, last step) of each process that printed omni-timing, CLOCK_MONOTONIC seconds."""
    return [(float(m.group(2)) / 1e3, (float(m.group(2)) + float(m.group(1))) / 1e3) for m in TIMING.finditer(out)]


def run_span(spans):
    """The run itself: the first process's first step -> the last process's last step."""
    return max(l for _, l in spans) - min(f for f, _ in spans)


def lockstep(build, tmp, rounds=11, baseline=None):
    """[(case, median wall s, median scenario s, baseline median wall s, baseline median scenario s)]
    (nan where not measured)"""
    omni = os.path.join(build, "bin", "omni")
    params = os.path.join(ROOT, "config", "paper_scenario.yaml")
    cases = {
        "direct runner (no DDS)": [omni, "simulate", "--quiet", "--scenario", params, "--log", tmp + "/direct.log"],
        "one container (4 components)": [omni, "container", "--params", params, "--component", "trajectory",
                                         "--component", "plant", "--component", "observer", "--component",
                                         "controller", "--log-dir", tmp],
        "four processes (omni launch)": [omni, "launch", os.path.join(ROOT, "bringup", "paper_processes.yaml"),
                                         "--log-dir", tmp],
    }
    # The same with DDS writers on demand (OMNI_DDS_WRITERS=on_demand): a writer only for a
    # topic that a reader in another process wants; and four processes with every sample
    # handed to the executor's thread (OMNI_DISPATCH=executor) instead of the default
    # dispatch on receive (the callback runs on Fast DDS's receive thread).
    for name in list(cases):
        if name != "direct runner (no DDS)":
            cases[name + ", writers on demand"] = cases[name]
    cases["four processes (omni launch), dispatch: executor"] = cases["four processes (omni launch)"]
    # And pinned (the launch file's `scheduling: {cpus: [...]}`): plant and controller on CPU 0,
    # trajectory and observer on CPU 1, the pairing that ran fastest of the three on 2 cores.
    if (os.cpu_count() or 1) >= 2:
        pins = {"trajectory": 1, "plant": 0, "observer": 1, "controller": 0}
        lines = []
        with open(os.path.join(ROOT, "bringup", "paper_processes.yaml")) as f:
            for line in f.read().splitlines():
                lines.append(line)
                m = re.match(r"  - name: (\w+)$", line)
                if m and m.group(1) in pins:
                    lines.append("    scheduling: {cpus: [%d]}" % pins[m.group(1)])
        pinned = os.path.join(tmp, "paper_processes_pinned.yaml")
        with open(pinned, "w") as f:
            f.write("\n".join(lines) + "\n")
        base_tree = os.path.dirname(os.path.abspath(baseline)) if baseline else None
        if base_tree and os.path.exists(os.path.join(base_tree, "bringup", "paper_processes.yaml")):
            with open(os.path.join(base_tree, "bringup", "paper_processes.yaml")) as f:
                base_lines = []
                for line in f.read().splitlines():
                    base_lines.append(line)
                    m = re.match(r"  - name: (\w+)$", line)
                    if m and m.group(1) in pins:
                        base_lines.append("    scheduling: {cpus: [%d]}" % pins[m.group(1)])
            # Beside the tree's own launch file: its relative paths resolve as there.
            with open(os.path.join(tmp, "paper_processes_pinned_baseline.yaml"), "w") as f:
                f.write("\n".join(base_lines).replace("../config/", os.path.join(base_tree, "config") + "/") + "\n")
        cases["four processes (omni launch), pinned: plant + controller on CPU 0, trajectory + observer on CPU 1"] = [
            omni, "launch", pinned, "--arg", "params=" + params, "--log-dir", tmp]
    env = dds_env(92)
    env["OMNI_DEBUG_COUNTERS"] = "1"  # omni-timing: each process's first and last step
    names = list(cases)
    walls = {n: [] for n in names}
    runs = {n: [] for n in names}
    base_walls = {n: [] for n in names}
    base_runs = {n: [] for n in names}
    base_omni = os.path.join(baseline, "bin", "omni") if baseline else None
    base_tree = os.path.dirname(os.path.abspath(baseline)) if baseline else None
    if not (base_tree and os.path.exists(os.path.join(base_tree, "config", "paper_scenario.yaml"))):
        base_tree = None

    def base_cmd(cmd):
        """The baseline's command: its omni, and the files of its own tree when it has one."""
        out = []
        for c in cmd:
            c = base_omni if c == omni else c
            if base_tree:
                c = c.replace(os.path.join(tmp, "paper_processes_pinned.yaml"),
                              os.path.join(tmp, "paper_processes_pinned_baseline.yaml"))
                c = c.replace(ROOT + "/", base_tree + "/")
            out.append(c)
        return out
    # `rounds` rounds, every case once per round (and the baseline's right after it), every
    # other round backwards: a case is compared with the others at the same moment of the
    # VM's drift.
    for i in range(rounds):
        for name in (names if i % 2 == 0 else names[::-1]):
            case_env = dict(env, OMNI_DDS_WRITERS="on_demand" if name.endswith("writers on demand") else "eager",
                            OMNI_DISPATCH="executor" if name.endswith("dispatch: executor") else "receive")
            order = [False, True] if i % 2 == 0 else [True, False]
            for is_base in (order if base_omni else [False]):
                cmd = base_cmd(cases[name]) if is_base else cases[name]
                out, wall = run(cmd, env=case_env)
                spans = timing_spans(out)
                (base_walls if is_base else walls)[name].append(wall)
                if spans:
                    (base_runs if is_base else runs)[name].append(run_span(spans))
    med = lambda v: statistics.median(v) if v else float("nan")
    return [(n, med(walls[n]), med(runs[n]), med(base_walls[n]), med(base_runs[n])) for n in names]


MISSES = re.compile(r"^(\S+) (?:wheel_command|inputs): (\d+) periods, .* (\d+) deadline misses", re.M)


def misses_of(text, who="plant"):
    periods = missed = 0
    for m in MISSES.finditer(text):
        if m.group(1).endswith("/" + who):
            periods += int(m.group(2))
            missed += int(m.group(3))
    return periods, missed


def realtime(build, tmp, quick):
    omni = os.path.join(build, "bin", "omni")
    params = os.path.join(ROOT, "config", "paper_scenario.yaml")
    rows = []
    duration = 5 if quick else 20
    for rate in (100, 500, 1000):
        common = ["--params", params, "--set", "*.time_mode=realtime", "--set", "*.control_rate=%d" % rate,
                  "--set", "plant.rate=%d" % (4 * rate), "--set", "*.duration=%d" % duration]
        env = dds_env(93)
        procs = [subprocess.Popen([omni, "run", n] + common + (["--log-dir", tmp] if n == "controller" else []),
                                  env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                 for n in ("plant", "trajectory", "observer", "controller")]
        outs = [p.communicate(timeout=duration * 4 + 60)[0] for p in procs]
        text = "\n".join(outs)
        pp, pm = misses_of(text, "plant")
        cp, cm = misses_of(text, "controller")
        rows.append((rate, "four processes, normal priority", duration, rate * duration, pp, pm, cp, cm))
    # 1 kHz over two processes (simulator; trajectory + observer + controller container) with
    # every thread SCHED_FIFO (bringup/paper_1khz.yaml).
    # Both dispatch modes (OMNI_DISPATCH: executor, or receive, the default: callbacks on Fast
    # DDS's receive threads, no hand-off to the executor thread per hop).
    for dispatch, layout in (("executor", "two processes, SCHED_FIFO all threads, dispatch: executor"),
                             ("receive", "two processes, SCHED_FIFO all threads (dispatch on receive)")):
        d = os.path.join(tmp, "rt1khz_" + dispatch)
        os.makedirs(d, exist_ok=True)
        env = dds_env(93)
        env["OMNI_DISPATCH"] = dispatch
        text, _ = run([omni, "launch", os.path.join(ROOT, "bringup", "paper_1khz.yaml"), "--arg",
                       "duration=%d" % duration, "--log-dir", d], env=env, timeout=duration * 4 + 60)
        pp, pm = misses_of(text, "plant")
        cp, cm = misses_of(text, "controller")
        rows.append((1000, layout, duration, 1000 * duration, pp, pm, cp, cm))
    return rows


FLOOR = re.compile(r"^timer-floor cpu=(\d+) wakeups=(\d+) p50_us=([0-9.]+) p99_us=([0-9.]+) max_us=([0-9.]+) "
                   r"late_250us=(\d+) late_500us=(\d+) late_1000us=(\d+) fifo=(\d)", re.M)


def timer_floor(build, quick):
    """The machine's floor: a SCHED_FIFO thread per CPU doing nothing but waking every 1 ms."""
    out, _ = run([os.path.join(build, "bin", "omni_bench_timer_floor"), "--seconds", "5" if quick else "20"],
                 timeout=120)
    return [tuple(m.groups()) for m in FLOOR.finditer(out)]


LAYOUTS = (("one container", lambda n: 1), ("2 processes", lambda n: min(2, n)),
           ("one process per robot", lambda n: n))
# One process per robot at N = 1000: 1000 participants (~25 MiB and ~10 threads each,
# every one discovering the other 999 and their ~21,000 endpoints) do not fit this machine.
PER_ROBOT_MAX = 100


def fleet_launch(build, n, processes, d, extra=(), env_extra=None, timeout=1800, raise_on_failure=False):
    omni = os.path.join(build, "bin", "omni")
    env = dds_env(94)
    env["OMNI_DEBUG_COUNTERS"] = "1"  # omni-timing: each process's first step on CLOCK_MONOTONIC
    env.update(env_extra or {})
    os.makedirs(d, exist_ok=True)
    t0 = time.monotonic()
    out, wall = run([omni, "launch", os.path.join(ROOT, "bringup", "fleet.yaml"), "--arg", "robots=%d" % n,
                     "--arg", "processes=%d" % processes, "--log-dir", d] + list(extra), env=env, timeout=timeout,
                    raise_on_failure=raise_on_failure)
    spans = timing_spans(out)
    if len(spans) != processes:
        return out, wall, float("nan"), float("nan")
    # Launch -> every robot's step 0 (the last process's first publish): process start-up,
    # participant creation and whatever discovery the layout needs before the run.
    to_first = max(f for f, _ in spans) - t0
    run_s = run_span(spans)
    return out, wall, to_first, run_s


def fleet_lockstep(build, tmp, quick, max_robots=1000):
    """Rows (layout, writers, n, k, wall, robot-s/s, launch to last step 0, run s, robot-s/s of the run).
    bringup/fleet.yaml creates DDS writers on demand; where robots share a process the eager
    writers run beside it (one process per robot: each robot's writers have readers in the
    other processes of its graph, so both modes create the same writers)."""
    rows = []
    for n in [n for n in ((1, 10) if quick else (1, 10, 100, 1000)) if n <= max_robots]:
        for layout, procs in LAYOUTS:
            k = procs(n)
            if layout == "2 processes" and n < 2:
                continue
            if layout == "one process per robot" and (n == 1 or n > PER_ROBOT_MAX):
                continue  # n = 1: the same as one container; n > 100: does not fit (PER_ROBOT_MAX)
            for writers in (("on_demand", "eager") if layout != "one process per robot" else ("on_demand",)):
                d = os.path.join(tmp, "fleet_%d_%d_%s" % (n, k, writers))
                _, wall, to_first, run_s = fleet_launch(build, n, k, d, ["--arg", "dds_writers=" + writers])
                logs = [f for f in os.listdir(d) if f.endswith(".log")]
                if len(logs) != n:
                    sys.exit("omni_bench: fleet of %d wrote %d logs" % (n, len(logs)))
                rows.append((layout, writers.replace("_", " "), n, k, wall, n * 60.0 / wall, to_first, run_s,
                             n * 60.0 / run_s))
    return rows


def fleet_realtime(build, tmp, quick):
    """Rows, and the runs that failed (layout, robots, cause): a failed run is tried once more.
    Fast DDS 2.9.1 can abort in PDP::check_remote_participant_liveliness when a remote
    participant's lease check runs while that participant is being removed, which 100
    processes ending together 20 s (the default participant lease) after discovering each
    other make likely (docs/design.md, "Known Fast DDS 2.9.1 issues")."""
    rows, failures = [], []
    duration = 10 if quick else 20
    sizes = (10, 50) if quick else (50, 100, 200)
    for layout, procs in LAYOUTS[:2] + ((LAYOUTS[2],) if not quick else ()):
        for n in sizes:
            if layout == "one process per robot" and n > PER_ROBOT_MAX:
                continue
            d = os.path.join(tmp, "rtfleet_%d_%d" % (n, procs(n)))
            out = None
            for _ in range(2):
                try:
                    out, wall, _, _ = fleet_launch(build, n, procs(n), d,
                                                ["--arg", "time_mode=realtime", "--arg", "duration=%d" % duration],
                                                raise_on_failure=True)
                    break
                except RunFailed as e:
                    failures.append((layout, n, "exit %d: %s" % (e.code, why_failed(e.out))))
            if out is None:
                continue
            periods, missed = misses_of(out, "plant")
            rows.append((layout, n, procs(n), duration, periods, missed, wall))
            if periods and missed / periods > 0.01:
                break  # far past the limit: larger fleets only take longer to fail
    return rows, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench"))
    ap.add_argument("--quick", action="store_true", help="shorter runs, fewer fleet sizes (a smoke run)")
    ap.add_argument("--hop-rounds", type=int, default=5, help="rounds of the hop cases (default 5; --quick: 1)")
    ap.add_argument("--lockstep-rounds", type=int, default=11,
                    help="runs of each lockstep case, interleaved (default 11; --quick: 3); the median is reported")
    ap.add_argument("--sections", default="steps,hops,lockstep,realtime,fleet",
                    help="comma-separated subset of steps,hops,lockstep,realtime,fleet (default: all)")
    ap.add_argument("--baseline", default=None, metavar="OTHER_BUILD",
                    help="another build folder whose lockstep cases run interleaved with this build's (ratios)")
    ap.add_argument("--max-robots", type=int, default=1000,
                    help="largest lockstep fleet (1000 robots in one container take minutes: Fast DDS matches each"
                         " of its ~21,000 endpoints against the others)")
    a = ap.parse_args()
    want = set(a.sections.split(","))
    unknown = want - {"steps", "hops", "lockstep", "realtime", "fleet"}
    if unknown:
        ap.error("--sections: unknown %s (known: steps, hops, lockstep, realtime, fleet)" % ", ".join(sorted(unknown)))
    os.makedirs(a.out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="omni_bench_")
    md = []
    cpu = subprocess.run(["sh", "-c", "lscpu | sed -n 's/^Model name: *//p'"], stdout=subprocess.PIPE,
                         text=True).stdout.strip()
    md.append("# omni bench (%s, %d cores, %s)\n" % (cpu, os.cpu_count(), time.strftime("%Y-%m-%d %H:%M UTC",
                                                                                        time.gmtime())))
    md.append("load average at the start: %.2f\n" % os.getloadavg()[0])
    if "steps" in want:
        print("omni_bench: steps ...", file=sys.stderr)
        md.append("\n## Steps (Google Benchmark, wall time per call)\n\n| benchmark | time |\n|---|---:|")
        for name, ns in steps(a.build, a.quick):
            md.append("| %s | %s |" % (name, "%.1f ns" % ns if ns < 1e4 else "%.3f ms" % (ns / 1e6)))
    if "hops" in want:
        print("omni_bench: hops ...", file=sys.stderr)
        rounds = 1 if a.quick else a.hop_rounds
        md.append("\n## One-way hop (omni_msgs/Reference, RELIABLE; %d round%s of every case, round-robin: medians over"
                  " the rounds, differences taken within a round)\n\nraw listener: the reply runs on Fast DDS's receive"
                  " thread; raw WaitSet: an application thread blocked on the reader takes it, as our executor does.\n\n"
                  "| hop | ours p50 us | ours p99 us | raw listener p50 us | raw listener p99 us | ours - listener p50 us |"
                  " raw WaitSet p50 us | raw WaitSet p99 us | ours - WaitSet p50 us |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|"
                  % (rounds, "" if rounds == 1 else "s"))
        fmt = lambda v: "-" if v != v else "%.2f" % v
        for r in hops(a.build, rounds):
            md.append("| %s | %s |" % (r[0], " | ".join(fmt(v) for v in r[1:])))
    if "lockstep" in want:
        print("omni_bench: lockstep ...", file=sys.stderr)
        lockstep_rounds = 3 if a.quick else a.lockstep_rounds
        ls = lockstep(a.build, tmp, lockstep_rounds, a.baseline)
        base_cols = (" baseline whole command s | ours / baseline | baseline scenario s | ours / baseline |"
                     if a.baseline else "")
        md.append("\n## The paper's 60 s scenario in lockstep (median of %d interleaved runs)" % lockstep_rounds + "\n\n| mode | whole command s | vs direct |"
                  " scenario s (first to last step) |" + base_cols + "\n|---|---:|---:|---:|" + ("---:|---:|---:|---:|" if a.baseline else ""))
        opt = lambda v, f="%.3f": f % v if v == v else "-"
        for name, wall, run_s, base, base_run in ls:
            extra = (" %.3f | %.3f | %s | %s |" % (base, wall / base, opt(base_run), opt(run_s / base_run))
                     if a.baseline else "")
            md.append("| %s | %.3f | %.0fx | %s |%s" % (name, wall, wall / ls[0][1], opt(run_s), extra))
        if a.baseline:
            md.append("\nBaseline: %s (%s)." % (a.baseline, build_version(a.baseline)))
        md.append("\nThe direct runner's scenario alone is BM_PaperScenario60s above (no process start-up).")
    if "realtime" in want:
        print("omni_bench: realtime ...", file=sys.stderr)
        md.append("\n## Realtime deadline misses (plant at 4x the control rate)\n\n| control rate | layout |"
                  " run s | periods | plant misses | controller misses | miss rate |\n|---:|---|---:|---:|---:|---:|---:|")
        for rate, layout, dur, expected, pp, pm, cp, cm in realtime(a.build, tmp, a.quick):
            md.append("| %d Hz | %s | %d | %d | %d of %d | %d of %d | %.2f %% |" % (
                rate, layout, dur, expected, pm, pp, cm, cp, 100.0 * pm / max(pp, 1)))
        md.append("\n### The machine's floor (omni_bench_timer_floor: one SCHED_FIFO 80 thread per CPU, memory locked,"
                  " only waking every 1 ms, nothing else)\n\n| CPU | SCHED_FIFO | wake-ups | lateness p50 us | p99 us |"
                  " max us | later than 0.25 ms | later than 0.5 ms | later than 1 ms |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|")
        for cpu, n, p50, p99, mx, l250, l500, l1000, fifo in timer_floor(a.build, a.quick):
            n = int(n)
            md.append("| %s | %s | %d | %s | %s | %s | %s (%.2f %%) | %s (%.2f %%) | %s (%.2f %%) |" % (
                cpu, "yes" if fifo == "1" else "no", n, p50, p99, mx, l250, 100.0 * int(l250) / n, l500,
                100.0 * int(l500) / n, l1000, 100.0 * int(l1000) / n))
    if "fleet" in want:
        print("omni_bench: lockstep fleet ...", file=sys.stderr)
        fl = fleet_lockstep(a.build, tmp, a.quick, a.max_robots)
        md.append("\n## Lockstep fleet (bringup/fleet.yaml --arg processes=K --arg dds_writers=W, 60 s each)\n\n| layout |"
                  " DDS writers | robots | processes | wall s (whole launch) | robot-s per s (whole launch) |"
                  " run s (first to last step) | robot-s per s (run) |\n|---|---|---:|---:|---:|---:|---:|---:|")
        for layout, writers, n, k, wall, thr, _, run_s, run_thr in fl:
            md.append("| %s | %s | %d | %d | %.2f | %.0f | %.2f | %.0f |" % (layout, writers, n, k, wall, thr, run_s,
                                                                          run_thr))
        md.append("\nOne process per robot is not run past %d robots: %d participants and their endpoints do not fit"
                  " this machine." % (PER_ROBOT_MAX, 10 * PER_ROBOT_MAX))
        md.append("\n## Start-up and discovery (lockstep fleet: launch to every robot's step 0)\n\n| layout | robots |"
                  " DDS participants | writers on demand, s | eager writers, s | eager / on demand |\n|---|---:|---:|---:|---:|---:|")
        starts = {}
        for layout, writers, n, k, _, _, to_first, _, _ in fl:
            starts.setdefault((layout, n, k), {})[writers] = to_first
        for (layout, n, k), t in starts.items():
            od, eg = t.get("on demand", float("nan")), t.get("eager", float("nan"))
            md.append("| %s | %d | %d | %.3f | %s | %s |" % (layout, n, k, od, "-" if eg != eg else "%.3f" % eg,
                                                            "-" if eg != eg or od != od else "%.1fx" % (eg / od)))
        print("omni_bench: realtime fleet ...", file=sys.stderr)
        fr, fr_failed = fleet_realtime(a.build, tmp, a.quick)
        md.append("\n## Realtime fleet (10 Hz control, 400 Hz plant)\n\n| layout | robots | processes | run s | plant"
                  " periods | misses | miss rate |\n|---|---:|---:|---:|---:|---:|---:|")
        largest = {}
        for layout, n, k, dur, periods, missed, wall in fr:
            rate = 100.0 * missed / max(periods, 1)
            md.append("| %s | %d | %d | %d | %d | %d | %.3f %% |" % (layout, n, k, dur, periods, missed, rate))
            if periods > 0 and rate < 0.1:
                largest[layout] = max(largest.get(layout, 0), n)
        md.append("\nLargest realtime fleet under 0.1 %% deadline misses (of the sizes tried): %s." % ", ".join(
            "%s **%d robots**" % (layout, n) for layout, n in largest.items()) if largest else "\nNo size tried stayed under 0.1 %.")
        for layout, n, cause in fr_failed:
            md.append("\nFailed run (tried again): %s, %d robots: %s" % (layout, n, cause))
    text = "\n".join(md) + "\n"
    with open(os.path.join(a.out, "bench.md") + ".tmp", "w") as f:
        f.write(text)
    os.replace(os.path.join(a.out, "bench.md") + ".tmp", os.path.join(a.out, "bench.md"))
    print(text)
    if "fleet" not in want:
        return
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("omni_bench: no matplotlib for the figure (use /usr/bin/python3)")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for layout, _ in LAYOUTS:
        for writers in ("on demand", "eager"):
            rows = [r for r in fl if r[0] == layout and r[1] == writers]
            if rows:
                tag = "%s, %s writers" % (layout, writers)
                ax1.plot([r[2] for r in rows], [r[4] for r in rows], "o-", label="wall time (s), " + tag)
                ax1.plot([r[2] for r in rows], [r[5] for r in rows], "s--", label="robot-s per s, " + tag)
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_xlabel("robots (lockstep, 60 s each)")
    ax1.legend(fontsize=7)
    ax1.grid(True, which="both", alpha=0.3)
    ax1.set_title("Lockstep fleet cost")
    for layout, _ in LAYOUTS:
        rows = [r for r in fr if r[0] == layout]
        if rows:
            ax2.plot([r[1] for r in rows], [100.0 * r[5] / max(r[4], 1) for r in rows], "o-", label=layout)
    ax2.axhline(0.1, color="r", ls=":", label="0.1 %")
    ax2.set_xlabel("robots (realtime, 10 Hz control)")
    ax2.set_ylabel("deadline misses (%)")
    ax2.legend(fontsize=7)
    ax2.grid(True, alpha=0.3)
    ax2.set_title("Realtime fleet")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "fleet_cost.png"), dpi=100)
    print("omni_bench: wrote %s and %s" % (os.path.join(a.out, "bench.md"), os.path.join(a.out, "fleet_cost.png")),
          file=sys.stderr)


if __name__ == "__main__":
    main()
