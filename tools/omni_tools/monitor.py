"""omni-monitor: the paper's Fig. 5 panels from the live topics of one or more robots.

Panels: x-y path vs reference, tracking error q - q_d, control signals (wheel
torques), uncertainty estimates d_hat of the RBF network. Without --save it
redraws a window while the graph runs; with --save FILE.png it collects until
the graph is idle and writes the figure (headless).
"""
import argparse
import sys
import time

from omni_tools.backend import attach, open_backend

TOPICS = ("reference", "state_estimate", "controller_status", "wheel_command")


def draw(fig, axes, series):
    for ax in axes.flat:
        ax.clear()
    (ax_xy, ax_err), (ax_u, ax_d) = axes
    for ns, d in series.items():
        ref, est, st, cmd = (d[f"{ns}/{t}"] for t in TOPICS)
        ax_xy.plot([m["q"][0] for m in ref], [m["q"][1] for m in ref], "--", label=f"{ns} reference")
        ax_xy.plot([m["q"][0] for m in est], [m["q"][1] for m in est], label=f"{ns} robot")
        t = [m["t"] for m in st]
        for i, name in enumerate(("x", "y", "phi")):
            ax_err.plot(t, [m["q_err"][i] for m in st], label=f"{ns} e_{name}")
            ax_d.plot(t, [m["d_hat"][i] for m in st], label=f"{ns} d_hat_{name}")
        tc = [m["stamp"] for m in cmd]
        for i in range(3):
            ax_u.plot(tc, [m["torque"][i] for m in cmd], label=f"{ns} tau_{i + 1}")
    ax_xy.set(title="path (x-y)", xlabel="x [m]", ylabel="y [m]")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_err.set(title="tracking error q - q_d", xlabel="t [s]", ylabel="m, rad")
    ax_u.set(title="control signals (wheel torques)", xlabel="t [s]", ylabel="N m")
    ax_d.set(title="uncertainty estimates d_hat (RBF)", xlabel="t [s]", ylabel="N, N m")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7)
    fig.tight_layout()


def main(argv=None):
    ap = argparse.ArgumentParser(prog="omni-monitor", description=__doc__)
    ap.add_argument("--ns", action="append", help="robot namespace (repeat for several); default /omni")
    ap.add_argument("--save", metavar="FILE.png", help="collect until idle, write the figure, exit")
    ap.add_argument("--idle", type=float, default=2.0)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--backend", choices=["rclpy", "native"], default=None)
    a = ap.parse_args(argv)
    namespaces = a.ns or ["/omni"]
    import matplotlib
    if a.save:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    be = open_backend(a.backend)
    try:
        subs = attach(be, [f"{ns}/{t}" for ns in namespaces for t in TOPICS])
        data = {s.topic: [] for s in subs}
        fig, axes = plt.subplots(2, 2, figsize=(12, 9), dpi=100)
        start = last = time.monotonic()
        got, last_draw = False, 0.0
        while time.monotonic() - start < a.timeout:
            n = 0
            for s in subs:
                new = s.take()
                data[s.topic].extend(new)
                n += len(new)
            now = time.monotonic()
            if n:
                got, last = True, now
            elif got and now - last > a.idle:
                break
            if not a.save and now - last_draw > 0.5:
                draw(fig, axes, {ns: data for ns in namespaces})
                plt.pause(0.01)
                last_draw = now
            be.spin_once(0.002)
    finally:
        be.close()
    draw(fig, axes, {ns: data for ns in namespaces})
    if a.save:
        fig.savefig(a.save)
        print(f"omni-monitor: {len(fig.axes)} panels -> {a.save}", file=sys.stderr)
        return 0 if got else 1
    plt.show()
    return 0


if __name__ == "__main__":
    sys.exit(main())
