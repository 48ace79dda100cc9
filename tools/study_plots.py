#!/usr/bin/python3
"""Plots of an `omni study` result (study.csv): run with /usr/bin/python3 (numpy, matplotlib).

  study_plots.py STUDY_CSV OUT_DIR --axes a,b,c [--metric sum_abs]

Writes into OUT_DIR:
  heatmap_<A>_<B>.png   mean log10 of the metric (x, y, phi panels), first axis against each other axis
  box_<A>.png           the metric's spread over all other axes, per value of the first axis
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COORDS = ("x", "y", "phi")
UNITS = {"x": "m", "y": "m", "phi": "rad"}
# What each metric of study.csv is, with its unit per coordinate.
METRICS = {
    "sum_abs": ("sum of |e_%s| over the window", lambda c: UNITS[c]),
    "rms": ("RMS of e_%s", lambda c: UNITS[c]),
    "max_abs": ("max |e_%s|", lambda c: UNITS[c]),
}
plt.rcParams.update({"font.size": 12, "axes.titlesize": 12, "axes.labelsize": 12, "xtick.labelsize": 11,
                     "ytick.labelsize": 11})


def metric_label(metric, c):
    if metric in METRICS:
        text, unit = METRICS[metric]
        return "%s (%s)" % (text % c, unit(c))
    return "%s_%s" % (metric, c)


def ordered_unique(values):
    seen, out = set(), []
    for v in values:
        if v not in seen:
            seen.add(v)
            out.append(v)
    return out


def heatmap(rows, a, b, metric, path):
    va = ordered_unique(r[a] for r in rows)
    vb = ordered_unique(r[b] for r in rows)
    fig, axes = plt.subplots(1, 3, figsize=(4 + 1.2 * len(vb) * 3, 2.5 + 0.5 * len(va)), squeeze=False,
                             constrained_layout=True)
    for k, c in enumerate(COORDS):
        m = np.full((len(va), len(vb)), np.nan)
        for i, x in enumerate(va):
            for j, y in enumerate(vb):
                vals = [float(r[f"{metric}_{c}"]) for r in rows if r[a] == x and r[b] == y]
                if vals:
                    m[i, j] = math.log10(max(np.mean(vals), 1e-12))
        ax = axes[0][k]
        im = ax.imshow(m, aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(vb)), vb, rotation=45, ha="right")
        ax.set_yticks(range(len(va)), va)
        ax.set_xlabel(b)
        if k == 0:
            ax.set_ylabel(a)
        ax.set_title("log10 of the mean\n" + metric_label(metric, c))
        for i in range(len(va)):
            for j in range(len(vb)):
                if not np.isnan(m[i, j]):
                    ax.text(j, i, f"{m[i, j]:.1f}", ha="center", va="center", fontsize=10, color="w")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def boxplot(rows, a, metric, path):
    va = ordered_unique(r[a] for r in rows)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6), squeeze=False, constrained_layout=True)
    for k, c in enumerate(COORDS):
        data = [[max(float(r[f"{metric}_{c}"]), 1e-12) for r in rows if r[a] == x] for x in va]
        ax = axes[0][k]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(va) + 1), va, rotation=30, ha="right")
        ax.set_yscale("log")
        ax.set_ylabel(metric_label(metric, c))
        ax.set_xlabel(a)
        ax.grid(True, axis="y", alpha=0.3)
        ax.set_title("e_%s by %s (%d runs each)" % (c, a, len(data[0]) if data else 0))
    fig.suptitle("%s over the other axes of the study, per %s (log scale)" % (metric, a))
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("out")
    ap.add_argument("--axes", required=True)
    ap.add_argument("--metric", default="sum_abs")
    args = ap.parse_args()
    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print("study_plots.py: no rows", file=sys.stderr)
        return 1
    axes = [a for a in args.axes.split(",") if a]
    os.makedirs(args.out, exist_ok=True)
    first = axes[0]
    boxplot(rows, first, args.metric, os.path.join(args.out, f"box_{first}.png"))
    for b in [x for x in axes[1:] if x != "seed"]:
        if len(ordered_unique(r[b] for r in rows)) > 1:
            heatmap(rows, first, b, args.metric, os.path.join(args.out, f"heatmap_{first}_{b}.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
