"""The live domain for omni-topic and omni-echo: its topics, their types and QoS from DDS
discovery, and subscriptions to any of them that yield decoded samples (dicts in IDL field
order). Two implementations with one interface:

- NativeGraph: the bundled omni_native module (Fast DDS); samples arrive as CDR and are
  decoded in Python from the IDL of idl/ compiled into the module.
- RclpyGraph: a plain rclpy node, as `ros2 topic` uses it (only a ROS 2 machine runs it).

Names follow ROS 2's conventions for DDS (rmw_fastrtps): topic /a/b is DDS topic rt/a/b, and
type pkg/msg/T is DDS type pkg::msg::dds_::T_. Other DDS topics (ros_discovery_info, the
rq/ and rr/ service topics) are hidden unless asked for, as `ros2 topic list` hides them.
"""
from dataclasses import dataclass, field
import sys
import time


def ros_topic(dds_topic):
    """rt/omni/x -> /omni/x; None for a DDS topic that is not a ROS topic."""
    return "/" + dds_topic[3:] if dds_topic.startswith("rt/") else None


def dds_topic(ros_name):
    return "rt" + (ros_name if ros_name.startswith("/") else "/" + ros_name)


def ros_type(dds_type):
    """pkg::msg::dds_::T_ -> pkg/msg/T; other names are returned as they are."""
    parts = dds_type.split("::")
    if len(parts) == 4 and parts[2] == "dds_" and parts[3].endswith("_"):
        return f"{parts[0]}/{parts[1]}/{parts[3][:-1]}"
    return dds_type


@dataclass
class Endpoint:
    topic: str           # ROS name (/omni/reference), or the DDS name for hidden topics
    type: str            # ROS type (omni_msgs/msg/Reference)
    is_writer: bool
    gid: str
    qos: dict = field(default_factory=dict)  # Reliability, Durability, Deadline, Liveliness, ...


def topics(endpoints, include_hidden=False):
    """{topic: sorted types} of the endpoints (writers and readers alike, as ros2 topic list)."""
    out = {}
    for e in endpoints:
        if e.topic.startswith("/") or include_hidden:
            out.setdefault(e.topic, set()).add(e.type)
    return {t: sorted(v) for t, v in sorted(out.items())}


def wait_for_publishers(g, topic, timeout, prog):
    """(types of the topic's publishers, every endpoint) once a publisher of `topic` is
    discovered; (None, endpoints) after `timeout` s (0: wait for ever). Says once, on stderr,
    what it waits for."""
    said = False
    start = time.monotonic()
    while True:
        eps = g.endpoints()
        types = sorted({e.type for e in eps if e.topic == topic and e.is_writer})
        if types:
            return types, eps
        if not said:
            known = sorted({e.type for e in eps if e.topic == topic})
            hint = f" (subscribed to as {known[0]})" if known else ""
            print(f"{prog}: waiting for a publisher of {topic}{hint}...", file=sys.stderr, flush=True)
            said = True
        if timeout and time.monotonic() - start > timeout:
            return None, eps
        time.sleep(0.05)


def echo_qos(endpoints, topic):
    """The QoS `ros2 topic echo` picks: RELIABLE / TRANSIENT_LOCAL only if every publisher offers it."""
    pubs = [e for e in endpoints if e.topic == topic and e.is_writer]
    reliable = bool(pubs) and all(e.qos.get("Reliability") == "RELIABLE" for e in pubs)
    transient = bool(pubs) and all(e.qos.get("Durability") == "TRANSIENT_LOCAL" for e in pubs)
    return reliable, transient


def _seconds(v):
    """A discovered duration as ros2 topic info -v prints it."""
    if v == float("inf") or v <= 0:
        return "Infinite"
    return f"{round(v * 1e9)} nanoseconds"


class NativeGraph:
    name = "native"

    def __init__(self):
        from omni_tools.backend import _import_native
        from omni_tools.idl import parse_idl_texts
        self._m = _import_native()
        self._g = self._m.Graph()
        self._structs = parse_idl_texts(self._m.idl_texts())
        self._wire = {ros for ros, _ in self._m.wire_types()}

    def endpoints(self):
        out = []
        for d in self._g.endpoints():
            name = ros_topic(d["dds_topic"]) or d["dds_topic"]
            qos = {"Reliability": d["reliability"], "History (Depth)": "UNKNOWN", "Durability": d["durability"],
                   "Lifespan": "Infinite", "Deadline": _seconds(d["deadline"]), "Liveliness": d["liveliness"],
                   "Liveliness lease duration": _seconds(d["liveliness_lease_duration"])}
            out.append(Endpoint(name, ros_type(d["dds_type"]), d["is_writer"], d["gid"], qos))
        return out

    def can_decode(self, type_name):
        return type_name in self._wire and type_name in self._structs

    def subscribe(self, topic, type_name, reliable=True, transient_local=False, depth=1000):
        """A stream of decoded samples: .wait(timeout) -> bool, .take() -> [(dict, stamp_ns)]."""
        from omni_tools.cdr import decode
        if not self.can_decode(type_name):
            raise LookupError(f"cannot decode type '{type_name}' of {topic}: the native module knows "
                              f"{', '.join(sorted(self._wire))}")
        sub = self._g.subscribe_raw(dds_topic(topic), type_name, reliable, transient_local, depth)
        structs = self._structs

        class _Stream:
            def wait(self, timeout):
                return sub.wait(timeout)

            def take(self):
                return [(decode(b, type_name, structs), stamp) for b, stamp in sub.take()]

            def take_raw(self):
                return sub.take()

            def matched_publishers(self):
                return sub.matched_publishers()
        return _Stream()

    def close(self):
        self._g.close()


class RclpyGraph:
    """rclpy's graph API and subscriptions, exactly as a ROS 2 user's script would use them."""
    name = "rclpy"

    def __init__(self):
        import rclpy
        import threading
        rclpy.init()
        self._rclpy = rclpy
        self._node = rclpy.create_node("omni_tools", start_parameter_services=False)
        self._executor = rclpy.executors.SingleThreadedExecutor()
        self._executor.add_node(self._node)
        self._spin = threading.Thread(target=self._executor.spin, daemon=True)
        self._spin.start()

    def endpoints(self):
        out = []
        for topic, _types in self._node.get_topic_names_and_types():
            for is_writer, infos in ((True, self._node.get_publishers_info_by_topic(topic)),
                                     (False, self._node.get_subscriptions_info_by_topic(topic))):
                for i in infos:
                    q = i.qos_profile
                    qos = {"Reliability": q.reliability.name, "History (Depth)": f"{q.history.name} ({q.depth})",
                           "Durability": q.durability.name, "Lifespan": str(q.lifespan),
                           "Deadline": str(q.deadline), "Liveliness": q.liveliness.name,
                           "Liveliness lease duration": str(q.liveliness_lease_duration)}
                    out.append(Endpoint(topic, i.topic_type, is_writer, ".".join(f"{b:02x}" for b in i.endpoint_gid),
                                        qos))
        return out

    def can_decode(self, type_name):
        try:
            from rosidl_runtime_py.utilities import get_message
            get_message(type_name)
            return True
        except (AttributeError, ModuleNotFoundError, ValueError):
            return False

    def subscribe(self, topic, type_name, reliable=True, transient_local=False, depth=1000):
        import queue
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosidl_runtime_py import message_to_ordereddict
        from rosidl_runtime_py.utilities import get_message
        q = queue.Queue()
        qos = QoSProfile(depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE)
        sub = self._node.create_subscription(get_message(type_name), topic,
                                             lambda m: q.put((message_to_ordereddict(m), time.time_ns())), qos)

        class _Stream:
            def wait(self, timeout):
                try:
                    item = q.get(timeout=timeout)
                except queue.Empty:
                    return False
                q.queue.appendleft(item)
                return True

            def take(self):
                out = []
                while not q.empty():
                    out.append(q.get_nowait())
                return out

            def matched_publishers(self):
                return sub.get_publisher_count() if hasattr(sub, "get_publisher_count") else 1
        return _Stream()

    def close(self):
        self._executor.shutdown()
        self._node.destroy_node()
        self._rclpy.shutdown()
