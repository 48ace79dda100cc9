#!/usr/bin/python3
"""The Markdown tables of docs/study.md, from a study's output directory (run with /usr/bin/python3).

  study_tables.py OUT_DIR [--study NAME]

OUT_DIR is what `omni study FILE --out OUT_DIR` wrote (only OUT_DIR/study.csv is read). The study's
name (which tables to print) is taken from OUT_DIR/summary.md's title, else from the directory's
name, unless --study is given. Prints each table with the one-line caption above it, blocks separated
by a blank line, exactly as they appear in docs/study.md (the test `study.doc_tables` checks that).

Every number is rounded the same way: 3 significant digits (fmt() below). `tv` is the
torque_variation column (mean |tau_k - tau_k-1| per step summed over the wheels): about 1e-3 in a
smooth run, above 1 in a chattering one.
"""
import argparse
import csv
import os
import sys
from collections import OrderedDict

COORDS = ("x", "y", "phi")


def fmt(v):
    """3 significant digits; integers from 1000 up; exponents without leading zeros."""
    v = float(v)
    if v == 0.0:
        return "0"
    if abs(v) >= 1000.0:
        return f"{v:.0f}"
    s = f"{v:#.3g}"
    if "e" in s:
        mant, exp = s.split("e")
        return f"{mant.rstrip('.')}e{int(exp)}"
    return s.rstrip(".")


def pct(v):
    return f"{v:.1f} %"


class Study:
    def __init__(self, path):
        with open(path, newline="") as f:
            self.rows = list(csv.DictReader(f))
        if not self.rows:
            raise SystemExit(f"study_tables.py: {path}: no runs")

    def values(self, axis):
        out = OrderedDict()
        for r in self.rows:
            out[r[axis]] = True
        return list(out)

    def select(self, **where):
        return [r for r in self.rows if all(r[k] == v for k, v in where.items())]

    def one(self, **where):
        rows = self.select(**where)
        if len(rows) != 1:
            raise SystemExit(f"study_tables.py: {where}: {len(rows)} runs, expected 1")
        return rows[0]

    def mean(self, metric, **where):
        rows = self.select(**where)
        if not rows:
            raise SystemExit(f"study_tables.py: {where}: no runs")
        return sum(float(r[metric]) for r in rows) / len(rows)


def table(caption, header, body):
    lines = [caption, "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)


def rms3(r):
    return " / ".join(fmt(r[f"rms_{c}"]) for c in COORDS)


def rms_tv(r, coord="x"):
    return f"{fmt(r['rms_' + coord])} / {fmt(r['torque_variation'])}"


# ---------------------------------------------------------------------------- paper_matrix
def paper_matrix(s):
    ctrl = s.values("controller")
    out = []
    out.append(table(
        "RMS error x / y / phi (m, m, rad), condition nominal, seed s1:",
        ["trajectory"] + ctrl,
        [[t] + [rms3(s.one(controller=c, trajectory=t, condition="nominal", seed="s1")) for c in ctrl]
         for t in s.values("trajectory")]))
    out.append(table(
        "Mean `sum_abs_x` over the 5 trajectories and 3 seeds, by condition:",
        ["condition"] + ctrl,
        [[k] + [fmt(s.mean("sum_abs_x", controller=c, condition=k)) for c in ctrl] for k in s.values("condition")]))
    # Paper's circle: how much of computed torque's error the intelligent controller removes.
    body = []
    for k in s.values("condition"):
        row = [k]
        for c in COORDS:
            conv = s.mean(f"sum_abs_{c}", controller="conventional", trajectory="circle", condition=k)
            intel = s.mean(f"sum_abs_{c}", controller="intelligent", trajectory="circle", condition=k)
            row.append(pct(100.0 * (1.0 - intel / conv)) if conv > 0 else "-")
        row.append(fmt(s.mean("torque_variation", controller="intelligent", trajectory="circle", condition=k)))
        body.append(row)
    out.append(table(
        "Paper's circle: error removed by the intelligent controller, 1 - sum_abs(intelligent) / "
        "sum_abs(conventional), means over the 3 seeds; tv of the intelligent controller:",
        ["condition", "x", "y", "phi", "tv intelligent"], body))
    return out


# ---------------------------------------------------------------------------- control_rates
def control_rates(s):
    out = []
    starts = s.values("start")
    header = ["rate", "eta"]
    for st in starts:
        header += [f"{st} rms x / y / phi", f"{st} tv"]
    body = []
    for rate in s.values("rate"):
        for eta in s.values("eta"):
            row = [rate, eta]
            for st in starts:
                r = s.one(controller="intelligent", rate=rate, start=st, eta=eta)
                row += [rms3(r), fmt(r["torque_variation"])]
            body.append(row)
    out.append(table("Intelligent controller: RMS error x / y / phi and tv, by control rate and eta:", header, body))
    ctrl = s.values("controller")
    out.append(table(
        "RMS x error / tv of every controller by control rate (start on_reference, paper's eta):",
        ["rate"] + ctrl,
        [[rate] + [rms_tv(s.one(controller=c, rate=rate, start="on_reference", eta="paper")) for c in ctrl]
         for rate in s.values("rate")]))
    return out


# ---------------------------------------------------------------------------- long_friction
def long_friction(s):
    out = []
    fr = s.values("friction")
    for obs in s.values("observer"):
        out.append(table(
            f"RMS x error / tv over 270-300 s, observer {obs}:",
            ["controller"] + [f"friction {f}" for f in fr],
            [[c] + [rms_tv(s.one(controller=c, friction=f, observer=obs)) for f in fr]
             for c in s.values("controller")]))
    return out


# ---------------------------------------------------------------------------- gain_sweep
def gain_sweep(s):
    out = []
    neurons = s.values("neurons")
    for fr in s.values("friction"):
        out.append(table(
            f"RMS x error / tv, friction {fr}, paper's gamma, mu = 10, by eta and neurons:",
            ["eta"] + neurons,
            [[e] + [rms_tv(s.one(eta=e, neurons=n, weight_bound="mu_10", gamma="gamma_paper", friction=fr))
                    for n in neurons] for e in s.values("eta")]))
    fr = s.values("friction")
    out.append(table(
        "RMS phi error / max |d_hat_phi| (paper's eta, neurons and gamma), by weight bound:",
        ["weight bound"] + [f"friction {f}" for f in fr],
        [[w] + [f"{fmt(r['rms_phi'])} / {fmt(r['max_abs_d_hat_phi'])}"
                for r in (s.one(eta="eta_paper", neurons="paper_7", weight_bound=w, gamma="gamma_paper", friction=f)
                          for f in fr)]
         for w in s.values("weight_bound")]))
    out.append(table(
        "RMS x error / tv (paper's eta and neurons, mu = 10), by gamma:",
        ["gamma"] + [f"friction {f}" for f in fr],
        [[g] + [rms_tv(s.one(eta="eta_paper", neurons="paper_7", weight_bound="mu_10", gamma=g, friction=f))
                for f in fr] for g in s.values("gamma")]))
    # Does the bound mu = 10 ever act? Each mu_10 run against its twin without projection.
    groups = {"smooth (tv <= 0.1)": [0, 0, 0.0, 0.0], "chattering (tv > 0.1)": [0, 0, 0.0, 0.0]}
    for r in s.select(weight_bound="mu_10"):
        twin = s.one(eta=r["eta"], neurons=r["neurons"], weight_bound="no_projection", gamma=r["gamma"],
                     friction=r["friction"])
        g = groups["chattering (tv > 0.1)" if float(r["torque_variation"]) > 0.1 else "smooth (tv <= 0.1)"]
        g[0] += 1
        g[1] += all(r[f"sum_abs_{c}"] == twin[f"sum_abs_{c}"] for c in COORDS)
        g[2] = max(g[2], *(float(r[f"max_abs_d_hat_{c}"]) for c in COORDS))
        g[3] = max(g[3], *(float(twin[f"max_abs_d_hat_{c}"]) for c in COORDS))
    out.append(table(
        "mu = 10 against no projection, over all 120 pairs of the sweep (grouped by the mu = 10 run's tv):",
        ["runs", "pairs", "identical sum_abs", "largest max abs d_hat, mu = 10", "same, no projection"],
        [[k, str(v[0]), str(v[1]), fmt(v[2]), fmt(v[3])] for k, v in groups.items()]))
    return out


# ---------------------------------------------------------------------------- rounding
def rounding(s):
    """Each perturbed run against its unperturbed twin (perturbation = none)."""
    out = []
    perts = [p for p in s.values("perturbation") if p != "none"]
    keys = [a for a in s.rows[0] if a in ("controller", "trajectory", "condition")]
    groups = OrderedDict()
    for r in s.select(perturbation="none"):
        key = tuple(r[k] for k in keys)
        groups[key] = r
    smooth, chatter = [], []
    for key, base in groups.items():
        b = float(base["sum_abs_x"])
        rel = []
        for p in perts:
            r = s.one(perturbation=p, **dict(zip(keys, key)))
            rel.append(abs(float(r["sum_abs_x"]) - b) / b if b > 0 else 0.0)
        (chatter if float(base["torque_variation"]) > 0.1 else smooth).append((key, base, rel))

    def spread(entries):
        rel = sorted(x for _, _, rs in entries for x in rs)
        if not rel:
            return ["0", "-", "-", "-"]
        med = rel[len(rel) // 2]
        moved = sum(1 for x in rel if x > 1e-6)
        return [str(len(entries)), fmt(med), fmt(rel[-1]), f"{moved} of {len(rel)}"]

    out.append(table(
        "Relative change of `sum_abs_x` between each perturbed run and the same run unperturbed "
        "(|perturbed - unperturbed| / unperturbed), runs grouped by the unperturbed run's tv:",
        ["runs", "count", "median change", "largest change", "changed by more than 1e-6"],
        [["smooth (tv <= 0.1)"] + spread(smooth), ["chattering (tv > 0.1)"] + spread(chatter)]))
    body = []
    for key, base, rel in chatter:
        vals = [float(base["sum_abs_x"])] + [float(s.one(perturbation=p, **dict(zip(keys, key)))["sum_abs_x"])
                                             for p in perts]
        tvs = [float(base["torque_variation"])] + [
            float(s.one(perturbation=p, **dict(zip(keys, key)))["torque_variation"]) for p in perts]
        body.append(list(key) + [f"{fmt(min(tvs))} .. {fmt(max(tvs))}", fmt(vals[0]),
                                 f"{fmt(min(vals))} .. {fmt(max(vals))}"])
    out.append(table(
        f"Chattering runs: tv and `sum_abs_x`, their ranges over the unperturbed run and the "
        f"{len(perts)} perturbed ones:",
        keys + ["tv range", "sum_abs_x unperturbed", "sum_abs_x range"], body))
    # What that does to a matrix cell: the mean over the trajectories, per condition.
    body = []
    for k in s.values("condition"):
        means = [s.mean("sum_abs_x", condition=k, perturbation=p) for p in ["none"] + perts]
        body.append([k, fmt(means[0]), f"{fmt(min(means))} .. {fmt(max(means))}"])
    out.append(table(
        "Mean `sum_abs_x` over the 5 trajectories (a cell of the matrix's condition table), unperturbed "
        "and its range over the 5 versions:",
        ["condition", "unperturbed", "range"], body))
    return out


# ---------------------------------------------------------------------------- thousand
def thousand(s):
    ctrl = s.values("controller")
    body = []
    for c in ctrl:
        w = sorted(float(r["wall_time"]) for r in s.select(controller=c))
        body.append([c, str(len(w)), fmt(1e3 * sum(w) / len(w)), fmt(1e3 * w[len(w) // 2]), fmt(1e3 * w[-1])])
    allw = sorted(float(r["wall_time"]) for r in s.rows)
    body.append(["all", str(len(allw)), fmt(1e3 * sum(allw) / len(allw)), fmt(1e3 * allw[len(allw) // 2]),
                 fmt(1e3 * allw[-1])])
    return [table("Wall time of one 60 s run (ms; this machine, varies from run to run):",
                  ["controller", "runs", "mean", "median", "max"], body)]


# ---------------------------------------------------------------------------- mechanism
def mechanism(s):
    cases, nets = s.values("case"), s.values("network")
    out = [table("tv by case and network change (the paper's law unless `robust`):",
                 ["case"] + nets, [[c] + [fmt(s.one(case=c, network=n)["torque_variation"]) for n in nets]
                                   for c in cases])]
    body = []
    for c in cases:
        row = [c]
        for n in ("paper", "gamma_2x", "gamma_4x", "robust"):
            r = s.one(case=c, network=n)
            row.append(f"{fmt(max(float(r['median_abs_s_x']), float(r['median_abs_s_y'])))} / "
                       f"{fmt(max(float(r['weight_at_bound_x']), float(r['weight_at_bound_y'])))}")
        body.append(row)
    out.append(table("Median |s| / fraction of the window with ||w|| = mu (the larger of x and y), by case:",
                     ["case", "paper", "gamma_2x", "gamma_4x", "robust"], body))
    body = []
    for c in cases:
        row = [c]
        for n in ("paper", "mu_30", "mu_100"):
            r = s.one(case=c, network=n)
            row.append(f"{fmt(r['torque_variation'])} / {fmt(max(float(r[f'torque_peak_{i}']) for i in (1, 2, 3)))}")
        body.append(row)
    out.append(table("tv / peak wheel torque (N m) by weight bound mu (paper's law; torque_limit 10 N m):",
                     ["case", "mu = 10 (paper)", "mu = 30", "mu = 100"], body))
    return out


STUDIES = {"mechanism": mechanism, "paper_matrix": paper_matrix, "control_rates": control_rates, "long_friction": long_friction,
           "gain_sweep": gain_sweep, "rounding": rounding, "thousand": thousand}


def study_name(out_dir):
    summary = os.path.join(out_dir, "summary.md")
    if os.path.exists(summary):
        with open(summary) as f:
            first = f.readline().strip()
        if first.startswith("# Study "):
            return first[len("# Study "):]
    return os.path.basename(os.path.normpath(out_dir))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_dir")
    ap.add_argument("--study", help="one of " + ", ".join(STUDIES))
    a = ap.parse_args()
    name = a.study or study_name(a.out_dir)
    if name not in STUDIES:
        print(f"study_tables.py: no tables for study '{name}' (known: {', '.join(STUDIES)}); use --study",
              file=sys.stderr)
        return 2
    path = os.path.join(a.out_dir, "study.csv")
    if not os.path.exists(path):
        print(f"study_tables.py: {path}: not found (run `omni study` first)", file=sys.stderr)
        return 2
    print("\n\n".join(STUDIES[name](Study(path))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
