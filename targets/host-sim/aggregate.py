#!/usr/bin/python3
"""compare.sh's tabulation: reads the per-seed CSVs (host-sim's --csv shape,
CMA-ES included) from RAW, writes RAW/<task>-<method>{,-metric}.dat for the
plots (trials q1 median q3 per update) and the Markdown table.

Thresholds are 90 % and 95 % of the fixed reference returns
(results/reference_returns.csv, made by reference_search.py), never of the
best method in the table. "Trials to threshold" is reported as first touch
(first update whose mean-policy return is ≥ it) and sustained (first update
after which the mean policy stays ≥ it to the end of the run); a run that
never gets there is censored ("not reached"), and a median that is censored
is printed as such. p-values: two-sided Mann–Whitney U (scipy) of each
method against the default learner `iwpgpe`.

  /usr/bin/python3 targets/host-sim/aggregate.py RAW TABLE.md --methods a,b,c --seeds 10 --collapse-seeds 20
"""
import argparse
import csv
import math
import os
import sys

import numpy as np
from scipy.stats import mannwhitneyu

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = "iwpgpe"
BUDGET = {"reaching": 600, "cart-pole": 100}
UPRIGHT_GOAL_S = 0.5  # cart-pole goal: the pole stays within 0.3 rad of upright for ≥ 0.5 s in one stretch


def read(path):
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        rows = [row for row in r]
    col = {h: i for i, h in enumerate(head)}
    num = lambda row, i: float(row[i]) if row[i] not in ("", "nan", "-nan") else math.nan
    return {"trials": np.array([int(row[col["trials"]]) for row in rows]),
            "R": np.array([num(row, col["mean_policy_return"]) for row in rows]),
            "metric": np.array([num(row, 9) for row in rows]),
            "metric_name": head[9]}


def first_touch(run, thr):
    hit = np.nonzero(run["R"][1:] >= thr)[0]
    return int(run["trials"][1 + hit[0]]) if len(hit) else math.inf


def sustained(run, thr):
    ok = run["R"] >= thr
    if not ok[-1]:
        return math.inf
    below = np.nonzero(~ok)[0]
    u = below[-1] + 1 if len(below) else 0
    return int(run["trials"][u])


def med(values):
    """Median of possibly censored (inf) values: 'x (k/n reached)'."""
    v = sorted(values)
    n = len(v)
    k = sum(1 for x in v if math.isfinite(x))
    m = v[(n - 1) // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2
    return ("not reached" if not math.isfinite(m) else f"{m:g}") + f" ({k}/{n})", m


def quart(values):
    q1, m, q3 = np.percentile(values, [25, 50, 75])
    return f"{m:.4g} [{q1:.4g}, {q3:.4g}]"


def pval(a, b):
    a = [x if math.isfinite(x) else 1e18 for x in a]
    b = [x if math.isfinite(x) else 1e18 for x in b]
    if a == b or (len(set(a)) == 1 and set(a) == set(b)):
        return "1"
    return f"{mannwhitneyu(a, b, alternative='two-sided').pvalue:.2g}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("raw")
    ap.add_argument("table")
    ap.add_argument("--methods", required=True)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--collapse-seeds", type=int, default=20)
    ap.add_argument("--reference", default=os.path.join(ROOT, "targets/host-sim/results/reference_returns.csv"))
    ap.add_argument("--header", default="")
    a = ap.parse_args()
    methods = a.methods.split(",")
    ref = {row["task"]: float(row["reference_return"]) for row in csv.DictReader(open(a.reference))}
    out = [a.header, ""] if a.header else []
    goals = []
    for task in ("reaching", "cart-pole"):
        R = ref[task]
        thr90, thr95 = 0.9 * R, 0.95 * R
        runs, crun = {}, {}
        for m in methods:
            runs[m] = [read(os.path.join(a.raw, f"{task}-{m}.s{s}.csv")) for s in range(1, a.seeds + 1)]
            crun[m] = [read(os.path.join(a.raw, f"{task}-{m}.s{s}.csv"))
                       for s in range(1, a.collapse_seeds + 1) if os.path.exists(os.path.join(a.raw, f"{task}-{m}.s{s}.csv"))]
            for key, suffix in (("R", ""), ("metric", "-metric")):
                with open(os.path.join(a.raw, f"{task}-{m}{suffix}.dat"), "w") as f:
                    n_rows = min(len(r[key]) for r in runs[m])
                    for u in range(n_rows):
                        vals = [r[key][u] for r in runs[m]]
                        q1, md, q3 = np.percentile(vals, [25, 50, 75])
                        f.write(f"{runs[m][0]['trials'][u]} {q1:.6g} {md:.6g} {q3:.6g}\n")
        mname = runs[methods[0]][0]["metric_name"]
        if task == "reaching":
            mdesc = "final hand distance (m), median; seeds ≤ 5 cm / ≤ 2 cm"
        else:
            mdesc = f"upright time (s), median; seeds ≥ {UPRIGHT_GOAL_S} s"
        out += [f"## {task}", "",
                f"Reference return R* = **{R:.2f}** (`reference_returns.md`); thresholds 90 % = **{thr90:.1f}**, "
                f"95 % = **{thr95:.1f}**. Budget {BUDGET[task]} learning trials, {a.seeds} seeds. Trials to a threshold: "
                "median over seeds (seeds reaching it); *first* = first update at or above it, *sustained* = first "
                "update after which the mean policy stays at or above it to the end. p: two-sided Mann–Whitney U "
                f"against `{DEFAULT}` (final return; sustained trials to 90 %, censored runs ranked last).", "",
                "| method | 90 % first | 90 % sustained | 95 % first | 95 % sustained | final return, median [q1, q3] | "
                f"p (final) | p (90 % sust.) | {mdesc} | collapse: runs ending < 80 % of own best (of {a.collapse_seeds}), worst end/best |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        stats = {}
        for m in methods:
            rs = runs[m]
            f90 = [first_touch(r, thr90) for r in rs]
            s90 = [sustained(r, thr90) for r in rs]
            f95 = [first_touch(r, thr95) for r in rs]
            s95 = [sustained(r, thr95) for r in rs]
            final = [r["R"][-1] for r in rs]
            fmet = [r["metric"][-1] for r in rs]
            stats[m] = dict(f90=f90, s90=s90, s95=s95, final=final, fmet=fmet)
            if task == "reaching":
                met = f"{np.median(fmet):.3g}; {sum(x <= 0.05 for x in fmet)}/{len(fmet)}, {sum(x <= 0.02 for x in fmet)}/{len(fmet)}"
            else:
                met = f"{np.median(fmet):.3g}; {sum(x >= UPRIGHT_GOAL_S for x in fmet)}/{len(fmet)}"
            ratios = [r["R"][-1] / max(r["R"].max(), 1e-300) for r in crun[m]]
            collapsed = sum(x < 0.8 for x in ratios)
            coll = f"{collapsed}/{len(ratios)}, {min(ratios):.2f}" if ratios else "–"
            p1 = "–" if m == DEFAULT else pval(final, stats.get(DEFAULT, {}).get("final", final))
            p2 = "–" if m == DEFAULT else pval(s90, stats.get(DEFAULT, {}).get("s90", s90))
            out.append(f"| {m} | {med(f90)[0]} | {med(s90)[0]} | {med(f95)[0]} | {med(s95)[0]} | {quart(final)} | "
                       f"{p1} | {p2} | {met} | {coll} |")
            stats[m]["collapsed"] = collapsed
            stats[m]["n_collapse"] = len(ratios)
        out += ["", f"![{task} learning curves]({task}-learning-curves.png)", ""]
        # goals of issue 7 for the default learner
        d = stats.get(DEFAULT)
        if d is None:
            continue
        s90d = med(d["s90"])[1]
        if task == "reaching":
            goals.append(("reaching: mean policy ≥ 90 % of R* and staying there within ≤ 300 trials",
                          s90d <= 300, f"sustained 90 %: {med(d['s90'])[0]} trials"))
            goals.append(("reaching: at 600 trials median return ≥ 95 % of R*", np.median(d["final"]) >= thr95,
                          f"median final {np.median(d['final']):.1f} vs {thr95:.1f}"))
            goals.append(("reaching: final hand distance ≤ 5 cm (median)", np.median(d["fmet"]) <= 0.05,
                          f"{np.median(d['fmet']):.3g} m"))
            n2 = sum(x <= 0.02 for x in d["fmet"])
            goals.append(("reaching: within 2 cm in at least half the seeds", 2 * n2 >= len(d["fmet"]),
                          f"{n2}/{len(d['fmet'])} seeds"))
        else:
            goals.append(("cart-pole: ≥ 90 % of R*, sustained, within ≤ 60 trials", s90d <= 60,
                          f"sustained 90 %: {med(d['s90'])[0]} trials"))
        goals.append((f"{task}: no collapse (no run of {a.collapse_seeds} ends below 80 % of its own best)",
                      d["collapsed"] == 0 and d["n_collapse"] >= a.collapse_seeds,
                      f"{d['collapsed']}/{d['n_collapse']} runs collapsed"))
        if "pgpe" in stats:
            sp = med(stats["pgpe"]["s90"])[1]
            goals.append((f"{task}: IW-PGPE ≤ 0.5× the trials of on-policy PGPE to sustained 90 %",
                          math.isfinite(s90d) and s90d <= 0.5 * sp,
                          f"{med(d['s90'])[0]} vs {med(stats['pgpe']['s90'])[0]}"))
        cma = [m for m in methods if m.startswith("cmaes")]
        if cma:
            best = min(cma, key=lambda m: (med(stats[m]["s90"])[1], -np.median(stats[m]["final"])))
            sb = med(stats[best]["s90"])[1]
            goals.append((f"{task}: fewer trials to sustained 90 % than the best CMA-ES ({best}), final return no worse",
                          s90d < sb and np.median(d["final"]) >= np.median(stats[best]["final"]),
                          f"{med(d['s90'])[0]} vs {med(stats[best]['s90'])[0]}; final {np.median(d['final']):.1f} vs "
                          f"{np.median(stats[best]['final']):.1f} (p {pval(d['final'], stats[best]['final'])})"))
    if goals:
        out += [f"## Goals of issue 7 ({DEFAULT}, the library default; medians over {a.seeds} seeds)", "",
                "| goal | met | figure |", "| --- | --- | --- |"]
        out += [f"| {g} | {'**met**' if ok else '**not met**'} | {fig} |" for g, ok, fig in goals]
        out.append("")
    with open(a.table, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
