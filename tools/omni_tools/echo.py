"""omni-echo TOPIC: print the samples of one omni topic (like `ros2 topic echo`)."""
import argparse
import json
import sys

from omni_tools.backend import attach, collect, open_backend


def main(argv=None):
    ap = argparse.ArgumentParser(prog="omni-echo", description=__doc__)
    ap.add_argument("topic", help="ROS name, e.g. /omni/controller_status")
    ap.add_argument("--count", type=int, default=0, help="stop after N samples (0: until the graph is idle)")
    ap.add_argument("--idle", type=float, default=2.0, help="stop after this many seconds without data")
    ap.add_argument("--timeout", type=float, default=60.0, help="stop after this many seconds in any case")
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None)
    a = ap.parse_args(argv)
    be = open_backend(a.backend)
    try:
        subs = attach(be, [a.topic])
        printed = 0
        until = (lambda d: len(d[a.topic]) >= a.count) if a.count else None
        data = collect(be, subs, a.idle, a.timeout, until)
        for sample in data[a.topic][: a.count or None]:
            print(json.dumps(sample))
            printed += 1
        print(f"omni-echo: {printed} samples on {a.topic}", file=sys.stderr)
        return 0 if printed else 1
    finally:
        be.close()


if __name__ == "__main__":
    sys.exit(main())
