"""omni-echo TOPIC: print each sample of a topic as it arrives, like `ros2 topic echo`.

The type comes from DDS discovery, so every topic of the graph echoes: the omni_msgs topics,
/clock, /tf, /omni/odom, /omni/reference_path, /diagnostics. Each sample is a YAML document
followed by '---' (or, with --json, one JSON object per line). A topic that nobody publishes
yet is waited for, saying so on stderr.
"""
import argparse
import sys
import time

from omni_tools.backend import open_graph
from omni_tools.fmt import to_json, to_yaml
from omni_tools.graph import echo_qos, wait_for_publishers


def main(argv=None):
    ap = argparse.ArgumentParser(prog="omni-echo", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("topic", help="ROS name, e.g. /omni/controller_status or /tf")
    ap.add_argument("--json", action="store_true", help="one JSON object per line instead of YAML documents")
    ap.add_argument("--once", action="store_true", help="print the first sample, then exit")
    ap.add_argument("--count", type=int, default=0, metavar="N", help="exit after N samples")
    ap.add_argument("--timeout", type=float, default=0.0, metavar="S",
                    help="exit (status 1) if no publisher appears within S seconds (default: wait)")
    ap.add_argument("--idle", type=float, default=0.0, metavar="S",
                    help="exit after S seconds without a sample, once one came (default: never)")
    ap.add_argument("--lockstep", action="store_true",
                    help="once subscribed, also read /clock: a lockstep plant that waits for its clock readers "
                         "(plant.lockstep.min_clock_subscribers) then starts only when this echo sees step 0")
    ap.add_argument("--best-effort", action="store_true", help="subscribe BEST_EFFORT whatever the publishers offer")
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None, help="default: rclpy if importable")
    a = ap.parse_args(argv)
    topic = a.topic if a.topic.startswith("/") else "/" + a.topic
    limit = 1 if a.once else a.count
    g = open_graph(a.backend)
    printed = 0
    try:
        types, eps = wait_for_publishers(g, topic, a.timeout, "omni-echo")
        if types is None:
            print(f"omni-echo: no publisher of {topic} within {a.timeout} s", file=sys.stderr)
            return 1
        if len(types) > 1:
            raise SystemExit(f"omni-echo: {topic} has publishers of several types ({', '.join(types)})")
        type_name = types[0]
        if not g.can_decode(type_name):
            print(f"omni-echo: cannot decode {topic}: its type {type_name} is not one this tool knows", file=sys.stderr)
            return 1
        reliable, transient = echo_qos(eps, topic)
        stream = g.subscribe(topic, type_name, reliable and not a.best_effort, transient)
        clock = None
        if a.lockstep:
            deadline = time.monotonic() + 10
            while stream.matched_publishers() == 0 and time.monotonic() < deadline:
                time.sleep(0.01)
            clock = g.subscribe("/clock", "rosgraph_msgs/msg/Clock")
        last = time.monotonic()
        out = sys.stdout
        while not limit or printed < limit:
            if clock is not None:
                clock.take()
            if not stream.wait(0.1):
                if a.idle and printed and time.monotonic() - last > a.idle:
                    break
                continue
            last = time.monotonic()
            for sample, _stamp in stream.take():
                out.write(to_json(sample) + "\n" if a.json else to_yaml(sample) + "\n---\n")
                printed += 1
                if limit and printed >= limit:
                    break
            out.flush()  # stream, never buffer: a pipe sees each sample as it arrives
    except KeyboardInterrupt:
        pass
    except BrokenPipeError:
        return 0
    finally:
        g.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
