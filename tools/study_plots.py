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
    fig, axes = plt.subplots(1, 3, figsize=(4 + 1.2 * len(vb) * 3, 1.5 + 0.45 * len(va)), squeeze=False)
    for k, c in enumerate(COORDS):
        m = np.full((len(va), len(vb)), np.nan)
        for i, x in enumerate(va):
            for j, y in enumerate(vb):
                vals = [float(r[f"{metric}_{c}"]) for r in rows if r[a] == x and r[b] == y]
                if vals:
                    m[i, j] = math.log10(max(np.mean(vals), 1e-12))
        ax = axes[0][k]
        im = ax.imshow(m, aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(vb)), vb, rotation=45, ha="right", fontsize=7)
        ax.set_yticks(range(len(va)), va, fontsize=7)
        ax.set_title(f"log10 mean {metric}_{c}", fontsize=8)
        for i in range(len(va)):
            for j in range(len(vb)):
                if not np.isnan(m[i, j]):
                    ax.text(j, i, f"{m[i, j]:.1f}", ha="center", va="center", fontsize=6, color="w")
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    plt.close(fig)


def boxplot(rows, a, metric, path):
    va = ordered_unique(r[a] for r in rows)
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2), squeeze=False)
    for k, c in enumerate(COORDS):
        data = [[max(float(r[f"{metric}_{c}"]), 1e-12) for r in rows if r[a] == x] for x in va]
        ax = axes[0][k]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(va) + 1), va, rotation=30, ha="right", fontsize=7)
        ax.set_yscale("log")
        ax.set_title(f"{metric}_{c} by {a}", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=70)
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
