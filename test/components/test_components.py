#!/usr/bin/python3
"""Component libraries built outside the tree (docs/components.md), end to end.

  1. `cmake --install` the build into a fresh prefix; build examples/pid_component against
     that prefix alone (find_package(omni), omni_add_component) and install it into a
     second prefix.
  2. The paper's graph with a PID controller, in lockstep, three ways, by the installed omni:
     the built-in controller (controller.type: pid); the example library in one container
     (--load) beside a second library (test_sink), both registered with the one registry and
     exchanging messages in the process; the example in separate processes, found through
     OMNI_COMPONENT_PATH and through a launch file's `library:` key. Every log must be
     byte-identical to the built-in controller's.
  3. --list-components; refusals with exit code 2 naming the file and the symbol: a file that
     is not there, a library without the stamp, one stamped with another version, one that
     registers a taken name; `omni launch --check` refusing a bad pid.* value of the library.

usage: test_components.py BUILD_DIR SOURCE_DIR TEST_LIBRARY_DIR READELF
"""
import filecmp
import os
import shutil
import subprocess
import sys
import tempfile

BUILD, SOURCE, TEST_LIBS, READELF = (os.path.abspath(a) for a in sys.argv[1:5])
EXAMPLE = os.path.join(SOURCE, "examples", "pid_component")
SCENARIO = os.path.join(EXAMPLE, "pid_scenario.yaml")
DOMAIN = "21"  # fixed domain of this test (docs/testing.md)
DURATION = "*.duration=20"

failures = []


def run(cmd, env=None, expect=0, timeout=300, cwd=None):
    e = dict(os.environ)
    e["ROS_DOMAIN_ID"] = DOMAIN
    e.pop("OMNI_COMPONENT_PATH", None)
    if env:
        e.update(env)
    p = subprocess.run(cmd, env=e, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    if expect is not None and p.returncode != expect:
        print("FAIL: %s\n  exit %d, expected %d\n  stdout: %s\n  stderr: %s" %
              (" ".join(cmd), p.returncode, expect, p.stdout[-3000:], p.stderr[-3000:]))
        sys.exit(1)
    return p


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what)
    if not cond:
        failures.append(what)


def graph_components(controller):
    out = []
    for c in ("trajectory", "plant", "observer", controller):
        out += ["--component", c]
    return out


tmp = tempfile.mkdtemp(prefix="omni-components-")
try:
    prefix = os.path.join(tmp, "prefix")
    run(["cmake", "--install", BUILD, "--prefix", prefix])
    omni = os.path.join(prefix, "bin", "omni")
    check(os.path.exists(os.path.join(prefix, "lib", "cmake", "omni", "omniConfig.cmake")), "the package config is installed")
    check(os.path.exists(os.path.join(prefix, "include", "omni", "runtime", "controller_host.hpp")),
          "the runtime's public headers are installed")
    for lib in ("libomni_middleware.so", "libomni_runtime_graph.so", "libomni_msgs_cpp.so"):
        check(os.path.exists(os.path.join(prefix, "lib", lib)), "lib/%s is installed (shared)" % lib)

    # The example, against the installed package only (no path into this tree).
    ex_build, ex_prefix = os.path.join(tmp, "example-build"), os.path.join(tmp, "example-prefix")
    run(["cmake", "-S", EXAMPLE, "-B", ex_build, "-G", "Ninja", "-DCMAKE_PREFIX_PATH=" + prefix])
    run(["cmake", "--build", ex_build], timeout=600)
    run(["cmake", "--install", ex_build, "--prefix", ex_prefix])
    my_pid = os.path.join(ex_build, "libmy_pid.so")
    check(os.path.exists(my_pid), "the example builds a shared library libmy_pid.so")
    needed = run([READELF, "-d", my_pid]).stdout
    check("libomni_runtime_graph.so" in needed and "libomni_middleware.so" in needed,
          "libmy_pid.so links the installed runtime and middleware (no copy of the registry)")
    index = os.path.join(ex_prefix, "share", "omni", "components", "my_pid")
    check(os.path.exists(index) and open(index).read().split() == ["my_pid", "lib/libmy_pid.so"],
          "the installed index names my_pid in lib/libmy_pid.so")

    def logdir(name):
        d = os.path.join(tmp, name)
        os.makedirs(d)
        return d

    # 2a. The built-in PID controller.
    ref = logdir("builtin")
    run([omni, "container", "--params", SCENARIO, "--set", DURATION, "--log-dir", ref] + graph_components("controller"))
    ref_log = os.path.join(ref, "omni.log")
    rows = sum(1 for _ in open(ref_log))
    check(rows > 150, "the built-in pid controller's log has %d lines" % rows)

    # 2b. The example and a second library in one container.
    one = logdir("one-container")
    p = run([omni, "container", "--load", my_pid, "--load", os.path.join(TEST_LIBS, "libtest_sink.so"),
             "--params", SCENARIO, "--set", DURATION, "--log-dir", one] + graph_components("my_pid") +
            ["--component", "test_sink"])
    check(filecmp.cmp(ref_log, os.path.join(one, "omni.log"), shallow=False),
          "one container, --load: the log is byte-identical to the built-in pid controller's")
    sink = [l for l in p.stdout.splitlines() if l.startswith("test_sink:")]
    counts = [int(w) for w in sink[0].replace(",", " ").split() if w.isdigit()] if len(sink) == 1 else []
    check(len(counts) == 3 and counts[0] >= 200 and counts[1] == 200,
          "test_sink (a second library) received every step of my_pid in the process: %s" % sink)

    # 2c. Separate processes: the controller found through OMNI_COMPONENT_PATH...
    procs = logdir("processes")
    launch = os.path.join(tmp, "pid_graph.yaml")
    with open(launch, "w") as f:
        f.write("processes:\n")
        for c in ("trajectory", "plant", "observer", "my_pid"):
            f.write("  - {name: %s, type: component, namespace: /omni, plugin: %s, parameters: [%s], "
                    "overrides: ['%s']}\n" % (c, c, SCENARIO, DURATION))
    run([omni, "launch", launch, "--log-dir", procs], env={"OMNI_COMPONENT_PATH": ex_prefix + ":" + prefix})
    check(filecmp.cmp(ref_log, os.path.join(procs, "omni.log"), shallow=False),
          "separate processes, OMNI_COMPONENT_PATH: the log is byte-identical to the built-in pid controller's")
    # ... and through the launch file's library: key.
    lib_procs = logdir("processes-library-key")
    launch_lib = os.path.join(tmp, "pid_graph_library.yaml")
    with open(launch_lib, "w") as f:
        f.write(open(launch).read().replace("plugin: my_pid,", "plugin: my_pid, library: %s," % my_pid))
    run([omni, "launch", launch_lib, "--check"])
    run([omni, "launch", launch_lib, "--log-dir", lib_procs])
    check(filecmp.cmp(ref_log, os.path.join(lib_procs, "omni.log"), shallow=False),
          "separate processes, library: key: the log is byte-identical to the built-in pid controller's")

    # 3. Listing and refusals.
    listing = run([omni, "container", "--list-components", "--load", my_pid]).stdout
    check(my_pid + ":\n  my_pid" in listing and "built in:\n" in listing and "  controller " in listing,
          "--list-components lists my_pid under its library and the built-in components")
    listing = run([omni, "container", "--list-components"], env={"OMNI_COMPONENT_PATH": ex_prefix}).stdout
    check("libmy_pid.so:\n  my_pid" in listing, "--list-components lists OMNI_COMPONENT_PATH's components")

    def refused(args, *needles, env=None):
        p = run([omni] + args, env=env, expect=2)
        ok = all(n in p.stderr for n in needles)
        check(ok, "exit 2 for %s, naming %s" % (" ".join(a.replace(tmp, "TMP") for a in args[:3]), needles))
        if not ok:
            print("  stderr:", p.stderr[-1500:])

    missing = os.path.join(tmp, "libnot_there.so")
    refused(["container", "--load", missing, "--params", SCENARIO, "--component", "my_pid"], missing, "cannot load")
    nostamp = os.path.join(TEST_LIBS, "libtest_nostamp.so")
    refused(["container", "--load", nostamp, "--params", SCENARIO, "--component", "test_sink"], nostamp,
            "omni_component_abi", "not a component library")
    stale = os.path.join(TEST_LIBS, "libtest_stale.so")
    refused(["container", "--load", stale, "--params", SCENARIO, "--component", "test_stale"], stale,
            "omni_component_abi", "omni 0.0.0")
    duplicate = os.path.join(TEST_LIBS, "libtest_duplicate.so")
    refused(["container", "--load", duplicate, "--params", SCENARIO, "--component", "controller"], duplicate,
            "registers component 'controller'")
    refused(["container", "--list-components", "--load", duplicate], duplicate, "registers component 'controller'")
    refused(["run", "not_a_component", "--params", SCENARIO], "unknown component 'not_a_component'",
            env={"OMNI_COMPONENT_PATH": ex_prefix})
    bad = os.path.join(tmp, "bad_gain.yaml")
    with open(bad, "w") as f:
        text = open(launch_lib).read().splitlines(True)
        text[-1] = text[-1].replace("overrides: ['%s']" % DURATION, "overrides: ['%s', 'controller.pid.kp=[1, -1, 1]']" % DURATION)
        f.write("".join(text))
    refused(["launch", bad, "--check"], "pid.kp")
    bad_lib = os.path.join(tmp, "bad_library.yaml")
    with open(bad_lib, "w") as f:
        f.write(open(launch_lib).read().replace(my_pid, missing))
    refused(["launch", bad_lib, "--check"], bad_lib, "library", missing)
finally:
    shutil.rmtree(tmp, ignore_errors=True)

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("all checks passed")
