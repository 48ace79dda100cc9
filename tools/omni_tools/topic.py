"""omni-topic: the live domain's topics, like `ros2 topic`.

    omni-topic list [-t]        topics with a publisher or a subscriber, from DDS discovery
    omni-topic info TOPIC       type, publisher and subscription counts, each endpoint's QoS
    omni-topic hz TOPIC         the rate samples arrive at, printed every --period seconds
"""
import argparse
import math
import sys
import time

from omni_tools.backend import open_graph
from omni_tools.graph import echo_qos, topics, wait_for_publishers


def settle(g, spin_time):
    """Lets discovery report the domain for `spin_time` seconds, or until it stops changing."""
    deadline = time.monotonic() + spin_time
    seen, stable_since = None, time.monotonic()
    while time.monotonic() < deadline:
        eps = g.endpoints()
        key = sorted((e.topic, e.gid) for e in eps)
        if key != seen:
            seen, stable_since = key, time.monotonic()
        elif eps and time.monotonic() - stable_since > min(0.5, spin_time / 2):
            return eps
        time.sleep(0.05)
    return g.endpoints()


def cmd_list(g, a):
    for name, types in topics(settle(g, a.spin_time), a.include_hidden).items():
        print(f"{name} [{', '.join(types)}]" if a.show_types else name)
    return 0


def cmd_info(g, a):
    eps = [e for e in settle(g, a.spin_time) if e.topic == a.topic]
    if not eps:
        print(f"omni-topic: unknown topic '{a.topic}'", file=sys.stderr)
        return 1
    print(f"Type: {', '.join(sorted({e.type for e in eps}))}")
    for kind, writers in (("Publisher", True), ("Subscription", False)):
        group = [e for e in eps if e.is_writer == writers]
        print(f"\n{kind} count: {len(group)}\n")
        for e in group:
            print(f"Endpoint type: {'PUBLISHER' if writers else 'SUBSCRIPTION'}")
            print(f"GID: {e.gid}")
            print("QoS profile:")
            for k, v in e.qos.items():
                print(f"  {k}: {v}")
            print()
    return 0


def cmd_hz(g, a):
    types, eps = wait_for_publishers(g, a.topic, a.timeout, "omni-topic")
    if types is None:
        print(f"omni-topic: no publisher of {a.topic} within {a.timeout} s", file=sys.stderr)
        return 1
    if not g.can_decode(types[0]):
        print(f"omni-topic: cannot subscribe to {a.topic}: its type {types[0]} is not one this tool knows",
              file=sys.stderr)
        return 1
    reliable, transient = echo_qos(eps, a.topic)
    stream = g.subscribe(a.topic, types[0], reliable, transient)
    arrivals = []
    reports = 0
    next_report = time.monotonic() + a.period
    end = time.monotonic() + a.duration if a.duration else None
    while not end or time.monotonic() < end:
        if stream.wait(0.05):
            now = time.monotonic()
            n = len(stream.take_raw()) if hasattr(stream, "take_raw") else len(stream.take())
            arrivals.extend([now] * n)
            arrivals = arrivals[-(a.window + 1):]
        if time.monotonic() >= next_report:
            next_report += a.period
            if len(arrivals) < 2:
                print("no new messages", flush=True)
                continue
            gaps = [b - x for x, b in zip(arrivals, arrivals[1:])]
            mean = sum(gaps) / len(gaps)
            std = math.sqrt(sum((x - mean) ** 2 for x in gaps) / len(gaps))
            rate = 1.0 / mean if mean > 0 else float("inf")
            print(f"average rate: {rate:.3f}\n\tmin: {min(gaps):.3f}s max: {max(gaps):.3f}s "
                  f"std dev: {std:.5f}s window: {len(arrivals)}", flush=True)
            reports += 1
    return 0 if reports else 1


def main(argv=None):
    ap = argparse.ArgumentParser(prog="omni-topic", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None, help="default: rclpy if importable")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("list", help="the topics of the domain")
    p.add_argument("-t", "--show-types", action="store_true", help="print each topic's type")
    p.add_argument("--include-hidden", action="store_true", help="also DDS topics that are not ROS topics")
    p.add_argument("--spin-time", type=float, default=2.0, metavar="S", help="discovery time, at most (default 2)")
    p = sub.add_parser("info", help="type, counts and QoS of a topic's endpoints")
    p.add_argument("topic")
    p.add_argument("-v", "--verbose", action="store_true", help="accepted for ros2 compatibility (always verbose)")
    p.add_argument("--spin-time", type=float, default=2.0, metavar="S", help="discovery time, at most (default 2)")
    p = sub.add_parser("hz", help="the rate of a topic")
    p.add_argument("topic")
    p.add_argument("--window", "-w", type=int, default=10000, help="samples the statistics cover")
    p.add_argument("--period", type=float, default=1.0, metavar="S", help="seconds between reports")
    p.add_argument("--duration", type=float, default=0.0, metavar="S", help="stop after S seconds (default: never)")
    p.add_argument("--timeout", type=float, default=0.0, metavar="S", help="give up if nothing publishes within S")
    a = ap.parse_args(argv)
    if getattr(a, "topic", "/").startswith("/") is False:
        a.topic = "/" + a.topic
    g = open_graph(a.backend)
    try:
        return {"list": cmd_list, "info": cmd_info, "hz": cmd_hz}[a.command](g, a)
    except KeyboardInterrupt:
        return 0
    finally:
        g.close()


if __name__ == "__main__":
    sys.exit(main())
