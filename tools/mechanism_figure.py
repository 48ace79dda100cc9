#!/usr/bin/env python3
"""Figure of docs/study.md section 6: |s|, ||w|| and the wheel torque through the onset of a
chattering run, the paper's law against intelligent_robust, on the faster circle
(trajectory.circle.radius 0.8 m, angular_rate pi/10 rad/s).

    /usr/bin/python3 tools/mechanism_figure.py [--omni build/bin/omni] [--out docs/study/chattering_onset.png]

It runs `omni simulate --internals` for both controllers into a temporary directory, plots
t = 10..26 s, and prints, for the paper's law, the first period from which s_y alternates in
sign for 10 periods in a row and, over the 2 s before it, the least-squares slope of the step
changes of d_hat_y against those of s_y (the sampled loop's gain; its flip limit is
dt (lambda + slope) = 2).
"""
import argparse
import csv
import os
import subprocess
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FAST = ["trajectory.circle.radius=0.8", "trajectory.circle.angular_rate=0.3141592653589793"]


def run(omni, root, controller, path):
    cmd = [omni, "simulate", "--scenario", os.path.join(root, "config", "paper_scenario.yaml"), "--controller",
           controller, "--internals", path, "--quiet"]
    for o in FAST:
        cmd += ["--set", o]
    subprocess.run(cmd, check=True)
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def onset(rows):
    for k in range(1, len(rows) - 10):
        if all(rows[k + j]["s_y"] * rows[k + j + 1]["s_y"] < 0 for j in range(10)):
            return k
    return None


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--omni", default=os.path.join(root, "build", "bin", "omni"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "study", "chattering_onset.png"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data = {c: run(args.omni, root, c, os.path.join(tmp, c + ".csv")) for c in ("intelligent", "intelligent_robust")}
    paper = data["intelligent"]
    k = onset(paper)
    if k is not None:
        dt = paper[1]["t"] - paper[0]["t"]
        window = paper[max(1, k - int(round(2.0 / dt))):k + 1]
        ds = [b["s_y"] - a["s_y"] for a, b in zip(window, window[1:])]
        dd = [b["d_hat_y"] - a["d_hat_y"] for a, b in zip(window, window[1:])]
        slope = sum(x * y for x, y in zip(ds, dd)) / sum(x * x for x in ds)  # least squares d_hat ~ slope s
        print(f"paper law: s_y alternates in sign every period from t = {paper[k]['t']:.1f} s "
              f"(|s_y| {abs(paper[k]['s_y']):.3g}, ||w_y|| {paper[k]['w_norm_y']:.3g}); over the 2 s before, "
              f"the step changes of d_hat_y against those of s_y have slope {slope:.3g} (least squares), "
              f"dt (lambda + slope) = {dt * (1.0 + slope):.3g}")
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    style = {"intelligent": ("tab:red", "paper's law (intelligent)"),
             "intelligent_robust": ("tab:blue", "intelligent_robust")}
    for name, rows in data.items():
        rows = [r for r in rows if 10.0 <= r["t"] <= 26.0]
        t = [r["t"] for r in rows]
        colour, label = style[name]
        axes[0].semilogy(t, [max(abs(r["s_x"]), abs(r["s_y"]), 1e-6) for r in rows], color=colour, label=label)
        axes[1].plot(t, [max(r["w_norm_x"], r["w_norm_y"]) for r in rows], color=colour, label=label)
        axes[2].plot(t, [r["torque_1"] for r in rows], color=colour, label=label, linewidth=0.9)
    axes[0].set_ylabel("max(|s_x|, |s_y|)")
    axes[1].set_ylabel("max(||w_x||, ||w_y||)")
    axes[1].axhline(10.0, color="grey", linestyle=":", linewidth=0.8)
    axes[1].text(10.1, 10.2, "mu = 10", color="grey", fontsize=8)
    axes[2].set_ylabel("torque, wheel 1 (N m)")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title("Faster circle (r 0.8 m, pi/10 rad/s), 10 Hz: onset of the chattering")
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
