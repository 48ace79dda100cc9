#!/usr/bin/python3
"""The Python tools against live graphs, as a user runs them (real processes, loopback only).

    test_tools.py CASE --omni OMNI --source SRC --build BUILD --work DIR [--cyclone-list BIN]
                  [--cyclone-foreign BIN]

Cases (each a ctest, tools.<case>):
  stream     omni-echo prints its first sample while a realtime graph still runs
  ros_types  omni-echo decodes /tf, /omni/odom, /omni/reference_path, /diagnostics, /clock
  values     every /omni/state_estimate sample omni-echo decoded equals the controller's log
  list       omni-topic list -t equals the topics and types Cyclone DDS discovers
  info_hz    omni-topic info counts and QoS; omni-topic hz measures the graph's rate
  waiting    omni-echo waits for an unknown topic, saying so; a foreign type is named and refused
  installed  pip install --no-build-isolation ./tools into a venv: the entry points run from a
             folder outside the source tree and find the native module without PYTHONPATH
The domain is ROS_DOMAIN_ID (ctest gives each case its own).
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

A = None


def fail(msg):
    print(f"FAIL: {msg}", flush=True)
    sys.exit(1)


def tool(name):
    return [sys.executable, os.path.join(A.source, "tools", "omni_tools", "bin", name)]


def env():
    e = dict(os.environ)
    e.pop("PYTHONPATH", None)
    e["OMNI_NATIVE_PATH"] = os.path.join(A.build, "python")
    return e


class Graph:
    """omni launch test/tools/tools_graph.yaml in the background; always reaped."""

    def __init__(self, name, mode="realtime", duration="30.0", clock_readers="1"):
        self.dir = os.path.join(A.work, name)
        os.makedirs(self.dir, exist_ok=True)
        launch = os.path.join(A.source, "test", "tools", "tools_graph.yaml")
        self.out = open(os.path.join(self.dir, "graph.out"), "w")
        self.p = subprocess.Popen([A.omni, "launch", launch, "--arg", f"mode={mode}", "--arg", f"duration={duration}",
                                   "--arg", f"clock_readers={clock_readers}", "--log-dir", self.dir],
                                  stdout=self.out, stderr=subprocess.STDOUT, env=env(), start_new_session=True)
        self.ended = None
        threading.Thread(target=self._watch, daemon=True).start()

    def _watch(self):
        self.p.wait()
        self.ended = time.monotonic()

    def running(self):
        return self.p.poll() is None

    def wait(self, timeout=60):
        try:
            rc = self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            fail(f"graph {self.dir} still running after {timeout} s")
        self.out.close()
        if rc != 0:
            print(open(os.path.join(self.dir, "graph.out")).read())
            fail(f"graph exited with {rc}")
        return rc

    def kill(self):
        if self.p.poll() is None:
            os.killpg(self.p.pid, signal.SIGTERM)
            try:
                self.p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.p.pid, signal.SIGKILL)
                self.p.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.kill()


def run(cmd, timeout=60, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=kw.pop("env", env()), **kw)
    return r


def echo_once(topic, timeout=30):
    r = run(tool("omni-echo") + [topic, "--json", "--once", "--timeout", "20"], timeout=timeout)
    if r.returncode != 0:
        fail(f"omni-echo {topic} exited {r.returncode}: {r.stderr}")
    lines = [line for line in r.stdout.splitlines() if line.strip()]
    if len(lines) != 1:
        fail(f"omni-echo {topic} --once printed {len(lines)} lines")
    return json.loads(lines[0]), r.stderr


def case_stream():
    echo = subprocess.Popen(tool("omni-echo") + ["/omni/state_estimate"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env(), bufsize=1)
    try:
        with Graph("stream") as g:
            first_line_at = None
            docs = []
            lines = []
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                line = echo.stdout.readline()
                if not line:
                    break
                if first_line_at is None:
                    first_line_at = time.monotonic()
                    still_running = g.running()
                lines.append(line.rstrip("\n"))
                if line.startswith("---"):
                    docs.append(lines[:-1])
                    lines = []
                if len(docs) >= 5:
                    break
            if first_line_at is None:
                fail(f"omni-echo printed nothing: {echo.stderr.read() if echo.poll() is not None else ''}")
            if not still_running:
                fail("the graph had ended before omni-echo printed its first sample: it buffered")
            g.wait()
            print(f"first sample printed {g.ended - first_line_at:.2f} s before the graph ended")
    finally:
        echo.send_signal(signal.SIGINT)
        try:
            _, err = echo.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            echo.kill()
            fail("omni-echo did not stop on SIGINT")
    print("\n".join(docs[0]))
    want = ["stamp:", "  sec:", "  nanosec:", "seq:", "q:", "- ", "- ", "- ", "q_dot:"]
    for got, prefix in zip(docs[0], want):
        if not got.startswith(prefix):
            fail(f"YAML document line '{got}' should start with '{prefix}' (ros2 topic echo's layout)")
    seqs = [int(next(line.split(": ")[1] for line in d if line.startswith("seq:"))) for d in docs]
    if seqs != sorted(seqs) or len(set(seqs)) != len(seqs):
        fail(f"seq not increasing: {seqs}")
    if "rclpy is not importable" not in err or "bundled native module" not in err:
        fail(f"omni-echo did not say once that it uses the bundled native module: {err}")
    if err.count("bundled native module") != 1:
        fail("the backend note was printed more than once")


def case_ros_types():
    # Five omni-echo processes one after the other, each a new participant: about 1 s each on
    # an idle machine, several under a full suite. The graph (time scale 10) runs long enough
    # for all of them (600 s of scenario: 60 s of wall clock) and is stopped when they are done.
    with Graph("ros_types", duration="600.0"):
        tf, _ = echo_once("/tf")
        t = tf["transforms"][0]
        if t["header"]["frame_id"] != "omni/odom" or t["child_frame_id"] != "omni/base_link":
            fail(f"/tf transform frames: {t['header']['frame_id']} -> {t['child_frame_id']}")
        q = t["transform"]["rotation"]
        if abs(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 - 1) > 1e-9:
            fail(f"/tf rotation is not a unit quaternion: {q}")
        odom, _ = echo_once("/omni/odom")
        if len(odom["pose"]["covariance"]) != 36 or odom["child_frame_id"] != "omni/base_link":
            fail(f"/omni/odom decoded wrongly: {odom}")
        r = odom["pose"]["pose"]["position"]
        if not 0.3 < (r["x"] ** 2 + r["y"] ** 2) ** 0.5 < 0.7:
            fail(f"/omni/odom position {r} is not on the paper's 0.5 m circle")
        path, _ = echo_once("/omni/reference_path")
        if not path["poses"] or path["header"]["frame_id"] != "omni/odom":
            fail(f"/omni/reference_path: {len(path['poses'])} poses, frame {path['header']['frame_id']}")
        diag, _ = echo_once("/diagnostics")
        names = [s["name"] for s in diag["status"]]
        if not names or not all(s["level"] in (0, 1, 2, 3) for s in diag["status"]):
            fail(f"/diagnostics: {diag}")
        clock, _ = echo_once("/clock")
        if set(clock["clock"]) != {"sec", "nanosec"}:
            fail(f"/clock: {clock}")
        print(f"/tf {t['header']['frame_id']}->{t['child_frame_id']}, /omni/odom at {r}, "
              f"path of {len(path['poses'])} poses, /diagnostics {names}, /clock {clock}")


def case_values():
    # Lockstep: the plant waits for 2 /clock readers (the trajectory and omni-echo --lockstep),
    # so omni-echo sees every step from 0.
    echo = subprocess.Popen(tool("omni-echo") + ["/omni/state_estimate", "--json", "--lockstep", "--idle", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env())
    with Graph("values", mode="lockstep", duration="60.0", clock_readers="2") as g:
        try:
            out, err = echo.communicate(timeout=90)
        except subprocess.TimeoutExpired:
            echo.kill()
            fail("omni-echo --idle did not end")
        g.wait()
    if echo.returncode != 0:
        fail(f"omni-echo exited {echo.returncode}: {err}")
    by_seq = {}
    for line in out.splitlines():
        m = json.loads(line)
        by_seq.setdefault(m["seq"], m)  # lockstep retransmissions repeat a seq with the same values
    log = os.path.join(A.work, "values", "omni.log")
    rows = [line.split() for line in open(log) if line.strip() and not line.startswith("#")]
    if len(rows) < 500:
        fail(f"the controller's log has {len(rows)} rows")
    mismatches = 0
    for k, row in enumerate(rows):
        m = by_seq.get(k)
        if m is None:
            fail(f"omni-echo missed state_estimate seq {k} (got {len(by_seq)} of {len(rows)})")
        logged = [float(x) for x in row[1:7]]
        if m["q"] + m["q_dot"] != logged:
            mismatches += 1
            if mismatches < 4:
                print(f"seq {k}: echo {m['q'] + m['q_dot']} log {logged}")
    if mismatches:
        fail(f"{mismatches} of {len(rows)} decoded samples differ from the log")
    print(f"{len(rows)} state_estimate samples decoded by omni-echo equal the log's q and q_dot exactly")


def case_list():
    with Graph("list", duration="60.0"):
        time.sleep(1.0)
        r = run(tool("omni-topic") + ["list", "-t"])
        if r.returncode != 0:
            fail(f"omni-topic list -t exited {r.returncode}: {r.stderr}")
        cy = run([A.cyclone_list, "2"], env=dict(env(), CYCLONEDDS_URI=A.cyclone_uri))
        if cy.returncode != 0:
            fail(f"cyclone_list_topics: {cy.stderr}")
    ours = {}
    for line in r.stdout.splitlines():
        name, types = line.split(" [", 1)
        ours[name] = types.rstrip("]")
    theirs = {}
    for line in cy.stdout.splitlines():
        topic, dds_type = line.split("\t")
        if topic.startswith("rt/"):
            p = dds_type.split("::")
            theirs["/" + topic[3:]] = f"{p[0]}/{p[1]}/{p[3][:-1]}"
    print(r.stdout)
    if ours != theirs:
        fail(f"omni-topic list -t and Cyclone DDS differ:\n only omni-topic: "
             f"{sorted(set(ours.items()) - set(theirs.items()))}\n only Cyclone: "
             f"{sorted(set(theirs.items()) - set(ours.items()))}")
    for must in ("/tf", "/omni/odom", "/diagnostics", "/clock", "/omni/state_estimate", "/omni/wheel_command"):
        if must not in ours:
            fail(f"{must} missing from omni-topic list")
    print(f"omni-topic list -t: {len(ours)} topics, the same topics and types as Cyclone DDS sees")


def case_info_hz():
    with Graph("info_hz", duration="60.0"):
        r = run(tool("omni-topic") + ["info", "/omni/state_estimate"])
        if r.returncode != 0:
            fail(f"omni-topic info exited {r.returncode}: {r.stderr}")
        print(r.stdout)
        if "Type: omni_msgs/msg/StateEstimate" not in r.stdout or "Publisher count: 1" not in r.stdout:
            fail("omni-topic info: wrong type or publisher count")
        if "Reliability: RELIABLE" not in r.stdout or "Durability: VOLATILE" not in r.stdout:
            fail("omni-topic info: the writer's QoS is missing")
        hz = run(tool("omni-topic") + ["hz", "/omni/state_estimate", "--duration", "3.5"], timeout=30)
        print(hz.stdout)
        rates = [float(line.split(": ")[1]) for line in hz.stdout.splitlines() if line.startswith("average rate")]
        if hz.returncode != 0 or not rates:
            fail(f"omni-topic hz printed no rate: {hz.stderr}")
        # 10 Hz control at time_scale 10: 100 samples per wall second.
        if not 50 < rates[-1] < 150:
            fail(f"omni-topic hz measured {rates[-1]:.1f} Hz, expected about 100")
    unknown = run(tool("omni-topic") + ["info", "/omni/no_such_topic", "--spin-time", "0.5"])
    if unknown.returncode == 0 or "unknown topic" not in unknown.stderr:
        fail("omni-topic info of an unknown topic did not say so")


def case_waiting():
    p = subprocess.Popen(tool("omni-echo") + ["/omni/later", "--timeout", "2"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env())
    out, err = p.communicate(timeout=30)
    print(err)
    if "waiting for a publisher of /omni/later" not in err or p.returncode != 1:
        fail(f"omni-echo on an unknown topic: rc {p.returncode}, stderr {err}")
    foreign = subprocess.Popen([A.cyclone_foreign, "rt/foreign", "20"], stdout=subprocess.PIPE, text=True,
                               env=dict(env(), CYCLONEDDS_URI=A.cyclone_uri))
    try:
        r = run(tool("omni-echo") + ["/foreign", "--timeout", "15"])
    finally:
        foreign.kill()
        foreign.wait()
    print(r.stderr)
    if r.returncode != 1 or "test_msgs/msg/Foreign" not in r.stderr or "cannot decode" not in r.stderr:
        fail(f"omni-echo on a foreign type: rc {r.returncode}, stderr {r.stderr}")


def case_installed():
    venv = os.path.join(A.work, "venv")
    shutil.rmtree(A.work, ignore_errors=True)
    os.makedirs(A.work)
    src = os.path.join(A.work, "tools")  # a copy: the build writes egg-info and build/ next to setup.py
    shutil.copytree(os.path.join(A.source, "tools"), src, ignore=shutil.ignore_patterns("build", "*.egg-info",
                                                                                        "__pycache__"))
    shutil.copy(os.path.join(A.source, "CMakeLists.txt"), A.work)  # the version's source
    e = dict(os.environ)
    for k in ("PYTHONPATH", "OMNI_NATIVE_PATH"):
        e.pop(k, None)
    e["OMNI_BUILD_DIR"] = A.build
    for cmd in (["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv],
                [os.path.join(venv, "bin", "pip"), "install", "--no-build-isolation", "--no-index", src]):
        r = subprocess.run(cmd, capture_output=True, text=True, env=e, timeout=300)
        if r.returncode != 0:
            fail(f"{' '.join(cmd)}: {r.stdout}\n{r.stderr}")
    e.pop("OMNI_BUILD_DIR")
    outside = os.path.join(A.work, "elsewhere")
    os.makedirs(outside)
    # Another python3 first on PATH must not matter: the entry points use the venv's.
    fake = os.path.join(A.work, "fakebin")
    os.makedirs(fake)
    with open(os.path.join(fake, "python3"), "w") as f:
        f.write("#!/bin/sh\necho 'not this python' >&2\nexit 3\n")
    os.chmod(os.path.join(fake, "python3"), 0o755)
    e["PATH"] = fake + os.pathsep + os.path.join(venv, "bin") + os.pathsep + e["PATH"]
    for name in ("omni-echo", "omni-topic", "omni-monitor", "omni-log"):
        exe = shutil.which(name, path=e["PATH"])
        if exe is None or not exe.startswith(venv):
            fail(f"{name} is not on PATH after pip install ({exe})")
        r = subprocess.run([name, "--help"], capture_output=True, text=True, cwd=outside, env=e, timeout=60)
        if r.returncode != 0 or "usage:" not in r.stdout:
            fail(f"{name} --help from {outside}: rc {r.returncode}\n{r.stderr}")
    with Graph("installed", duration="60.0"):
        r = subprocess.run(["omni-echo", "/omni/controller_status", "--once"], capture_output=True, text=True,
                           cwd=outside, env=e, timeout=60)
        lst = subprocess.run(["omni-topic", "list"], capture_output=True, text=True, cwd=outside, env=e, timeout=60)
    if r.returncode != 0 or "q_err:" not in r.stdout:
        fail(f"installed omni-echo: rc {r.returncode}\n{r.stdout}\n{r.stderr}")
    site = os.path.join(venv, "lib")
    if "bundled native module" not in r.stderr or site not in r.stderr:
        fail(f"installed omni-echo did not use the native module installed with the package: {r.stderr}")
    if "/omni/controller_status" not in lst.stdout:
        fail(f"installed omni-topic list: {lst.stdout} {lst.stderr}")
    print(r.stderr.strip())
    # Neither rclpy nor the native module: the message names the Debian packages and the build step.
    import glob
    pkg = os.path.dirname(glob.glob(os.path.join(venv, "lib", "python3*", "site-packages", "omni_tools",
                                                 "omni_native*.so"))[0])
    hidden = os.path.join(A.work, "hidden")
    os.makedirs(hidden)
    for f in glob.glob(os.path.join(pkg, "omni_native*.so")) + [os.path.join(pkg, "native_build_dir.txt")]:
        shutil.move(f, hidden)
    none = subprocess.run(["omni-echo", "/omni/x", "--timeout", "1"], capture_output=True, text=True, cwd=outside,
                          env=e, timeout=60)
    print(none.stderr.strip())
    if none.returncode == 0 or "pybind11-dev" not in none.stderr or "python3-dev" not in none.stderr:
        fail(f"without a native module: rc {none.returncode}, stderr {none.stderr}")
    print("installed: omni-echo, omni-topic, omni-monitor, omni-log run from", outside)


def main():
    global A
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("--omni", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--cyclone-list")
    ap.add_argument("--cyclone-foreign")
    ap.add_argument("--cyclone-uri")
    A = ap.parse_args()
    if A.case != "installed":
        shutil.rmtree(A.work, ignore_errors=True)
        os.makedirs(A.work)
    globals()["case_" + A.case]()
    print(f"tools.{A.case}: ok")


if __name__ == "__main__":
    main()
