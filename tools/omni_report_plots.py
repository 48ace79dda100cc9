#!/usr/bin/python3
"""Draws the paper's Fig. 5 / Fig. 7 panels for `omni report --out DIR`.

Reads two 34-column logs (the layout of components/scenario/include/omni/scenario/log_format.hpp; the
C++ command writes them, decoded from recordings if needed) and writes into DIR:

  fig5a_trajectory.png      x-y path of both controllers (m), the reference drawn on top
  fig5b_tracking_error.png  q - q_d over time: x and y (mm) beside phi (rad), and below them
                            |e_xy| (m) and |e_phi| (rad) on log scales, both controllers
  fig5c_control.png         wheel torques tau_1..3 (N m) over time, both controllers
  fig5d_d_hat.png           RBF uncertainty estimates d_hat of Eq. 17: x and y (m/s^2) above
                            phi (rad/s^2); computed torque's are zero
  fig5.png                  the four panels in one 2x2 figure

With --figure 7 (the robot experiment, omni report on the authors' robot logs) the files
are fig7a..d_*.png and fig7.png, titled Fig. 7.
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
DPI = 100
PANEL_SIZE = (6.4, 4.8)   # inches -> 640 x 480 px
FIG_SIZE = (12.8, 9.6)    # inches -> 1280 x 960 px
# Read at the paper's column width (a 6.4 in panel printed about 3.5 in wide): fonts that
# stay at 6-8 pt there.
plt.rcParams.update({"font.size": 12, "axes.titlesize": 13, "axes.labelsize": 12, "legend.fontsize": 11,
                     "xtick.labelsize": 11, "ytick.labelsize": 11, "lines.linewidth": 1.6})
STYLE = {"conventional": dict(color="tab:red", label="computed torque"),
         "intelligent": dict(color="tab:blue", label="intelligent")}
REFERENCE = dict(color="black", ls=(0, (3, 3)), lw=1.2, zorder=5, label="reference")  # drawn last, on top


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


def finish(ax, title=None):
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title, loc="left")


def headroom(ax, frac=0.35):
    """Room above the data for a legend along the top."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + frac * (hi - lo))


def style_legend(ax, entries, ncol=3):
    """A legend of line styles (gray) along the top: colour means the controller everywhere."""
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color="0.35", ls=ls, lw=1.6, label=label) for label, ls in entries]
    ax.legend(handles=handles, loc="upper center", ncol=ncol, fontsize=10, framealpha=0.85,
              handlelength=2.2, columnspacing=1.0)


def trajectory(cell, fig, logs, prefix):
    ax = fig.add_subplot(cell)
    for name, rows in logs.items():
        ax.plot(rows[:, Q], rows[:, Q + 1], **STYLE[name])
    first = next(iter(logs.values()))
    ax.plot(first[:, Q_D], first[:, Q_D + 1], **REFERENCE)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="center", framealpha=0.85)
    finish(ax, prefix + "(a) trajectory")


def positive(v):
    """Exact zeros (a run that starts on the reference) left out of a log scale."""
    return np.where(v > 0, v, np.nan)


def tracking_error(cell, fig, logs, prefix):
    """x and y in mm beside phi in rad, and below them |error| on log scales, where the two
    controllers differ by orders of magnitude."""
    g = cell.subgridspec(2, 2)
    ax_xy, ax_phi = fig.add_subplot(g[0, 0]), fig.add_subplot(g[0, 1])
    ax_lxy, ax_lphi = fig.add_subplot(g[1, 0]), fig.add_subplot(g[1, 1])
    for name, rows in logs.items():
        t, e = rows[:, T], rows[:, ERR:ERR + 3]
        st = STYLE[name]
        ax_xy.plot(t, 1e3 * e[:, 0], color=st["color"], ls="-")
        ax_xy.plot(t, 1e3 * e[:, 1], color=st["color"], ls="--")
        ax_phi.plot(t, e[:, 2], **st)
        ax_lxy.semilogy(t, positive(np.hypot(e[:, 0], e[:, 1])), **st)
        ax_lphi.semilogy(t, positive(np.abs(e[:, 2])), **st)
    ax_xy.set_ylabel("e_x, e_y (mm)")
    ax_phi.set_ylabel("e_phi (rad)")
    ax_lxy.set_ylabel("|e_xy| (m)")
    ax_lphi.set_ylabel("|e_phi| (rad)")
    for ax in (ax_lxy, ax_lphi):
        ax.set_xlabel("t (s)")
    headroom(ax_xy, 0.45)
    style_legend(ax_xy, [("x", "-"), ("y", "--")], ncol=2)
    headroom(ax_phi, 0.45)
    ax_phi.legend(loc="upper center", fontsize=10, framealpha=0.85, ncol=1)
    finish(ax_xy, prefix + "(b) tracking error")
    finish(ax_phi)
    finish(ax_lxy, "log |error|")
    finish(ax_lphi)


def control(cell, fig, logs, prefix):
    ax = fig.add_subplot(cell)
    wheel_style = ("-", "--", ":")
    for name, rows in logs.items():
        for i in range(3):
            ax.plot(rows[:, T], rows[:, TORQUE + i], color=STYLE[name]["color"], ls=wheel_style[i])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("wheel torque tau (N m)")
    headroom(ax, 0.6)
    from matplotlib.lines import Line2D
    wheels = [Line2D([], [], color="0.35", ls=wheel_style[i], label="wheel %d" % (i + 1)) for i in range(3)]
    ax.add_artist(ax.legend(handles=wheels, loc="upper left", ncol=3, fontsize=10, framealpha=0.85,
                            handlelength=2.2, columnspacing=1.0))
    colours = [Line2D([], [], color=STYLE[n]["color"], label=STYLE[n]["label"]) for n in logs]
    ax.legend(handles=colours, loc="upper right", fontsize=10, framealpha=0.85)
    finish(ax, prefix + "(c) control signals")


def d_hat(cell, fig, logs, prefix):
    """The uncertainty estimates of Eq. 17, accelerations: x and y in m/s^2 above phi in
    rad/s^2. Computed torque has none: its d_hat columns are zero."""
    g = cell.subgridspec(2, 1)
    ax_xy, ax_phi = fig.add_subplot(g[0, 0]), fig.add_subplot(g[1, 0], sharex=None)
    for name, rows in logs.items():
        t, color = rows[:, T], STYLE[name]["color"]
        ax_xy.plot(t, rows[:, D_HAT], color=color, ls="-")
        ax_xy.plot(t, rows[:, D_HAT + 1], color=color, ls="--")
        ax_phi.plot(t, rows[:, D_HAT + 2], **STYLE[name])
    ax_xy.set_ylabel("x, y (m/s^2)")
    ax_phi.set_ylabel("phi (rad/s^2)")
    ax_phi.set_xlabel("t (s)")
    headroom(ax_xy, 0.45)
    style_legend(ax_xy, [("d_hat_x", "-"), ("d_hat_y", "--")], ncol=2)
    headroom(ax_phi, 0.45)
    ax_phi.legend(loc="upper center", ncol=2, fontsize=10, framealpha=0.85)
    finish(ax_xy, prefix + "(d) uncertainty estimates d_hat")
    finish(ax_phi)


PANELS = [("a_trajectory", trajectory), ("b_tracking_error", tracking_error), ("c_control", control),
          ("d_d_hat", d_hat)]


def describe(fig, path):
    w, h = fig.canvas.get_width_height()
    return {"file": os.path.basename(path), "width": w, "height": h, "axes": len(fig.axes),
            "lines": [len(ax.get_lines()) for ax in fig.axes]}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--conventional", required=True, help="34-column log of the conventional controller")
    p.add_argument("--intelligent", required=True, help="34-column log of the intelligent controller")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--figure", type=int, choices=(5, 7), default=5,
                   help="the paper's figure: 5 (numerical study) or 7 (robot experiment)")
    p.add_argument("--title", default="", help="suptitle of the 2x2 figure")
    a = p.parse_args()
    if not os.path.isdir(a.out):
        sys.stderr.write("omni_report_plots.py: --out %s is not a directory\n" % a.out)
        return 2
    logs = {"conventional": load(a.conventional), "intelligent": load(a.intelligent)}
    name = "fig%d" % a.figure
    prefix = "Fig. %d " % a.figure
    figures = []
    for suffix, draw in PANELS:
        fig = plt.figure(figsize=PANEL_SIZE, dpi=DPI, constrained_layout=True)
        draw(fig.add_gridspec(1, 1)[0, 0], fig, logs, prefix)
        path = os.path.join(a.out, name + suffix + ".png")
        fig.savefig(path, dpi=DPI)
        figures.append(describe(fig, path))
        plt.close(fig)
    fig = plt.figure(figsize=FIG_SIZE, dpi=DPI, constrained_layout=True)
    grid = fig.add_gridspec(2, 2)
    for cell, (_, draw) in zip([grid[0, 0], grid[0, 1], grid[1, 0], grid[1, 1]], PANELS):
        draw(cell, fig, logs, "")
    fig.suptitle(a.title or ("Fig. %d: %s" % (a.figure, "numerical results" if a.figure == 5 else
                                              "experimental results")))
    path = os.path.join(a.out, name + ".png")
    fig.savefig(path, dpi=DPI)
    figures.append(describe(fig, path))
    plt.close(fig)
    with open(os.path.join(a.out, "figures.json"), "w") as f:
        json.dump({"figures": figures}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
