#!/usr/bin/python3
"""compare.sh's tabulation (the held-out comparison): reads what
compare.sh left in RAW —
  RAW/stamp.tsv    key<TAB>value: commit (short hash, "-dirty" if tracked
                   files were modified), date, command (with its environment
                   variables), run_seconds, jobs, cores, seed_first, seeds,
                   reach_trials, cart_trials, eval_every, skipped
  RAW/methods.tsv  name<TAB>kind (host|cmaes)<TAB>N (trials per update; cmaes:
                   popsize or "tuned"/"default")<TAB>options
  RAW/<task>-<method>.s<seed>.csv   host-sim's --csv shape (CMA-ES included)
  RAW/search/<method>-best.json     the search results the tuned methods came from
— and writes RAW/<task>-<method>{,-metric}.dat (trials q1 median q3 per
CSV row, for the plots), OUT/table.md and OUT/summary.json.

Per task and method (medians over the held-out seeds):
  * final return, median [q1, q3], its % of R*, two-sided Mann–Whitney U p
    (scipy) against the default learner `iwpgpe`; the task metric (reaching:
    final hand distance, seeds ≤ 5 cm / ≤ 2 cm; cart-pole: upright time);
  * the return at each budget (reaching 150/300/600/1200/2400, cart-pole
    100/300/600, those ≤ the run's budget, and the budget itself): the mean
    policy's return at the last CSV row with trials ≤ b, median and % of R*;
  * trials to a sustained 80 / 90 / 95 % of R* (first CSV row after which the
    mean policy stays at or above it to the end of the run; a run that never
    gets there is censored; a censored median is "not reached (k/n)", k of n
    seeds reached it; first touch is in summary.json);
  * stalled runs: the last 600 trials gained < 1 % of R* (final return minus
    the return 600 trials before the final row < 0.01 R*; the start of the
    run if it is shorter) — a run already within 1 % of R* counts as stalled
    too, so the cell lists the stalled runs' final % of R*;
  * the worst run's return at the last budget, % of R*.
R* = the fixed reference returns (results/reference_returns.csv, made by
reference_search.py), never the best method in the table.

Goals (table.md "Goals of issue 31", summary.json "goals"; `met` true / false
/ null = not measured; the trial goals only on runs of reaching 2400, cart-pole
600 trials or more): reaching at 2400 trials every run ≥ 85 % of R* and the
median ≥ 96 %, 0 of the seeds stalled; reaching median ≥ 90 % at 600 trials;
reaching sustained 80 / 90 / 95 % within ≤ 330 / 600 / 900 trials (median);
cart-pole median ≥ 57 % at 100 trials and ≥ 90 % at 600; reuse pays:
`iwpgpe`'s median trials to sustained 80 % and 90 % ≤ 0.5 × `pgpe-clipup`'s
on both tasks. A goal at a budget beyond the run's, or against a method that
was not run, is not measured; a censored median does not meet a trial goal; a
censored `pgpe-clipup` median bounds the ratio from above (its censored runs
counted at their last trial count).

Issue 17's goals ("Goals of issue 17", for continuity) are evaluated on the
same runs cut at its budgets (reaching 600, cart-pole 100 trials; the runs
are deterministic in their seed, so a cut run is the shorter run);
`pgpe-tuned`, which it compared against, is no longer run (not measured).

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
ON_POLICY = "pgpe-clipup"
CMAES_TUNED = "cmaes-tuned"
OLD_PGPE_TUNED = "pgpe-tuned"  # issue 17's comparison method, no longer run
TASKS = ("reaching", "cart-pole")
LEVELS = (80, 90, 95)
TABLE_BUDGETS = {"reaching": (150, 300, 600, 1200, 2400), "cart-pole": (100, 300, 600)}
ISSUE17_BUDGET = {"reaching": 600, "cart-pole": 100}
ISSUE31_BUDGET = {"reaching": 2400, "cart-pole": 600}  # its trial goals are about runs this long
STALL_WINDOW = 600   # trials
STALL_GAIN = 0.01    # of R*
UPRIGHT_GOAL_S = 0.5  # cart-pole metric: the pole within 0.3 rad of upright for ≥ 0.5 s in one stretch
DESCRIPTION = {
    "iwpgpe": "the library default `PgpeLearner::default_config()` (`PgpeConfig{}` fitted to the capacities)",
    "iwpgpe-paper": "`PgpeConfig::paper()` (N = 5, N′ = 10, plain weights, ε = 0.1 on the fixed step)",
    "iwpgpe-before": "the default before issue 31 (`PgpeConfig{}` at b899dc1, by its flags: the 0.5 AUC + 0.5 final search's winner, no stall rule)",
    "pgpe": "the library default with the on-policy estimator (the same step, no reuse)",
    "pgpe-clipup": "on-policy PGPE with the ClipUp step, the library configuration `PgpeConfig::pgpe_clipup()` (`--learner pgpe-clipup`): the search's finalist (`results/search/pgpe-clipup-chosen.json`)",
    "reinforce-tuned": "REINFORCE with the flags search.py chose (`results/search/reinforce-chosen.json`, else -best.json)",
    "cmaes-tuned": "python3-cmaes with the popsize and σ₀ search.py chose (`results/search/cmaes-chosen.json`, else -best.json)",
    "cmaes-default": "python3-cmaes, its default popsize 4 + ⌊3 ln n⌋ (16), σ₀ = the library default's τ₀ vector",
}
SEARCH_SOURCE = {"iwpgpe": "iwpgpe", "pgpe-clipup": "pgpe-clipup", "reinforce-tuned": "reinforce", "cmaes-tuned": "cmaes"}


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


def cut(run, budget):
    keep = run["trials"] <= budget
    return {k: (v[keep] if isinstance(v, np.ndarray) else v) for k, v in run.items()}


def value_at(run, b):
    """The mean policy's return at the last row with trials ≤ b."""
    i = np.nonzero(run["trials"] <= b)[0]
    return float(run["R"][i[-1]]) if len(i) else math.nan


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


def stall_gain(run):
    """Final return minus the return STALL_WINDOW trials before the final row."""
    t_end = int(run["trials"][-1])
    return float(run["R"][-1]) - value_at(run, max(0, t_end - STALL_WINDOW))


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


def stats_of(rs, R, B, table_budgets=()):
    """Everything the tables and goals need of one method's runs on one task
    (B: the run's budget; the return is also read at the table_budgets ≤ B)."""
    thr = {lv: lv / 100 * R for lv in LEVELS}
    budgets = sorted({b for b in table_budgets if b <= B} | {B})
    st = {"first": {lv: [first_touch(r, thr[lv]) for r in rs] for lv in LEVELS},
          "sust": {lv: [sustained(r, thr[lv]) for r in rs] for lv in LEVELS},
          "final": [float(r["R"][-1]) for r in rs], "fmet": [float(r["metric"][-1]) for r in rs],
          "final_trials": [int(r["trials"][-1]) for r in rs],
          "at": {b: [value_at(r, b) for r in rs] for b in budgets},
          "gain": [stall_gain(r) for r in rs]}
    st["stalled"] = [i for i, g in enumerate(st["gain"]) if not g >= STALL_GAIN * R]
    st["worst_at_B"] = float(np.nanmin(st["at"][B])) if rs else math.nan
    best = [float(np.nanmax(r["R"])) for r in rs]
    st["end_over_best"] = [f / max(b, 1e-300) for f, b in zip(st["final"], best)]
    n_rows = min(len(r["R"]) for r in rs) if rs else 0
    st["median_curve"] = [(int(rs[0]["trials"][u]), float(np.median([r["R"][u] for r in rs]))) for u in range(n_rows)]
    return st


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
    budget = {"reaching": int(stamp["reach_trials"]), "cart-pole": int(stamp["cart_trials"])}
    seeds = list(range(seed_first, seed_first + nseeds))
    ref = {row["task"]: float(row["reference_return"]) for row in csv.DictReader(open(a.reference))}
    ev = stamp.get("eval_every", "1") or "1"

    stamp_line = (f"Measured at commit `{stamp['commit']}` on {stamp['date']} by `{stamp['command']}` "
                  f"({stamp['run_seconds']} s of runs, JOBS = {stamp['jobs']}, {stamp['cores']} cores)")
    if a.tabulated:
        stamp_line += f"; re-tabulated at {a.tabulated}"
    stamp_line += "."
    seed_text = f"held-out seeds {seeds[0]}–{seeds[-1]}" if nseeds > 1 else f"held-out seed {seeds[0]}"
    out = ["# Learner comparison on the host simulation (held-out seeds)", "",
           f"*{stamp_line}*", "",
           f"Every method runs on the {seed_text} (search.py tunes on the training seeds: reaching 41–45, cart-pole "
           f"41–56, and chooses among its best on validation seeds reaching 61–70, cart-pole 61–100) with the same learning-trial budget — reaching {budget['reaching']}, cart-pole "
           f"{budget['cart-pole']} trials; host-sim learners get budget / N updates, CMA-ES full generations while "
           "trials + popsize ≤ budget. The mean-policy (CMA-ES: distribution-mean) trial is not counted as a learning "
           f"trial; host-sim evaluates it every {ev} update(s) and after the last, CMA-ES after every generation. "
           "Reaching metric: final hand-to-target distance of the mean-policy trial; cart-pole metric: the longest "
           "time the pole stays within 0.3 rad of upright in it (a spin through upright scores ~0.6/ω s).", "",
           "## Methods", "", f"*{stamp_line}*", "",
           "| method | what | trials per update (N / popsize) | options |", "| --- | --- | --- | --- |"]
    search_info = {}
    for name, kind, n, opts in methods:
        what = DESCRIPTION.get(name, "")
        src = SEARCH_SOURCE.get(name)
        if src:
            p = os.path.join(a.raw, "search", f"{src}-best.json")
            if os.path.exists(p):
                with open(p) as f:
                    info = json.load(f)
                search_info[name] = {k: info.get(k) for k in ("best_value", "best_number", "trials_complete",
                                                               "trials_pruned", "seeds", "objective", "commit",
                                                               "best_params")}
                bits = []
                pc = os.path.join(a.raw, "search", f"{src}-chosen.json")
                chosen = None
                if os.path.exists(pc):
                    with open(pc) as f:
                        chosen = json.load(f)
                    search_info[name].update({k: chosen.get(k) for k in ("chosen_number", "validation_value",
                                                                          "val_reach_seeds", "val_cart_seeds")})
                    if chosen.get("best_params"):
                        search_info[name]["best_params"] = chosen["best_params"]
                if chosen is not None:
                    bits.append(f"Optuna trial #{chosen['chosen_number']}, chosen on validation seeds (reaching "
                                f"{chosen.get('val_reach_seeds')}, cart-pole {chosen.get('val_cart_seeds')}: "
                                f"{chosen.get('validation_value', float('nan')):.4f}) among the best on training")
                elif info.get("best_number") is not None:
                    bits.append(f"Optuna trial #{info['best_number']}")
                if chosen is not None and chosen.get("training_value") is not None:
                    # the finalist's own training score; the search's best trial may be another
                    best = info.get("best_value")
                    bits.append(f"training score {chosen['training_value']:.4f}"
                                + (f" (the search's best {best:.4f}, #{info.get('best_number')})"
                                   if best is not None and info.get("best_number") != chosen.get("chosen_number")
                                   else ""))
                elif info.get("best_value") is not None:
                    bits.append(f"training score {info['best_value']:.4f}"
                                + ("" if info.get("objective") else " (the old AUC + final score)"))
                if info.get("trials_complete") is not None:
                    bits.append(f"{info['trials_complete']} complete, {info.get('trials_pruned', 0)} pruned")
                if info.get("seeds"):
                    bits.append(f"seeds {info['seeds']}")
                if bits:
                    what += " — " + ", ".join(bits)
                params = search_info[name].get("best_params")
                if name == CMAES_TUNED and params:
                    what += "; " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                             for k, v in sorted(params.items()))
        out.append(f"| {name} | {what} | {n} | `{opts}` |")
    out.append("")
    skipped = stamp.get("skipped", "")
    if skipped:
        out += [f"Not run (no search result): {', '.join(skipped.split())}.", ""]

    summary = {"stamp": {k: int(v) if v.isdigit() else v for k, v in stamp.items()}, "tabulated": a.tabulated or None,
               "seeds": {"first": seed_first, "count": nseeds},
               "methods": {name: {"kind": kind, "trials_per_update": int(n) if n.isdigit() else n, "options": opts,
                                  "search": search_info.get(name)} for name, kind, n, opts in methods},
               "tasks": {}, "goals": [], "goals_issue17": []}
    allruns, allstats = {}, {}
    for task in TASKS:
        R = ref[task]
        B = budget[task]
        thr = {lv: lv / 100 * R for lv in LEVELS}
        runs = {}
        for m in names:
            paths = [os.path.join(a.raw, f"{task}-{m}.s{s}.csv") for s in seeds]
            missing = [p for p in paths if not os.path.exists(p)]
            if missing:
                sys.exit(f"aggregate: {missing[0]} missing ({len(missing)} of {m}'s {task} runs)")
            runs[m] = [read(p) for p in paths]
            for key, suffix in (("R", ""), ("metric", "-metric")):
                n_rows = min(len(r[key]) for r in runs[m])
                with open(os.path.join(a.raw, f"{task}-{m}{suffix}.dat"), "w") as f:
                    for u in range(n_rows):
                        q1, md, q3 = np.percentile([r[key][u] for r in runs[m]], [25, 50, 75])
                        f.write(f"{int(runs[m][0]['trials'][u])} {q1:.6g} {md:.6g} {q3:.6g}\n")
        stats = {m: stats_of(runs[m], R, B, TABLE_BUDGETS[task]) for m in names}
        allruns[task], allstats[task] = runs, stats
        budgets = sorted(stats[names[0]]["at"]) if names else []
        d = stats.get(DEFAULT)
        if task == "reaching":
            mdesc = "hand (m), median; ≤ 5 cm, ≤ 2 cm"
        else:
            mdesc = f"upright (s), median; ≥ {UPRIGHT_GOAL_S} s"
        out += [f"## {task}", "", f"*{stamp_line}*", "",
                f"Reference return R* = **{R:.2f}** (`reference_returns.md`); 80 % = **{thr[80]:.1f}**, "
                f"90 % = **{thr[90]:.1f}**, 95 % = **{thr[95]:.1f}**. Budget {B} learning trials, {nseeds} seeds; "
                "medians over seeds. *at b*: the mean policy's return at the last row with trials ≤ b, median "
                "(% of R*). *sust.*: trials to a sustained threshold (first row after which the mean policy stays at "
                "or above it to the end; seeds reaching it / seeds). *stalled*: runs whose last "
                f"{STALL_WINDOW} trials gained < {STALL_GAIN * 100:g} % of R* (their final % of R* in brackets). "
                f"*worst*: the worst run at {B} trials, % of R*. p: two-sided Mann–Whitney U of the final return "
                f"against `{DEFAULT}`.", "",
                "| method | final return, median [q1, q3] | p | " + mdesc + " | "
                + " | ".join(f"at {b}" for b in budgets) + " | 80 % sust. | 90 % sust. | 95 % sust. | stalled | worst |",
                "| --- " * (9 + len(budgets)) + "|"]
        tsum = {"reference_return": R, "budget": B, "thresholds": {str(lv): thr[lv] for lv in LEVELS},
                "stall": {"window_trials": STALL_WINDOW, "min_gain_of_R": STALL_GAIN}, "methods": {}}
        for m in names:
            st = stats[m]
            fm = st["fmet"]
            if task == "reaching":
                met = f"{np.median(fm):.3g}; {sum(x <= 0.05 for x in fm)}/{len(fm)}, {sum(x <= 0.02 for x in fm)}/{len(fm)}"
            else:
                met = f"{np.median(fm):.3g}; {sum(x >= UPRIGHT_GOAL_S for x in fm)}/{len(fm)}"
            p_final = None if (m == DEFAULT or d is None) else pval(st["final"], d["final"])
            at_cells = []
            for b in budgets:
                md = float(np.median(st["at"][b]))
                at_cells.append(f"{md:.1f} ({md / R:.0%})")
            stalled = st["stalled"]
            scell = f"{len(stalled)}/{len(st['gain'])}"
            if stalled:
                fin = sorted(st["final"][i] / R for i in stalled)
                scell += " (" + ", ".join(f"{x:.0%}" for x in fin[:5]) + (", …" if len(fin) > 5 else "") + ")"
            sust = [fmt_med(st["sust"][lv]) for lv in LEVELS]
            fmed = float(np.median(st["final"]))
            out.append(f"| {m} | {fmt_quart(st['final'])} ({fmed / R:.1%}) | {fmt_p(p_final)} | {met} | "
                       + " | ".join(at_cells) + " | " + " | ".join(sust)
                       + f" | {scell} | {st['worst_at_B'] / R:.1%} |")
            fq = quart(st["final"])
            ms = {"final": {"median": fq[0], "q1": fq[1], "q3": fq[2], "median_of_R": fq[0] / R},
                  "final_trials": int(np.median(st["final_trials"])), "p_final_vs_iwpgpe": p_final,
                  "at_budget": {str(b): {"median": float(np.median(st["at"][b])),
                                         "median_of_R": float(np.median(st["at"][b])) / R,
                                         "min_of_R": float(np.nanmin(st["at"][b])) / R} for b in budgets},
                  "thresholds": {},
                  "stalled": {"count": len(stalled), "n": len(st["gain"]),
                              "final_of_R": [st["final"][i] / R for i in stalled]},
                  "worst_at_budget_of_R": st["worst_at_B"] / R,
                  "metric": {"name": runs[m][0]["metric_name"], "median_final": float(np.median(fm))}}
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

    goals = issue31_goals(allstats, budget, ref, nseeds)
    summary["goals"] = goals
    out += goal_table(f"Goals of issue 31 (`{DEFAULT}`, the library default; medians over the {nseeds} held-out seeds)",
                      stamp_line, goals,
                      "A goal at a budget beyond the run's, a trial goal on runs shorter than reaching "
                      f"{ISSUE31_BUDGET['reaching']} / cart-pole {ISSUE31_BUDGET['cart-pole']} trials, or a goal "
                      "against a method that was not run, is not measured. "
                      "A censored median (\"not reached (k/n)\") meets no trial goal; when only "
                      f"`{ON_POLICY}` is censored, its censored runs are counted at their last trial count, which "
                      "bounds the ratio from above.")
    goals17 = issue17_goals(allruns, budget, ref, nseeds)
    summary["goals_issue17"] = goals17
    out += goal_table("Goals of issue 17 (the same runs cut at reaching "
                      f"{min(ISSUE17_BUDGET['reaching'], budget['reaching'])}, cart-pole "
                      f"{min(ISSUE17_BUDGET['cart-pole'], budget['cart-pole'])} trials)", stamp_line, goals17,
                      "Each run cut at issue 17's budget (the runs are deterministic in their seed: a cut run is "
                      "the shorter run); sustained = to the end of the cut run. "
                      f"`{OLD_PGPE_TUNED}`, its on-policy comparison, is no longer run.")
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("\n".join(out) + "\n")
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(clean(summary), f, indent=1, allow_nan=False)
        f.write("\n")


def goal_table(title, stamp_line, goals, note):
    if not goals:
        return []
    mark = lambda g: ("**met**" if g["met"] else "**not met**") if g["met"] is not None else (
        "not measured" if g.get("measured") is False else "–")
    out = [f"## {title}", "", f"*{stamp_line}*", "", note, "", "| | goal | met | figure |", "| --- | --- | --- | --- |"]
    out += [f"| {g['id']} | {g['goal']} | {mark(g)} | {g['figure']} |" for g in goals]
    out.append("")
    return out


def make_goal(goals):
    def goal(gid, task, text, met, figure, value=None, target=None, measured=True):
        goals.append({"id": gid, "task": task, "goal": text, "met": None if met is None else bool(met),
                      "figure": figure, "value": value, "target": target, "measured": measured})
    return goal


def ratio_goal(goal, gid, task, lv, d, o, other, factor=0.5):
    """`DEFAULT`'s median trials to sustained lv % ≤ factor × `other`'s."""
    text = f"{task}: reuse pays — `{DEFAULT}`'s median trials to sustained {lv} % of R* ≤ {factor}× `{other}`'s"
    num, den = median_censored(d["sust"][lv])[0], median_censored(o["sust"][lv])[0]
    desc = f"{fmt_med(d['sust'][lv])} vs {fmt_med(o['sust'][lv])}"
    if not math.isfinite(num):
        who = f"`{DEFAULT}`" + (f" and `{other}`" if not math.isfinite(den) else "")
        goal(gid, task, text, False, desc + f" → censored ({who} not sustained at the median within the budget)",
             None, factor)
    elif not math.isfinite(den):
        T = int(np.median(o["final_trials"]))
        lower = median_censored([x if math.isfinite(x) else T for x in o["sust"][lv]])[0]
        bound = num / lower if lower > 0 else math.inf
        goal(gid, task, text, bound <= factor,
             desc + f" → ratio < {bound:.2f} (`{other}` censored: its median > {lower:g} trials)", bound, factor)
    else:
        r = num / den if den > 0 else (1.0 if num == 0 else math.inf)
        goal(gid, task, text, r <= factor, desc + f" → ratio {r:.2f}", r, factor)


def issue31_goals(allstats, budget, ref, nseeds):
    goals = []
    goal = make_goal(goals)

    def at_goal(gid, task, b, pct, worst=False):
        kind = "every run" if worst else "median"
        text = f"{task} at {b} trials: {kind} ≥ {pct} % of R*"
        d = allstats[task].get(DEFAULT)
        if d is None or b > budget[task]:
            goal(gid, task, text, None, f"not measured (budget {budget[task]} < {b})", None, pct, measured=False)
            return
        R = ref[task]
        vals = np.array(d["at"].get(b) or [math.nan])
        if worst:
            v = float(np.nanmin(vals)) / R
            goal(gid, task, text, v >= pct / 100, f"worst run {v:.1%} ({int(np.sum(vals / R >= pct / 100))}/"
                 f"{len(vals)} runs ≥ {pct} %)", v, pct / 100)
        else:
            v = float(np.median(vals)) / R
            q1, q3 = np.percentile(vals, [25, 75]) / R
            goal(gid, task, text, v >= pct / 100, f"median {v * R:.1f} = {v:.1%} [q1 {q1:.1%}, q3 {q3:.1%}]",
                 v, pct / 100)

    def short(task):
        """Why a trial goal is not measured on runs shorter than the issue's
        (sustained to the end of a shorter run is a weaker claim), or None."""
        if budget[task] < ISSUE31_BUDGET[task]:
            return f"not measured (runs of {budget[task]} trials, not {ISSUE31_BUDGET[task]})"
        return None

    def sust_goal(gid, task, lv, within):
        text = f"{task}: sustained {lv} % of R* within ≤ {within} trials (median)"
        d = allstats[task].get(DEFAULT)
        if d is None or short(task):
            goal(gid, task, text, None, short(task) or "not measured", None, within, measured=False)
            return
        m = median_censored(d["sust"][lv])[0]
        fig = f"{fmt_med(d['sust'][lv])}" + ("" if math.isfinite(m) else f" → censored (budget {budget[task]})")
        goal(gid, task, text, math.isfinite(m) and m <= within, fig, jnum(m), within)

    if DEFAULT in allstats["reaching"]:
        at_goal("1", "reaching", 2400, 85, worst=True)
        at_goal("2", "reaching", 2400, 96)
        d = allstats["reaching"][DEFAULT]
        text = f"reaching: 0/{nseeds} runs stalled (last {STALL_WINDOW} trials gain < {STALL_GAIN * 100:g} % of R*)"
        if short("reaching"):
            goal("3", "reaching", text, None, short("reaching"), None, 0, measured=False)
        else:
            k = len(d["stalled"])
            fin = ", ".join(f"{d['final'][i] / ref['reaching']:.1%}" for i in d["stalled"])
            # A run that has converged gains little too: the count is literal,
            # and how many of the stalled runs ended below 95 % of R* is said beside it.
            low = sum(1 for i in d["stalled"] if d["final"][i] < 0.95 * ref["reaching"])
            goal("3", "reaching", text, k == 0,
                 f"{k}/{len(d['gain'])} stalled" + (f" (final {fin}; {low} of them below 95 % of R*)" if k else ""),
                 k, 0)
        at_goal("4", "reaching", 600, 90)
        for gid, lv, within in (("5", 80, 330), ("6", 90, 600), ("7", 95, 900)):
            sust_goal(gid, "reaching", lv, within)
    if DEFAULT in allstats["cart-pole"]:
        at_goal("8", "cart-pole", 100, 57)
        at_goal("9", "cart-pole", 600, 90)
    for i, task in enumerate(TASKS):
        for j, lv in enumerate((80, 90)):
            gid = f"10{'abcd'[2 * i + j]}"
            d, o = allstats[task].get(DEFAULT), allstats[task].get(ON_POLICY)
            if d is None or o is None or short(task):
                goal(gid, task, f"{task}: reuse pays — `{DEFAULT}`'s median trials to sustained {lv} % of R* ≤ 0.5× "
                     f"`{ON_POLICY}`'s", None,
                     short(task) or f"not measured: `{ON_POLICY if o is None else DEFAULT}` was not run",
                     None, 0.5, measured=False)
                continue
            ratio_goal(goal, gid, task, lv, d, o, ON_POLICY)
    return goals


def issue17_goals(allruns, budget, ref, nseeds):
    """Issue 17's goals, on the runs cut at its budgets."""
    goals = []
    goal = make_goal(goals)
    cutstats = {}
    for task in TASKS:
        B = min(ISSUE17_BUDGET[task], budget[task])
        cutstats[task] = ({m: stats_of([cut(r, B) for r in rs], ref[task], B) for m, rs in allruns[task].items()},
                          B, {lv: lv / 100 * ref[task] for lv in LEVELS})
    stats, B, thr = cutstats["reaching"]
    d = stats.get(DEFAULT)
    if d is not None:
        s90 = median_censored(d["sust"][90])[0]
        goal("a", "reaching", "reaching: ≥ 90 % of R* sustained within ≤ 300 trials",
             math.isfinite(s90) and s90 <= 300, f"trials to sustained 90 % ({thr[90]:.1f}): {fmt_med(d['sust'][90])}",
             jnum(s90), 300)
        fin = float(np.median(d["final"]))
        goal("b", "reaching", f"reaching at {B} trials: median return ≥ 95 % of R*", fin >= thr[95],
             f"median {fin:.1f} ({fin / ref['reaching']:.1%} of R*)", fin, thr[95])
        hand = float(np.median(d["fmet"]))
        goal("b", "reaching", f"reaching at {B} trials: median hand distance ≤ 5 cm", hand <= 0.05, f"{hand:.3g} m",
             hand, 0.05)
        n2 = sum(x <= 0.02 for x in d["fmet"])
        goal("b", "reaching", f"reaching at {B} trials: hand ≤ 2 cm in at least half the seeds",
             2 * n2 >= len(d["fmet"]), f"{n2}/{len(d['fmet'])} seeds", n2, len(d["fmet"]) / 2)
    stats, B, thr = cutstats["cart-pole"]
    d = stats.get(DEFAULT)
    if d is not None:
        s90 = median_censored(d["sust"][90])[0]
        goal("c", "cart-pole", "cart-pole: ≥ 90 % of R* sustained within ≤ 60 trials",
             math.isfinite(s90) and s90 <= 60, f"trials to sustained 90 % ({thr[90]:.1f}): {fmt_med(d['sust'][90])}",
             jnum(s90), 60)
    for task in TASKS:
        goal("d", task, f"{task}: reuse pays — `{DEFAULT}` needs ≤ 0.5× the trials of `{OLD_PGPE_TUNED}` to sustain "
             "80 % of R*", None, f"not measured: `{OLD_PGPE_TUNED}` is no longer run (issue 31's goal 10 compares "
             f"against `{ON_POLICY}`)", None, 0.5, measured=False)
    for task in TASKS:
        stats, B, thr = cutstats[task]
        d, c = stats.get(DEFAULT), stats.get(CMAES_TUNED)
        text = (f"{task}: ahead of `{CMAES_TUNED}` in trials to sustained 80 % and 90 %, final return no worse "
                "(median ≥ its median)")
        if d is None or c is None:
            goal("e", task, text, None, f"not measured: `{CMAES_TUNED}` was not run", measured=False)
            continue
        ahead = all(median_censored(d["sust"][lv])[0] < median_censored(c["sust"][lv])[0] for lv in (80, 90))
        fd, fc = float(np.median(d["final"])), float(np.median(c["final"]))
        goal("e", task, text, ahead and fd >= fc,
             f"sustained 80 %: {fmt_med(d['sust'][80])} vs {fmt_med(c['sust'][80])}; 90 %: {fmt_med(d['sust'][90])} vs "
             f"{fmt_med(c['sust'][90])}; final {fd:.1f} vs {fc:.1f} (p {fmt_p(pval(d['final'], c['final']))})")
    for task in TASKS:  # f. the median curve reaches cmaes-tuned's final median within half the budget
        stats, B, thr = cutstats[task]
        d, c = stats.get(DEFAULT), stats.get(CMAES_TUNED)
        text = (f"{task}: `{DEFAULT}`'s median curve reaches `{CMAES_TUNED}`'s final median within ≤ half the budget "
                f"(≤ {B / 2:g} trials)")
        if d is None or c is None:
            goal("f", task, text, None, f"not measured: `{CMAES_TUNED}` was not run", measured=False)
            continue
        target = float(np.median(c["final"]))
        hit = [t for t, md in d["median_curve"] if md >= target]
        if hit:
            goal("f", task, text, hit[0] <= B / 2, f"{hit[0]} trials = {hit[0] / B:.2f}× the budget to reach "
                 f"{target:.1f}", hit[0] / B, 0.5)
        else:
            goal("f", task, text, False, f"not reached: the median curve stays below {target:.1f}", None, 0.5)
    for task in TASKS:  # g. collapse: runs ending below 80 % of their own best
        stats, B, thr = cutstats[task]
        d = stats.get(DEFAULT)
        if d is None:
            continue
        k = sum(x < 0.8 for x in d["end_over_best"])
        fig = (f"{k}/{len(d['end_over_best'])} runs end below 80 % of their own best "
               f"(worst end/best {min(d['end_over_best']):.2f})")
        if task == "reaching":
            goal("g", task, f"reaching: no collapse (0 of {nseeds} runs end below 80 % of their own best)", k == 0,
                 fig, k, 0)
        else:
            goal("g", task, "cart-pole: collapse count (reported, no goal)", None, fig, k, None)
    return goals


if __name__ == "__main__":
    main()
