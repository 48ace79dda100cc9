#!/usr/bin/python3
"""Draws the paper's Fig. 5 / Fig. 7 panels for `omni report --out DIR`.

Reads two 34-column logs (the layout of components/scenario/include/omni/scenario/log_format.hpp; the
C++ command writes them, decoded from recordings if needed) and writes into DIR:

  fig5a_trajectory.png      x-y path of both controllers with the reference
  fig5b_tracking_error.png  q - q_d (x, y, phi) over time, both controllers
  fig5c_control.png         wheel torques tau_1..3 over time, both controllers
  fig5d_d_hat.png           RBF uncertainty estimates d_hat (x, y, phi) over time
  fig5.png                  the four panels in one 2x2 figure
  figures.json              what was drawn: file, pixel size, axes count and line
                            count of every figure (tests check this, not pixels)

Run with the system interpreter (/usr/bin/python3: python3-numpy, python3-matplotlib).
Exit status 3 with a clear message if matplotlib or numpy is missing, 2 for bad input.
"""
import argparse
import json
import os
import sys

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover - depends on the machine
    sys.stderr.write(
        "omni_report_plots.py: %s; install python3-matplotlib and python3-numpy "
        "(apt-get install python3-matplotlib) for %s\n" % (e, sys.executable))
    sys.exit(3)

# Column offsets (0-based) of log_format.hpp.
T, Q, Q_D, ERR, TORQUE, D_HAT = 0, 1, 7, 16, 25, 31
COORDS = ("x", "y", "phi")
UNITS = {"x": "m", "y": "m", "phi": "rad"}
DPI = 100
PANEL_SIZE = (6.4, 4.8)   # inches -> 640 x 480 px
FIG_SIZE = (12.8, 9.6)    # inches -> 1280 x 960 px
STYLE = {"conventional": dict(color="tab:red"), "intelligent": dict(color="tab:blue")}
COORD_STYLE = {"x": "-", "y": "--", "phi": ":"}


def load(path):
    try:
        rows = np.loadtxt(path, ndmin=2)
    except (OSError, ValueError) as e:
        sys.stderr.write("omni_report_plots.py: %s: %s\n" % (path, e))
        sys.exit(2)
    if rows.shape[1] != 34 or rows.shape[0] == 0:
        sys.stderr.write("omni_report_plots.py: %s: expected rows of 34 columns, got %s\n" % (path, rows.shape))
        sys.exit(2)
    return rows


def trajectory(ax, logs):
    first = next(iter(logs.values()))
    ax.plot(first[:, Q_D], first[:, Q_D + 1], color="black", lw=1.0, ls="--", label="reference")
    for name, rows in logs.items():
        ax.plot(rows[:, Q], rows[:, Q + 1], lw=1.2, label=name, **STYLE[name])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("(a) trajectory")


def per_coordinate(ax, logs, offset, ylabel, title, labels):
    for name, rows in logs.items():
        for i, c in enumerate(COORDS):
            ax.plot(rows[:, T], rows[:, offset + i], lw=1.0, ls=COORD_STYLE[c],
                    label="%s %s" % (name, labels[i]), **STYLE[name])
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)


PANELS = [
    ("fig5a_trajectory.png", lambda ax, logs: trajectory(ax, logs)),
    ("fig5b_tracking_error.png",
     lambda ax, logs: per_coordinate(ax, logs, ERR, "q - q_d (m, m, rad)", "(b) tracking error",
                                     ["e_x", "e_y", "e_phi"])),
    ("fig5c_control.png",
     lambda ax, logs: per_coordinate(ax, logs, TORQUE, "wheel torque", "(c) control signals",
                                     ["tau_1", "tau_2", "tau_3"])),
    ("fig5d_d_hat.png",
     lambda ax, logs: per_coordinate(ax, logs, D_HAT, "d_hat (N, N, N m)", "(d) uncertainty estimates",
                                     ["d_hat_x", "d_hat_y", "d_hat_phi"])),
]


def describe(fig, path):
    w, h = fig.canvas.get_width_height()
    return {"file": os.path.basename(path), "width": w, "height": h, "axes": len(fig.axes),
            "lines": [len(ax.get_lines()) for ax in fig.axes]}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--conventional", required=True, help="34-column log of the conventional controller")
    p.add_argument("--intelligent", required=True, help="34-column log of the intelligent controller")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--title", default="", help="suptitle of fig5.png")
    a = p.parse_args()
    if not os.path.isdir(a.out):
        sys.stderr.write("omni_report_plots.py: --out %s is not a directory\n" % a.out)
        return 2
    logs = {"conventional": load(a.conventional), "intelligent": load(a.intelligent)}
    figures = []
    for file, draw in PANELS:
        fig, ax = plt.subplots(figsize=PANEL_SIZE, dpi=DPI)
        draw(ax, logs)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        path = os.path.join(a.out, file)
        fig.savefig(path, dpi=DPI)
        figures.append(describe(fig, path))
        plt.close(fig)
    fig, axes = plt.subplots(2, 2, figsize=FIG_SIZE, dpi=DPI)
    for ax, (_, draw) in zip(axes.flat, PANELS):
        draw(ax, logs)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    path = os.path.join(a.out, "fig5.png")
    fig.savefig(path, dpi=DPI)
    figures.append(describe(fig, path))
    plt.close(fig)
    with open(os.path.join(a.out, "figures.json"), "w") as f:
        json.dump({"figures": figures}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
