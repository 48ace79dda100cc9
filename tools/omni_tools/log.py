"""omni-log: write the 34-column run log (the controller's layout) from the live topics.

Row k joins reference, state_estimate, controller_status and wheel_command of
step k (seq k): t | q | q_dot | q_d | q_d_dot | q_d_ddot | e | e_dot | s |
torque | rpm | d_hat, each number with 17 significant digits followed by a tab,
so `omni report` reads it like the controller's own log.
"""
import argparse
import os
import sys

from omni_tools.backend import attach, collect, open_backend


def rows_from(data, ns):
    by_seq = {}
    for key in ("reference", "state_estimate", "controller_status", "wheel_command"):
        for m in data[f"{ns}/{key}"]:
            by_seq.setdefault(m["seq"], {})[key] = m  # retransmissions carry the same values
    rows = []
    for k in sorted(by_seq):
        g = by_seq[k]
        if len(g) < 4:
            continue  # e.g. the final estimate after the last control step
        r, e, s, c = g["reference"], g["state_estimate"], g["controller_status"], g["wheel_command"]
        rows.append([s["t"], *e["q"], *e["q_dot"], *r["q"], *r["q_dot"], *r["q_ddot"], *s["q_err"],
                     *s["q_err_dot"], *s["s"], *c["torque"], *c["wheel_speed_rpm"], *s["d_hat"]])
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(prog="omni-log", description=__doc__)
    ap.add_argument("output", help="log file to write")
    ap.add_argument("--ns", default="/omni", help="robot namespace")
    ap.add_argument("--idle", type=float, default=2.0)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None)
    a = ap.parse_args(argv)
    be = open_backend(a.backend)
    try:
        topics = [f"{a.ns}/{t}" for t in ("reference", "state_estimate", "controller_status", "wheel_command")]
        data = collect(be, attach(be, topics), a.idle, a.timeout)
    finally:
        be.close()
    rows = rows_from(data, a.ns)
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        for row in rows:
            f.write("".join(f"{v:.17g}\t" for v in row) + "\n")
    os.replace(tmp, a.output)
    print(f"omni-log: {len(rows)} rows -> {a.output}", file=sys.stderr)
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
