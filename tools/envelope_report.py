#!/usr/bin/env python3
"""The robust variant's envelope (docs/study.md, section 6): runs the envelope studies and checks
the criteria of every cell against computed torque.

    /usr/bin/python3 tools/envelope_report.py [--omni build/bin/omni] [--out out/study] [--no-run]
                                              [--study FILE ...] [--expect-all-pass]

A cell is one combination of a study's axis values other than the controller. Computed torque
(`conventional`) is stable in a cell when its tv is below 0.1 and its max |e| on x and y below
0.5 m. In every such cell `intelligent_robust` must have
  - tv below 0.1 over the window and over the whole run (`torque_variation_run`),
  - at least 90 % lower sum |e| than computed torque on x, on y and on phi over the window
    (a coordinate on which computed torque's sum is below 1e-6, i.e. nothing to remove, passes
    when the robust variant's is below 1e-6 too),
  - a peak wheel torque (max over the wheels, over the window) at most 2x computed torque's.
It prints, per study, the runs, the wall time and runs per second of `omni study`, the cells
checked and passed, and every failing cell with the criteria it misses. Exit code 0 whether cells
fail or not (it reports; it does not judge), unless --expect-all-pass (then 1 if a cell fails
or none is checked); 2 on a missing or malformed study.csv. --study replaces the five envelope
studies by the given study files (each needs a `controller` axis with `conventional` and
`intelligent_robust`).
"""
import argparse
import csv
import os
import subprocess
import sys
import time

STUDIES = ["envelope_matrix", "envelope_rates", "envelope_long", "envelope_gains", "envelope_speed"]
COORDS = ["x", "y", "phi"]
TV_LIMIT = 0.1
MAX_ERROR = 0.5
REDUCTION = 0.90
FLOOR = 1e-6
PEAK_RATIO = 2.0


def peak(row):
    return max(float(row[f"torque_peak_{i}"]) for i in (1, 2, 3))


def check_cell(conv, robust):
    """Returns None if computed torque is not stable here, else the list of failed criteria."""
    if not (float(conv["torque_variation"]) < TV_LIMIT and
            max(float(conv["max_abs_x"]), float(conv["max_abs_y"])) < MAX_ERROR):
        return None
    failed = []
    tv, tv_run = float(robust["torque_variation"]), float(robust["torque_variation_run"])
    if not (tv < TV_LIMIT and tv_run < TV_LIMIT):
        failed.append(f"tv {tv:.3g} (window) / {tv_run:.3g} (run)")
    for c in COORDS:
        a, b = float(conv[f"sum_abs_{c}"]), float(robust[f"sum_abs_{c}"])
        if a < FLOOR:
            if b >= FLOOR:
                failed.append(f"{c}: {b:.3g} where computed torque has {a:.3g}")
        elif 1.0 - b / a < REDUCTION:
            failed.append(f"{c} removed {100.0 * (1.0 - b / a):.1f} %")
    ratio = peak(robust) / peak(conv)
    if ratio > PEAK_RATIO:
        failed.append(f"peak torque {ratio:.2f}x")
    return failed


def report(path, name):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        print(f"envelope_report: {path}: {e}", file=sys.stderr)
        sys.exit(2)
    if not rows or "controller" not in rows[0] or "torque_variation_run" not in rows[0]:
        print(f"envelope_report: {path}: not an envelope study.csv (no controller or torque_variation_run column)",
              file=sys.stderr)
        sys.exit(2)
    header = list(rows[0].keys())
    axes = header[header.index("run_id") + 1:header.index("from")]
    others = [a for a in axes if a != "controller"]
    key = lambda r: tuple(r[a] for a in others)
    conv = {key(r): r for r in rows if r["controller"] == "conventional"}
    checked, passed, unstable, failures = 0, 0, 0, []
    for r in rows:
        if r["controller"] != "intelligent_robust":
            continue
        c = conv.get(key(r))
        if c is None:
            print(f"envelope_report: {path}: no conventional run for {key(r)}", file=sys.stderr)
            sys.exit(2)
        failed = check_cell(c, r)
        if failed is None:
            unstable += 1
            continue
        checked += 1
        if failed:
            failures.append((" / ".join(f"{a}={v}" for a, v in zip(others, key(r))), failed))
        else:
            passed += 1
    return len(rows), checked, passed, unstable, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap.add_argument("--omni", default=os.path.join(root, "build", "bin", "omni"))
    ap.add_argument("--out", default=os.path.join("out", "study"))
    ap.add_argument("--no-run", action="store_true", help="report on the study.csv files already in --out")
    ap.add_argument("--study", action="append", help="a study file to run instead of the envelope studies")
    ap.add_argument("--expect-all-pass", action="store_true", help="exit 1 unless every checked cell passes")
    args = ap.parse_args()
    files = args.study or [os.path.join(root, "config", "studies", n + ".yaml") for n in STUDIES]
    names = [os.path.splitext(os.path.basename(f))[0] for f in files]
    walls = {}
    for name, study in zip(names, files):
        if args.no_run:
            continue
        start = time.monotonic()
        done = subprocess.run([args.omni, "study", study, "--no-plots", "--fresh", "--out", os.path.join(args.out, name)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            sys.stderr.write(done.stderr)
            sys.exit(done.returncode)
        walls[name] = time.monotonic() - start
    print("| study | runs | wall time (s) | runs/s | cells where computed torque is stable | robust variant passes | fails |")
    print("|---|---|---|---|---|---|---|")
    all_failures = []
    totals = [0, 0.0, 0, 0]
    for name in names:
        runs, checked, passed, unstable, failures = report(os.path.join(args.out, name, "study.csv"), name)
        wall = walls.get(name)
        rate = f"{runs / wall:.0f}" if wall else "-"
        print(f"| {name} | {runs} | {f'{wall:.2f}' if wall else '-'} | {rate} | {checked} | {passed} | {len(failures)} |")
        totals[0] += runs
        totals[1] += wall or 0.0
        totals[2] += checked
        totals[3] += passed
        all_failures += [(name, c, f) for c, f in failures]
    if walls:
        print(f"| all | {totals[0]} | {totals[1]:.2f} | {totals[0] / totals[1]:.0f} | {totals[2]} | {totals[3]} | "
              f"{len(all_failures)} |")
    print()
    if all_failures:
        print("Failing cells (study: cell: criteria missed):\n")
        for name, cell, failed in all_failures:
            print(f"- {name}: {cell}: {'; '.join(failed)}")
    else:
        print("No failing cell.")
    if args.expect_all_pass and (all_failures or totals[2] == 0):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
