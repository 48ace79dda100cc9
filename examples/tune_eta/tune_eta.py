#!/usr/bin/python3
"""Raise the controller's learning rate (rbf.eta, Eq. 23) during a realtime run and plot the
tracking error before and after.

Start a realtime graph first, e.g. the simulated Robotino at 5x wall speed:

    omni launch bringup/sim_realtime.yaml --arg time_scale=5 &
    examples/tune_eta/tune_eta.py --at 20 --out eta.png          # eta x 3 at t = 20 s

The script watches /omni/controller_status, calls set_parameters on /omni/controller when the
run's time passes --at seconds, and plots |q_err| (x, y, phi) against time with the change
marked. With rclpy installed (a ROS 2 machine) it uses plain rclpy service clients (see
omni_tools/params.py, RclpyNode), else the bundled native module; the calls are the same.
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
from omni_tools.backend import open_backend  # noqa: E402
from omni_tools.params import open_node  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--node", default="/omni/controller")
    ap.add_argument("--at", type=float, default=20.0, help="run time (s) at which eta changes")
    ap.add_argument("--eta", type=float, nargs=3, default=None, help="the new rbf.eta (default: 3 times the current)")
    ap.add_argument("--until", type=float, default=60.0, help="stop watching at this run time (s)")
    ap.add_argument("--out", default="eta.png")
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None)
    a = ap.parse_args()

    node = open_node(a.node, a.backend)
    before = node.get(["rbf.eta"])[0]
    if a.eta is None:
        a.eta = [3.0 * x for x in before]
    backend = open_backend(a.backend)
    status = backend.subscribe(a.node.rsplit("/", 1)[0] + "/controller_status")
    t, err, changed_at = [], [], None
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline:
        backend.spin_once(0.05)
        for s in status.take():
            t.append(s["t"])
            err.append([abs(e) for e in s["q_err"]])
        if t and changed_at is None and t[-1] >= a.at:
            ok, reason = node.set("rbf.eta", a.eta)
            if not ok:
                print(f"set_parameters refused: {reason}", file=sys.stderr)
                return 1
            changed_at = t[-1]
            print(f"rbf.eta {before} -> {a.eta} at t = {changed_at:.2f} s (takes effect at the next period)")
        if t and t[-1] >= a.until:
            break
    backend.close()
    node.close()
    if not t:
        print("no controller_status received: is a graph running?", file=sys.stderr)
        return 1

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4))
    for i, label in enumerate(["|e_x| (m)", "|e_y| (m)", "|e_phi| (rad)"]):
        ax.plot(t, [e[i] for e in err], label=label)
    if changed_at is not None:
        ax.axvline(changed_at, color="k", linestyle="--", label=f"rbf.eta -> {a.eta}")
        for name, sel in (("before", lambda x: x < changed_at), ("after", lambda x: x >= changed_at)):
            rows = [e for x, e in zip(t, err) if sel(x)]
            if rows:
                print(f"mean |e| {name}: " + ", ".join(f"{sum(r[i] for r in rows) / len(rows):.4g}" for i in range(3)))
    ax.set_xlabel("t (s)")
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
