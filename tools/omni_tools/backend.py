"""Backend selection: rclpy if importable, else omni_native. Both yield dicts."""
import os
import sys
import time

# Fields of each omni_msgs type, in IDL order (rclpy messages -> dicts).
_FIELDS = {
    "Reference": ["t", "q", "q_dot", "q_ddot"],
    "MeasuredPose": ["q"],
    "StateEstimate": ["q", "q_dot"],
    "WheelCommand": ["torque", "wheel_speed_rpm", "mode"],
    "ControllerStatus": ["t", "q_err", "q_err_dot", "s", "d_hat", "weight_norm", "mode", "fault",
                         "deadline_misses", "dropped_samples", "hardware_fault", "hardware_errors"],
    "GroundTruth": ["q", "q_dot", "disturbance"],
}
_LEAF_TYPE = {"reference": "Reference", "measured_pose": "MeasuredPose", "state_estimate": "StateEstimate",
              "wheel_command": "WheelCommand", "controller_status": "ControllerStatus",
              "ground_truth": "GroundTruth", "clock": "Clock"}


_NATIVE_HELP = ("omni_native is built by the README's commands (bringup/setup.sh builds the target omni_native, "
                "which needs the Debian packages pybind11-dev and python3-dev) into <build>/python; "
                "`pip install --no-build-isolation ./tools` copies it into the installed package; "
                "OMNI_NATIVE_PATH=<build>/python names another build")


def _native_candidates():
    """Where omni_native may be: OMNI_NATIVE_PATH, the installed package, then build trees."""
    here = os.path.dirname(os.path.abspath(__file__))
    dirs = [p for p in os.environ.get("OMNI_NATIVE_PATH", "").split(os.pathsep) if p]
    dirs.append(here)  # the copy `pip install ./tools` put into the package
    recorded = os.path.join(here, "native_build_dir.txt")  # the build the package was installed from
    if os.path.exists(recorded):
        with open(recorded, encoding="utf-8") as f:
            dirs.append(f.read().strip())
    if os.environ.get("OMNI_BUILD_DIR"):
        dirs.append(os.path.join(os.environ["OMNI_BUILD_DIR"], "python"))
    dirs.append(os.path.join(here, "..", "..", "build", "python"))  # tools/ of a source tree
    return dirs


def _import_native():
    import importlib.machinery
    import importlib.util
    tried = []
    for d in _native_candidates():
        spec = importlib.machinery.PathFinder.find_spec("omni_native", [d])
        if spec is None:
            tried.append(d)
            continue
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules["omni_native"] = module
        return module
    raise ImportError("no omni_native module in " + ", ".join(os.path.normpath(d) for d in tried))


class NativeBackend:
    name = "native (omni_native over Fast DDS)"

    def __init__(self):
        self._m = _import_native()
        self._g = self._m.Graph()

    def subscribe(self, topic, best_effort=False):
        return self._g.subscribe(topic, best_effort)

    def wait_for_publishers(self, timeout):
        return self._g.wait_for_publishers(timeout)

    def spin_once(self, timeout):
        time.sleep(timeout)  # the native Graph spins on its own thread

    def close(self):
        self._g.close()


class _RclpySub:
    def __init__(self, node, topic, msg_type, fields, qos):
        self._queue = []
        self._fields = fields
        self._sub = node.create_subscription(msg_type, topic, self._cb, qos)
        self._node = node
        self.topic = topic

    def _cb(self, msg):
        if self._fields is None:  # rosgraph_msgs/Clock
            self._queue.append({"clock": msg.clock.sec + 1e-9 * msg.clock.nanosec})
            return
        d = {"stamp": msg.stamp.sec + 1e-9 * msg.stamp.nanosec, "seq": msg.seq}
        for f in self._fields:
            v = getattr(msg, f)
            d[f] = list(v) if hasattr(v, "__len__") else v
        self._queue.append(d)

    def take(self):
        out, self._queue = self._queue, []
        return out

    def matched_publishers(self):
        return self._node.count_publishers(self.topic)


class RclpyBackend:
    name = "rclpy"

    def __init__(self):
        import rclpy
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        self._rclpy = rclpy
        self._qos = QoSProfile
        self._rel = ReliabilityPolicy
        rclpy.init()
        self._node = rclpy.create_node("omni_tools")
        self._subs = []

    def subscribe(self, topic, best_effort=False):
        leaf = topic.rsplit("/", 1)[-1]
        type_name = _LEAF_TYPE.get(leaf)
        if type_name is None:
            raise ValueError(f"no known type for topic {topic}")
        if type_name == "Clock":
            from rosgraph_msgs.msg import Clock as msg_type
            fields = None
        else:
            import omni_msgs.msg as om
            msg_type = getattr(om, type_name)
            fields = _FIELDS[type_name]
        qos = self._qos(depth=1000, reliability=self._rel.BEST_EFFORT if best_effort else self._rel.RELIABLE)
        s = _RclpySub(self._node, topic, msg_type, fields, qos)
        self._subs.append(s)
        return s

    def wait_for_publishers(self, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if all(s.matched_publishers() > 0 for s in self._subs):
                return True
            self._rclpy.spin_once(self._node, timeout_sec=0.01)
        return False

    def spin_once(self, timeout):
        self._rclpy.spin_once(self._node, timeout_sec=timeout)

    def close(self):
        self._node.destroy_node()
        self._rclpy.shutdown()


def _choose(prefer, make_rclpy, make_native):
    """rclpy when importable (or asked for), else the bundled native module; says which, once."""
    if prefer in (None, "rclpy"):
        try:
            import rclpy  # noqa: F401
        except ImportError as e:
            if prefer == "rclpy":
                raise SystemExit(f"omni_tools: rclpy requested but not importable: {e}")
            rclpy_error = e
        else:
            b = make_rclpy()
            print("omni_tools: using rclpy", file=sys.stderr)
            return b
    else:
        rclpy_error = None
    try:
        b = make_native()
    except ImportError as e:
        why = f"rclpy is not importable ({rclpy_error}) and " if rclpy_error else ""
        raise SystemExit(f"omni_tools: {why}the native module cannot be loaded ({e}). {_NATIVE_HELP}. "
                         "On a ROS 2 machine, source the workspace that has omni_msgs instead.")
    where = os.path.dirname(os.path.abspath(sys.modules["omni_native"].__file__))
    note = "rclpy is not importable, so " if rclpy_error else ""
    print(f"omni_tools: {note}using the bundled native module omni_native (Fast DDS) from {where}", file=sys.stderr)
    return b


def open_backend(prefer=None):
    """prefer: None (rclpy if importable), "rclpy" or "native". Prints the choice to stderr."""
    return _choose(prefer, RclpyBackend, NativeBackend)


def open_graph(prefer=None):
    """The domain as omni-topic and omni-echo see it (omni_tools.graph)."""
    from omni_tools import graph
    return _choose(prefer, graph.RclpyGraph, graph.NativeGraph)


def collect(backend, subs, idle, max_time, until=None):
    """Runs until `idle` s without data after the first sample, `max_time` s, or until(all) is true.
    Returns {topic: [samples]}."""
    data = {s.topic: [] for s in subs}
    start = last = time.monotonic()
    got_any = False
    while time.monotonic() - start < max_time:
        n = 0
        for s in subs:
            new = s.take()
            data[s.topic].extend(new)
            n += len(new)
        now = time.monotonic()
        if n:
            got_any, last = True, now
            if until and until(data):
                break
        elif got_any and now - last > idle:
            break
        backend.spin_once(0.002)
    return data


def attach(backend, topics, clock=True, timeout=20.0):
    """Subscribes to `topics`, waits for their publishers, then to /clock (a lockstep
    simulator waits for clock readers before its first step, so nothing is missed)."""
    subs = [backend.subscribe(t) for t in topics]
    if not backend.wait_for_publishers(timeout):
        missing = [s.topic for s in subs if s.matched_publishers() == 0]
        raise SystemExit(f"omni_tools: no publisher within {timeout} s on {', '.join(missing)}")
    if clock:
        subs.append(backend.subscribe("/clock"))
    return subs
