#!/usr/bin/python3
"""compare.sh's tabulation (the held-out comparison): reads what
compare.sh left in RAW —
  RAW/stamp.tsv    key<TAB>value: commit (short hash, "-dirty" if tracked
                   files were modified), date, command (with its environment
                   variables), run_seconds, jobs, cores, seed_first, seeds,
                   collapse_seeds, reach_trials, cart_trials
  RAW/methods.tsv  name<TAB>kind (host|cmaes)<TAB>N (trials per update; cmaes:
                   popsize or "tuned"/"default")<TAB>options
  RAW/<task>-<method>.s<seed>.csv   host-sim's --csv shape (CMA-ES included)
  RAW/search/<method>-best.json     the search results the tuned methods came from
— and writes RAW/<task>-<method>{,-metric}.dat (trials q1 median q3 per
update, for the plots), OUT/table.md and OUT/summary.json.

Thresholds are 80 %, 90 % and 95 % of the fixed reference returns R*
(results/reference_returns.csv, made by reference_search.py), never of the
best method in the table. "Trials to threshold" is reported as first touch
(first update after the initial policy whose mean-policy return is ≥ it) and
sustained (first update after which the mean policy stays ≥ it to the end of
the run); a run that never gets there is censored, and a median that is
censored is printed "not reached (k/n)" (k of n seeds reached it). p-values:
two-sided Mann–Whitney U (scipy) of each method against the default learner
`iwpgpe` on the final return and on the sustained trials to 80 % and 90 %
(censored runs ranked last). Collapse: runs of the collapse seeds whose final
mean-policy return is below 80 % of their own best.

The comparison's goals are evaluated for `iwpgpe` (medians over the held-out
seeds); a goal whose comparison method was not run (its search result was
missing) is "not measured"; a ratio with a censored numerator is not met, a
censored denominator bounds it from above (censored runs counted at their last
trial count). summary.json holds the same numbers
(censored medians as null with their reached counts) and the goal rows with
`met` true / false / null.

  /usr/bin/python3 targets/host-sim/aggregate.py RAW OUT [--reference CSV] [--tabulated "STAMP"]
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np
from scipy.stats import mannwhitneyu

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = "iwpgpe"
PGPE_TUNED = "pgpe-tuned"
CMAES_TUNED = "cmaes-tuned"
TASKS = ("reaching", "cart-pole")
LEVELS = (80, 90, 95)
UPRIGHT_GOAL_S = 0.5  # cart-pole metric: the pole within 0.3 rad of upright for ≥ 0.5 s in one stretch
DESCRIPTION = {
    "iwpgpe": "the library default `PgpeLearner::default_config()` (`PgpeConfig{}` fitted to the capacities)",
    "iwpgpe-paper": "`PgpeConfig::paper()` (N = 5, N′ = 10, plain weights, ε = 0.1 on the fixed step)",
    "pgpe": "the library default with the on-policy estimator (the same step, no reuse)",
    "pgpe-tuned": "on-policy PGPE with the best flags of search.py (`results/search/pgpe-best.json`)",
    "reinforce-tuned": "REINFORCE with the best flags of search.py (`results/search/reinforce-best.json`)",
    "cmaes-tuned": "python3-cmaes with the best popsize and σ₀ of search.py (`results/search/cmaes-best.json`)",
    "cmaes-default": "python3-cmaes, its default popsize 4 + ⌊3 ln n⌋ (16), σ₀ = the library default's τ₀ vector",
}


def read(path):
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        rows = [row for row in r if row]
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


def median_censored(values):
    """Median of possibly censored (inf) values, and how many are finite."""
    v = sorted(values)
    n = len(v)
    k = sum(1 for x in v if math.isfinite(x))
    m = v[(n - 1) // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2
    return m, k, n


def fmt_med(values):
    m, k, n = median_censored(values)
    return ("not reached" if not math.isfinite(m) else f"{m:g}") + f" ({k}/{n})"


def quart(values):
    q1, m, q3 = np.percentile(values, [25, 50, 75])
    return float(m), float(q1), float(q3)


def fmt_quart(values):
    m, q1, q3 = quart(values)
    return f"{m:.4g} [{q1:.4g}, {q3:.4g}]"


def pval(a, b):
    """Two-sided Mann–Whitney U; censored (inf) values ranked last."""
    a = [x if math.isfinite(x) else 1e18 for x in a]
    b = [x if math.isfinite(x) else 1e18 for x in b]
    if len(set(a) | set(b)) <= 1:
        return 1.0
    p = float(mannwhitneyu(a, b, alternative="two-sided").pvalue)
    return p if math.isfinite(p) else None


def fmt_p(p):
    return "–" if p is None else f"{p:.2g}"


def jnum(x):
    """JSON-safe number: None for inf / nan."""
    return float(x) if x is not None and math.isfinite(x) else None


def clean(x):
    """JSON-safe copy: numpy scalars to Python, inf / nan to None."""
    if isinstance(x, dict):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def read_tsv(path, ncols=None):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line:
                parts = line.split("\t")
                if ncols:
                    parts += [""] * (ncols - len(parts))
                rows.append(parts)
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("raw")
    ap.add_argument("out")
    ap.add_argument("--reference", default=os.path.join(ROOT, "targets/host-sim/results/reference_returns.csv"))
    ap.add_argument("--tabulated", default="", help="stamp of a re-tabulation (AGGREGATE_ONLY), shown beside the run's")
    a = ap.parse_args()
    for need in ("stamp.tsv", "methods.tsv"):
        if not os.path.exists(os.path.join(a.raw, need)):
            sys.exit(f"aggregate: {os.path.join(a.raw, need)} missing: run compare.sh without AGGREGATE_ONLY first")
    stamp = {k: v for k, v in read_tsv(os.path.join(a.raw, "stamp.tsv"), 2)}
    methods = [(name, kind, n, opts) for name, kind, n, opts in read_tsv(os.path.join(a.raw, "methods.tsv"), 4)]
    names = [m[0] for m in methods]
    seed_first = int(stamp["seed_first"])
    nseeds = int(stamp["seeds"])
    ncollapse = int(stamp["collapse_seeds"])
    budget = {"reaching": int(stamp["reach_trials"]), "cart-pole": int(stamp["cart_trials"])}
    seeds = list(range(seed_first, seed_first + nseeds))
    cseeds = list(range(seed_first, seed_first + ncollapse))
    ref = {row["task"]: float(row["reference_return"]) for row in csv.DictReader(open(a.reference))}

    stamp_line = (f"Measured at commit `{stamp['commit']}` on {stamp['date']} by `{stamp['command']}` "
                  f"({stamp['run_seconds']} s of runs, JOBS = {stamp['jobs']}, {stamp['cores']} cores)")
    if a.tabulated:
        stamp_line += f"; re-tabulated at {a.tabulated}"
    stamp_line += "."
    seed_text = f"held-out seeds {seeds[0]}–{seeds[-1]}" if nseeds > 1 else f"held-out seed {seeds[0]}"
    out = ["# Learner comparison on the host simulation (held-out seeds)", "",
           f"*{stamp_line}*", "",
           f"Every method runs on the {seed_text} (search.py tuned on the training seeds 1–10) with the same "
           f"learning-trial budget — reaching {budget['reaching']}, cart-pole {budget['cart-pole']} trials; "
           "host-sim learners get budget / N updates, CMA-ES full generations while trials + popsize ≤ budget. "
           "The mean-policy (CMA-ES: distribution-mean) trial after each update is not counted as a learning "
           f"trial. Collapse check over seeds {cseeds[0]}–{cseeds[-1]}. Reaching metric: final hand-to-target "
           "distance of the mean-policy trial; cart-pole metric: the longest time the pole stays within 0.3 rad of "
           "upright in it (a spin through upright scores ~0.6/ω s).", "",
           "## Methods", "", f"*{stamp_line}*", "",
           "| method | what | trials per update (N / popsize) | options |", "| --- | --- | --- | --- |"]
    search_info = {}
    for name, kind, n, opts in methods:
        what = DESCRIPTION.get(name, "")
        src = {"pgpe-tuned": "pgpe", "reinforce-tuned": "reinforce", "cmaes-tuned": "cmaes"}.get(name)
        if src:
            p = os.path.join(a.raw, "search", f"{src}-best.json")
            if os.path.exists(p):
                with open(p) as f:
                    info = json.load(f)
                search_info[name] = {k: info.get(k) for k in ("best_value", "best_number", "trials_complete",
                                                               "trials_pruned", "seeds", "best_params")}
                bits = []
                if info.get("best_number") is not None:
                    bits.append(f"Optuna trial #{info['best_number']}")
                if info.get("best_value") is not None:
                    bits.append(f"training score {info['best_value']:.4f}")
                if info.get("trials_complete") is not None:
                    bits.append(f"{info['trials_complete']} complete, {info.get('trials_pruned', 0)} pruned")
                if bits:
                    what += " — " + ", ".join(bits)
                if name == CMAES_TUNED and info.get("best_params"):
                    what += "; " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                             for k, v in sorted(info["best_params"].items()))
        out.append(f"| {name} | {what} | {n} | `{opts}` |")
    out.append("")
    skipped = stamp.get("skipped", "")
    if skipped:
        out += [f"Not run (no search result): {', '.join(skipped.split())}.", ""]

    summary = {"stamp": {k: int(v) if v.isdigit() else v for k, v in stamp.items()}, "tabulated": a.tabulated or None,
               "seeds": {"first": seed_first, "count": nseeds, "collapse": ncollapse},
               "methods": {name: {"kind": kind, "trials_per_update": int(n) if n.isdigit() else n, "options": opts,
                                  "search": search_info.get(name)} for name, kind, n, opts in methods},
               "tasks": {}, "goals": []}
    goals = []
    allstats = {}
    for task in TASKS:
        R = ref[task]
        thr = {lv: lv / 100 * R for lv in LEVELS}
        B = budget[task]
        runs, crun, curves = {}, {}, {}
        for m in names:
            paths = [os.path.join(a.raw, f"{task}-{m}.s{s}.csv") for s in seeds]
            missing = [p for p in paths if not os.path.exists(p)]
            if missing:
                sys.exit(f"aggregate: {missing[0]} missing ({len(missing)} of {m}'s {task} runs)")
            runs[m] = [read(p) for p in paths]
            crun[m] = [read(os.path.join(a.raw, f"{task}-{m}.s{s}.csv")) for s in cseeds
                       if os.path.exists(os.path.join(a.raw, f"{task}-{m}.s{s}.csv"))]
            for key, suffix in (("R", ""), ("metric", "-metric")):
                n_rows = min(len(r[key]) for r in runs[m])
                rows = []
                for u in range(n_rows):
                    q1, md, q3 = np.percentile([r[key][u] for r in runs[m]], [25, 50, 75])
                    rows.append((int(runs[m][0]["trials"][u]), q1, md, q3))
                with open(os.path.join(a.raw, f"{task}-{m}{suffix}.dat"), "w") as f:
                    f.writelines(f"{t} {q1:.6g} {md:.6g} {q3:.6g}\n" for t, q1, md, q3 in rows)
                if key == "R":
                    curves[m] = rows
        if task == "reaching":
            mdesc = "final hand distance (m), median; seeds ≤ 5 cm, ≤ 2 cm"
        else:
            mdesc = f"upright time (s), median; seeds ≥ {UPRIGHT_GOAL_S} s"
        out += [f"## {task}", "", f"*{stamp_line}*", "",
                f"Reference return R* = **{R:.2f}** (`reference_returns.md`); thresholds 80 % = **{thr[80]:.1f}**, "
                f"90 % = **{thr[90]:.1f}**, 95 % = **{thr[95]:.1f}**. Budget {B} learning trials, {nseeds} seeds. "
                "Trials to a threshold: median over seeds (seeds reaching it / seeds); *first* = first update at or "
                "above it, *sustained* = first update after which the mean policy stays at or above it to the end. "
                f"p: two-sided Mann–Whitney U against `{DEFAULT}` (final return; sustained trials to 80 % and 90 %, "
                "censored runs ranked last).", "",
                "| method | 80 % first | 80 % sust. | 90 % first | 90 % sust. | 95 % first | 95 % sust. | "
                f"final return, median [q1, q3] | p (final) | p (80 % sust.) | p (90 % sust.) | {mdesc} | "
                f"collapse: runs ending < 80 % of own best (of {ncollapse}), worst end/best |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        stats = {}
        tsum = {"reference_return": R, "budget": B, "thresholds": {str(lv): thr[lv] for lv in LEVELS},
                "methods": {}}
        for m in names:
            rs = runs[m]
            st = {"first": {lv: [first_touch(r, thr[lv]) for r in rs] for lv in LEVELS},
                  "sust": {lv: [sustained(r, thr[lv]) for r in rs] for lv in LEVELS},
                  "final": [float(r["R"][-1]) for r in rs], "fmet": [float(r["metric"][-1]) for r in rs],
                  "final_trials": [int(r["trials"][-1]) for r in rs]}
            ratios = [float(r["R"][-1] / max(r["R"].max(), 1e-300)) for r in crun[m]]
            st["collapsed"] = sum(x < 0.8 for x in ratios)
            st["n_collapse"] = len(ratios)
            st["worst"] = min(ratios) if ratios else None
            stats[m] = st
        d = stats.get(DEFAULT)
        for m in names:
            st = stats[m]
            fm = st["fmet"]
            if task == "reaching":
                met = f"{np.median(fm):.3g}; {sum(x <= 0.05 for x in fm)}/{len(fm)}, {sum(x <= 0.02 for x in fm)}/{len(fm)}"
            else:
                met = f"{np.median(fm):.3g}; {sum(x >= UPRIGHT_GOAL_S for x in fm)}/{len(fm)}"
            coll = f"{st['collapsed']}/{st['n_collapse']}, {st['worst']:.2f}" if st["n_collapse"] else "–"
            if m == DEFAULT or d is None:
                p_final = p80 = p90 = None
            else:
                p_final = pval(st["final"], d["final"])
                p80 = pval(st["sust"][80], d["sust"][80])
                p90 = pval(st["sust"][90], d["sust"][90])
            st["p"] = {"final": p_final, "sustained_80": p80, "sustained_90": p90}
            cells = []
            for lv in LEVELS:
                cells += [fmt_med(st["first"][lv]), fmt_med(st["sust"][lv])]
            out.append(f"| {m} | " + " | ".join(cells) + f" | {fmt_quart(st['final'])} | {fmt_p(p_final)} | "
                       f"{fmt_p(p80)} | {fmt_p(p90)} | {met} | {coll} |")
            fq = quart(st["final"])
            ms = {"final": {"median": fq[0], "q1": fq[1], "q3": fq[2]},
                  "final_trials": int(np.median(st["final_trials"])), "thresholds": {}, "p_vs_iwpgpe": st["p"],
                  "metric": {"name": runs[m][0]["metric_name"], "median_final": float(np.median(fm))},
                  "collapse": {"collapsed": st["collapsed"], "n": st["n_collapse"], "worst_end_over_best": st["worst"]}}
            if task == "reaching":
                ms["metric"]["seeds_within_5cm"] = sum(x <= 0.05 for x in fm)
                ms["metric"]["seeds_within_2cm"] = sum(x <= 0.02 for x in fm)
            else:
                ms["metric"][f"seeds_upright_ge_{UPRIGHT_GOAL_S}s"] = sum(x >= UPRIGHT_GOAL_S for x in fm)
            for lv in LEVELS:
                ms["thresholds"][str(lv)] = {}
                for kind, key in (("first", "first"), ("sustained", "sust")):
                    med, k, n = median_censored(st[key][lv])
                    ms["thresholds"][str(lv)][kind] = {"median_trials": jnum(med), "reached": k, "n": n}
            tsum["methods"][m] = ms
        out += ["", f"![{task} learning curves]({task}-learning-curves.png)", ""]
        summary["tasks"][task] = tsum
        allstats[task] = (stats, curves, thr, B)

    # ---- the comparison's goals, for the default learner --------------------------------------------
    def goal(gid, task, text, met, figure, value=None, target=None):
        goals.append({"id": gid, "task": task, "goal": text, "met": None if met is None else bool(met),
                      "figure": figure, "value": value, "target": target, "measured": True})

    def not_run(gid, task, text, who):
        goal(gid, task, text, None, f"not measured: `{who}` was not run (no search result)")
        goals[-1]["measured"] = False

    def smed(st, lv):
        return median_censored(st["sust"][lv])[0]

    def sustained_goal(gid, task, within):
        """Goal `gid`: the default learner's median trials to a sustained 90 % of R* is ≤ `within`.
        Returns (stats, thr, B, d) of the task for its further goals."""
        stats, curves, thr, B = allstats[task]
        d = stats[DEFAULT]
        s90 = smed(d, 90)
        goal(gid, task, f"{task}: ≥ 90 % of R* sustained within ≤ {within} trials",
             math.isfinite(s90) and s90 <= within,
             f"trials to sustained 90 % ({thr[90]:.1f}): {fmt_med(d['sust'][90])}", s90, within)
        return stats, thr, B, d

    if "reaching" in allstats and DEFAULT in allstats["reaching"][0]:
        stats, thr, B, d = sustained_goal("a", "reaching", 300)
        fin = float(np.median(d["final"]))
        goal("b", "reaching", f"reaching at {B} trials: median final return ≥ 95 % of R*", fin >= thr[95],
             f"median final {fin:.1f} [q1 {quart(d['final'])[1]:.1f}, q3 {quart(d['final'])[2]:.1f}] vs {thr[95]:.1f} "
             f"({fin / ref['reaching'] * 100:.1f} % of R*)",
             fin, thr[95])
        hand = float(np.median(d["fmet"]))
        goal("b", "reaching", f"reaching at {B} trials: median final hand distance ≤ 5 cm", hand <= 0.05,
             f"{hand:.3g} m", hand, 0.05)
        n2 = sum(x <= 0.02 for x in d["fmet"])
        goal("b", "reaching", f"reaching at {B} trials: hand ≤ 2 cm in at least half the seeds",
             2 * n2 >= len(d["fmet"]), f"{n2}/{len(d['fmet'])} seeds", n2, len(d["fmet"]) / 2)
    if "cart-pole" in allstats and DEFAULT in allstats["cart-pole"][0]:
        sustained_goal("c", "cart-pole", 60)
    for task in TASKS:  # d. reuse pays
        stats, curves, thr, B = allstats[task]
        d = stats.get(DEFAULT)
        text = f"{task}: reuse pays — `{DEFAULT}` needs ≤ 0.5× the trials of `{PGPE_TUNED}` to sustain 80 % of R*"
        if d is None or PGPE_TUNED not in stats:
            not_run("d", task, text, PGPE_TUNED)
            continue
        parts, ratio80, ok80 = [], None, False
        for lv in (80, 90):
            num, den = smed(d, lv), smed(stats[PGPE_TUNED], lv)
            desc = f"{lv} %: {fmt_med(d['sust'][lv])} vs {fmt_med(stats[PGPE_TUNED]['sust'][lv])}"
            if not math.isfinite(num):
                desc += f" → ratio not met (`{DEFAULT}` censored)"
                ok = False
                r = None
            elif not math.isfinite(den):
                # censored runs need more than their last trial count T: the median is above the one with T for them
                T = int(np.median(stats[PGPE_TUNED]["final_trials"]))
                lower = median_censored([x if math.isfinite(x) else T for x in stats[PGPE_TUNED]["sust"][lv]])[0]
                bound = num / lower if lower > 0 else math.inf
                desc += f" → ratio < {bound:.2f} (`{PGPE_TUNED}` censored: its median > {lower:g} trials)"
                ok = bound <= 0.5
                r = None
            else:
                r = num / den if den > 0 else (1.0 if num == 0 else math.inf)
                desc += f" → ratio {r:.2f}"
                ok = r <= 0.5
            if lv == 80:
                ratio80, ok80 = r, ok
            parts.append(desc)
        goal("d", task, text, ok80, "; ".join(parts), ratio80, 0.5)
    for task in TASKS:  # e. ahead of tuned CMA-ES
        stats, curves, thr, B = allstats[task]
        d = stats.get(DEFAULT)
        text = (f"{task}: ahead of `{CMAES_TUNED}` in trials to sustained 80 % and 90 %, final return no worse "
                "(median ≥ its median)")
        if d is None or CMAES_TUNED not in stats:
            not_run("e", task, text, CMAES_TUNED)
            continue
        c = stats[CMAES_TUNED]
        ahead = all(smed(d, lv) < smed(c, lv) for lv in (80, 90))
        fd, fc = float(np.median(d["final"])), float(np.median(c["final"]))
        p = pval(d["final"], c["final"])
        goal("e", task, text, ahead and fd >= fc,
             f"sustained 80 %: {fmt_med(d['sust'][80])} vs {fmt_med(c['sust'][80])}; 90 %: {fmt_med(d['sust'][90])} vs "
             f"{fmt_med(c['sust'][90])}; final {fd:.1f} vs {fc:.1f} (p {fmt_p(p)})", None, None)
    for task in TASKS:  # f. median-curve ratios
        stats, curves, thr, B = allstats[task]
        if DEFAULT not in stats:
            continue
        for other in (PGPE_TUNED, CMAES_TUNED):
            text = (f"{task}: `{DEFAULT}`'s median curve reaches `{other}`'s final median within ≤ half the budget "
                    f"(≤ {B / 2:g} trials)")
            if other not in stats:
                not_run("f", task, text, other)
                continue
            target = float(np.median(stats[other]["final"]))
            at = int(np.median(stats[other]["final_trials"]))
            hit = [t for t, _, md, _ in curves[DEFAULT] if md >= target]
            if hit:
                t = hit[0]
                goal("f", task, text, t <= B / 2,
                     f"{t} trials = {t / B:.2f}× the budget to reach {target:.1f} (`{other}`'s median after {at} trials); "
                     f"`{DEFAULT}`'s final median {float(np.median(stats[DEFAULT]['final'])):.1f}", t / B, 0.5)
            else:
                goal("f", task, text, False,
                     f"not reached: `{DEFAULT}`'s median curve stays below {target:.1f} (`{other}`'s median after {at} trials), "
                     f"its final median {float(np.median(stats[DEFAULT]['final'])):.1f}", None, 0.5)
    for task in TASKS:  # g. collapse
        stats, curves, thr, B = allstats[task]
        d = stats.get(DEFAULT)
        if d is None:
            continue
        fig = (f"{d['collapsed']}/{d['n_collapse']} runs end below 80 % of their own best"
               + (f" (worst end/best {d['worst']:.2f})" if d["worst"] is not None else ""))
        if task == "reaching":
            goal("g", task, f"reaching: no collapse (0 of {ncollapse} runs end below 80 % of their own best)",
                 d["collapsed"] == 0 and d["n_collapse"] >= ncollapse, fig, d["collapsed"], 0)
        else:
            goal("g", task, "cart-pole: collapse count (reported, no goal)", None, fig, d["collapsed"], None)
    summary["goals"] = goals
    if goals:
        mark = lambda g: ("**met**" if g["met"] else "**not met**") if g["met"] is not None else (
            "not measured" if g.get("measured") is False else "–")
        out += [f"## Goals (`{DEFAULT}`, the library default; medians over the {nseeds} held-out seeds)",
                "", f"*{stamp_line}*", "",
                "A censored median is \"not reached\"; a ratio whose numerator is censored is not met; a censored "
                "denominator bounds the ratio from above (its censored runs counted at their last trial); \"ahead\" "
                "of a censored median needs a reached one.", "",
                "| | goal | met | figure |", "| --- | --- | --- | --- |"]
        out += [f"| {g['id']} | {g['goal']} | {mark(g)} | {g['figure']} |" for g in goals]
        out.append("")
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(clean(summary), f, indent=1, allow_nan=False)
        f.write("\n")


if __name__ == "__main__":
    main()
