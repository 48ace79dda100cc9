"""ROS 2 parameter and lifecycle services of a node, through rclpy or the native module.

Both clients have the same methods (list, get, describe, set, set_atomically, state,
transitions, change_state); with rclpy they are plain rclpy service clients of
rcl_interfaces/srv/* and lifecycle_msgs/srv/*, which is how a ROS 2 user's script tunes the
graph (examples/tune_eta.py).
"""
import sys
import time

from omni_tools.backend import _choose, _import_native

# rcl_interfaces/msg/ParameterType
TYPE_NAMES = {0: "not set", 1: "bool", 2: "integer", 3: "double", 4: "string", 5: "byte_array",
              6: "bool_array", 7: "integer_array", 8: "double_array", 9: "string_array"}


class NativeNode:
    """The node's services through omni_native (Fast DDS, the project's middleware)."""

    def __init__(self, node, timeout=5.0):
        self._g = _import_native().Graph()
        self._n = self._g.node(node, timeout)
        for name in ("list", "get", "describe", "set", "set_atomically", "state", "transitions", "change_state"):
            setattr(self, name, getattr(self._n, name))

    def close(self):
        self._n = None
        self._g.close()


class RclpyNode:
    """The node's services as plain rclpy service clients."""

    def __init__(self, node, timeout=5.0):
        import rclpy
        from rcl_interfaces import srv as ps
        from lifecycle_msgs import srv as ls
        self._rclpy = rclpy
        self._timeout = timeout
        rclpy.init()
        self._node = rclpy.create_node("omni_param")
        c = self._node.create_client
        self._c = {
            "list": c(ps.ListParameters, node + "/list_parameters"),
            "get": c(ps.GetParameters, node + "/get_parameters"),
            "describe": c(ps.DescribeParameters, node + "/describe_parameters"),
            "set": c(ps.SetParameters, node + "/set_parameters"),
            "set_atomically": c(ps.SetParametersAtomically, node + "/set_parameters_atomically"),
            "get_state": c(ls.GetState, node + "/get_state"),
            "change_state": c(ls.ChangeState, node + "/change_state"),
            "transitions": c(ls.GetAvailableTransitions, node + "/get_available_transitions"),
        }

    def _call(self, which, request):
        client = self._c[which]
        if not client.wait_for_service(timeout_sec=self._timeout):
            raise RuntimeError(f"{client.srv_name}: no such service (is the node running?)")
        future = client.call_async(request)
        self._rclpy.spin_until_future_complete(self._node, future, timeout_sec=self._timeout)
        if not future.done():
            raise RuntimeError(f"{client.srv_name}: no reply")
        return future.result()

    @staticmethod
    def _value(v):
        return [None, v.bool_value, v.integer_value, v.double_value, v.string_value, list(v.byte_array_value),
                list(v.bool_array_value), list(v.integer_array_value), list(v.double_array_value),
                list(v.string_array_value)][v.type]

    @staticmethod
    def _parameter(name, value):
        from rcl_interfaces.msg import Parameter, ParameterValue
        v = ParameterValue()
        if isinstance(value, bool):
            v.type, v.bool_value = 1, value
        elif isinstance(value, int):
            v.type, v.integer_value = 2, value
        elif isinstance(value, float):
            v.type, v.double_value = 3, value
        elif isinstance(value, str):
            v.type, v.string_value = 4, value
        elif all(isinstance(x, int) and not isinstance(x, bool) for x in value):
            v.type, v.integer_array_value = 7, list(value)
        else:
            v.type, v.double_array_value = 8, [float(x) for x in value]
        return Parameter(name=name, value=v)

    def list(self):
        from rcl_interfaces.srv import ListParameters
        return list(self._call("list", ListParameters.Request()).result.names)

    def get(self, names):
        from rcl_interfaces.srv import GetParameters
        r = self._call("get", GetParameters.Request(names=list(names)))
        if len(r.values) != len(names):
            raise RuntimeError(f"a parameter of {names} is not declared")
        return [self._value(v) for v in r.values]

    def describe(self, names):
        from rcl_interfaces.srv import DescribeParameters
        r = self._call("describe", DescribeParameters.Request(names=list(names)))
        out = []
        for d in r.descriptors:
            x = {"name": d.name, "type": d.type, "description": d.description,
                 "additional_constraints": d.additional_constraints, "read_only": d.read_only}
            for rng in list(d.floating_point_range) + list(d.integer_range):
                x["range"] = (rng.from_value, rng.to_value)
            out.append(x)
        return out

    def set(self, name, value):
        from rcl_interfaces.srv import SetParameters
        r = self._call("set", SetParameters.Request(parameters=[self._parameter(name, value)]))
        return r.results[0].successful, r.results[0].reason

    def set_atomically(self, values):
        from rcl_interfaces.srv import SetParametersAtomically
        r = self._call("set_atomically", SetParametersAtomically.Request(
            parameters=[self._parameter(k, v) for k, v in values.items()]))
        return r.result.successful, r.result.reason

    def state(self):
        from lifecycle_msgs.srv import GetState
        s = self._call("get_state", GetState.Request()).current_state
        return s.id, s.label

    def transitions(self):
        from lifecycle_msgs.srv import GetAvailableTransitions
        r = self._call("transitions", GetAvailableTransitions.Request())
        return [(t.transition.id, t.transition.label, t.goal_state.label) for t in r.available_transitions]

    def change_state(self, label, id=0):
        from lifecycle_msgs.srv import ChangeState
        rq = ChangeState.Request()
        rq.transition.id, rq.transition.label = id, label
        return self._call("change_state", rq).success

    def close(self):
        self._node.destroy_node()
        self._rclpy.shutdown()


def open_node(node, prefer=None, timeout=5.0):
    """The services of `node` ("/omni/controller"): rclpy if importable, else omni_native."""
    if not node.startswith("/"):
        raise SystemExit(f"a node is named in full, e.g. /omni/controller, not {node}")
    return _choose(prefer, lambda: RclpyNode(node, timeout), lambda: NativeNode(node, timeout))


def dump_yaml(node, names, values):
    """A parameter file --params accepts: the node's section, nested maps for dotted keys."""
    import yaml
    tree = {}
    for name, value in zip(names, values):
        parts = name.split(".")
        d = tree
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = value
    return yaml.safe_dump({node: {"ros__parameters": tree}}, default_flow_style=None, sort_keys=True)


def parse_value(text):
    """A value as a parameter file would hold it: 1.5, [1, 2, 3], true, text."""
    import yaml
    v = yaml.safe_load(text)
    if isinstance(v, (dict, type(None))):
        raise SystemExit(f"'{text}' is not a parameter value (a number, a list of numbers, true/false or text)")
    return v


def wait_ok(fn, attempts=3):
    for i in range(attempts):
        try:
            return fn()
        except RuntimeError:
            if i == attempts - 1:
                raise
            time.sleep(0.5)


def _print(*a):
    print(*a, flush=True)


def param_main(argv=None):
    """omni-param list|get|set|describe|dump NODE ..."""
    import argparse
    ap = argparse.ArgumentParser(prog="omni-param", description="ROS 2 parameters of a running node (ros2 param)")
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None, help="default: rclpy if importable")
    ap.add_argument("--timeout", type=float, default=5.0, metavar="S", help="wait for the service (default 5)")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("list", help="the node's parameters")
    p.add_argument("node")
    p = sub.add_parser("get", help="their values")
    p.add_argument("node")
    p.add_argument("names", nargs="+")
    p = sub.add_parser("describe", help="type, range, read-only, description")
    p.add_argument("node")
    p.add_argument("names", nargs="+")
    p = sub.add_parser("set", help="change one at run time (it takes effect at the next control period)")
    p.add_argument("node")
    p.add_argument("name")
    p.add_argument("value")
    p = sub.add_parser("dump", help="every parameter as a parameter file (--params takes it)")
    p.add_argument("node")
    p.add_argument("-o", "--output", default="-", help="file (default: stdout)")
    a = ap.parse_args(argv)
    n = open_node(a.node, a.backend, a.timeout)
    try:
        if a.command == "list":
            for name in n.list():
                _print(name)
        elif a.command == "get":
            for name, value in zip(a.names, n.get(a.names)):
                _print(f"{name}: {value}")
        elif a.command == "describe":
            for d in n.describe(a.names):
                _print(f"{d['name']}: {TYPE_NAMES.get(d['type'], d['type'])}"
                       f"{' (read-only)' if d['read_only'] else ''}\n  {d['description']}"
                       + (f"\n  {d['additional_constraints']}" if d["additional_constraints"] else ""))
        elif a.command == "set":
            ok, reason = n.set(a.name, parse_value(a.value))
            if not ok:
                print(f"omni-param: {a.node} {a.name}: {reason}", file=sys.stderr)
                return 1
            _print(f"{a.node} {a.name}: set")
        elif a.command == "dump":
            names = n.list()
            text = dump_yaml(a.node, names, n.get(names))
            if a.output == "-":
                sys.stdout.write(text)
            else:
                with open(a.output + ".tmp", "w", encoding="utf-8") as f:
                    f.write(text)
                import os
                os.replace(a.output + ".tmp", a.output)
        return 0
    except RuntimeError as e:
        print(f"omni-param: {e}", file=sys.stderr)
        return 1
    finally:
        n.close()


def lifecycle_main(argv=None):
    """omni-lifecycle get|set|list NODE ..."""
    import argparse
    ap = argparse.ArgumentParser(prog="omni-lifecycle", description="lifecycle of a running node (ros2 lifecycle)")
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None, help="default: rclpy if importable")
    ap.add_argument("--timeout", type=float, default=5.0, metavar="S", help="wait for the service (default 5)")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("get", help="the current state")
    p.add_argument("node")
    p = sub.add_parser("list", help="the transitions available from it")
    p.add_argument("node")
    p = sub.add_parser("set", help="take a transition (activate, deactivate, shutdown)")
    p.add_argument("node")
    p.add_argument("transition")
    a = ap.parse_args(argv)
    n = open_node(a.node, a.backend, a.timeout)
    try:
        if a.command == "get":
            sid, label = n.state()
            _print(f"{label} [{sid}]")
        elif a.command == "list":
            for tid, label, goal in n.transitions():
                _print(f"- {label} [{tid}]\n\tStart: {n.state()[1]}\n\tGoal: {goal}")
        elif a.command == "set":
            t = a.transition
            ok = n.change_state("", int(t)) if t.isdigit() else n.change_state(t)
            if not ok:
                print(f"omni-lifecycle: {a.node}: transition {t} refused (not available from {n.state()[1]})",
                      file=sys.stderr)
                return 1
            _print("Transitioning successful")
        return 0
    except RuntimeError as e:
        print(f"omni-lifecycle: {e}", file=sys.stderr)
        return 1
    finally:
        n.close()
