#!/usr/bin/python3
"""Ablations of a configuration on the TRAINING seeds, with search.py's
objective (the long-run score: the mean-policy return at reaching
300/600/1200/2400 and cart-pole 100/300/600 trials as fractions of R*; the
runs go to the last budget, a CSV row every max(1, 10 // N) updates): each
variant is the base flags with some flags replaced, run on both tasks and
every seed, and reported as the search's score, its part per task, the old
score (0.5 AUC + 0.5 final at reaching 600, cart-pole 100, on the same runs
cut there) and the median final return, beside the update diagnostics that
explain it (mean ‖Δη/τ‖, mean step cosine, the share of updates with more
than one inner step, the final median τ of the position gains, the mean ESS;
means over the CSV rows, i.e. every max(1, 10 // N)-th update).

  /usr/bin/python3 targets/host-sim/ablate.py --jobs 2 \\
      --base "" --variant "K=1:--inner-steps 1" --variant "no pairs:--no-symmetric --N 2"

--base "" is the library default; a variant's flags replace the base's
flags of the same name (a switch replaces its opposite: --symmetric and
--no-symmetric, ...). Output: a Markdown table on stdout.
"""
import argparse
import os
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import search  # noqa: E402

def negations(binary=None):
    """Every on/off switch of the learner and its negation, read from
    `iwpgpe-host-sim --help` (a BOOL row of the schema prints
    "--flag | --flag-off"): a new switch needs no edit here."""
    import re
    import subprocess
    text = subprocess.run([binary or search.BIN, "--help"], capture_output=True, text=True, check=True).stdout
    out = {}
    for a, b in re.findall(r"^\s+(--[a-z0-9-]+) \| (--[a-z0-9-]+)\s", text, re.M):
        out[a], out[b] = b, a
    return out


NEGATIONS = negations() if os.path.exists(search.BIN) else {}
SWITCHES = set(NEGATIONS)


def parse(flags):
    """flags → ordered dict flag → value (None for switches)."""
    out, toks, i = {}, shlex.split(flags), 0
    while i < len(toks):
        t = toks[i]
        if t in SWITCHES:
            out.pop(NEGATIONS[t], None)
            out[t] = None
            i += 1
        else:
            out[t] = toks[i + 1]
            i += 2
    return out


def merge(base, extra):
    d = parse(base)
    for k, v in parse(extra).items():
        if k in SWITCHES:
            d.pop(NEGATIONS[k], None)
        d[k] = v
    toks = []
    for k, v in d.items():
        toks += [k] if v is None else [k, v]
    return toks


def n_of(flags):
    out = subprocess.run([search.BIN, "--print-config"] + flags, check=True, capture_output=True, text=True).stdout
    return int(dict(l.split(" ", 1) for l in out.splitlines())["samples_per_update"])


def one(task, seed, flags, n):
    cmd = search.host_sim_cmd(task, seed, flags, n)
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    lines = p.stdout.strip().splitlines()
    head = lines[0].split(",")
    def num(x):
        try:
            return float(x)
        except ValueError:
            return np.nan  # update_status
    rows = np.array([[num(x) for x in l.split(",")] for l in lines[1:]])
    col = {h: i for i, h in enumerate(head)}
    trials, R = rows[:, col["trials"]], rows[:, col["mean_policy_return"]]
    upd = rows[1:]
    return {"score": search.seed_component((trials, R), task),
            "old": search.run_score(trials, R, task),
            "final": R[-1],
            "zn": np.nanmean(upd[:, col["step_z_norm"]]),
            "cos": np.nanmean(upd[:, col["step_cosine"]]),
            "inner": np.nanmean(upd[:, col["inner_steps"]] > 1),
            "ess": np.nanmean(upd[:, col["ess"]]),
            "tau_pos": rows[-1, col["median_tau_position"]]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", default="", help="host-sim flags of the base configuration")
    ap.add_argument("--variant", action="append", default=[], help="NAME:FLAGS (replacing the base's)")
    ap.add_argument("--reach-seeds", default=search.REACH_SEEDS)
    ap.add_argument("--cart-seeds", default=search.CART_SEEDS)
    ap.add_argument("--seeds", default=None, help="the same seeds for both tasks (overrides both)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bin", default=search.BIN)
    a = ap.parse_args()
    if a.seeds:
        a.reach_seeds = a.cart_seeds = a.seeds
    search.BIN = a.bin
    variants = [("base", merge(a.base, ""))] + [(v.split(":", 1)[0], merge(a.base, v.split(":", 1)[1]))
                                                 for v in a.variant]
    seeds = {"reaching": search.seeds(a.reach_seeds), "cart-pole": search.seeds(a.cart_seeds)}
    print(f"Training seeds: reaching {a.reach_seeds}, cart-pole {a.cart_seeds}; base flags: "
          f"`{a.base or '(the library default)'}`\n")
    print("| variant | score | old score | reaching score | reaching final (median) | cart-pole score "
          "| cart-pole final (median) | mean ‖Δη/τ‖ | mean cos | updates with inner steps | mean ESS "
          "| final median τ (positions, reaching) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with ThreadPoolExecutor(a.jobs) as pool:
        for name, flags in variants:
            n = n_of(flags)
            jobs = {(t, s): pool.submit(one, t, s, flags, n) for t in search.TASKS for s in seeds[t]}
            r = {k: f.result() for k, f in jobs.items()}
            per = {t: [r[(t, s)] for s in seeds[t]] for t in search.TASKS}
            sc = {t: np.mean([x["score"] for x in per[t]]) for t in search.TASKS}
            old = np.mean([x["old"] for t in search.TASKS for x in per[t]])
            fin = {t: np.median([x["final"] for x in per[t]]) for t in search.TASKS}
            rr = per["reaching"]
            print(f"| {name} | {np.mean(list(sc.values())):.4f} | {old:.4f} | {sc['reaching']:.4f} | {fin['reaching']:.1f} | "
                  f"{sc['cart-pole']:.4f} | {fin['cart-pole']:.1f} | {np.mean([x['zn'] for x in rr]):.3g} | "
                  f"{np.mean([x['cos'] for x in rr]):.2f} | {np.mean([x['inner'] for x in rr]):.0%} | "
                  f"{np.mean([x['ess'] for x in rr]):.3g} | {np.median([x['tau_pos'] for x in rr]):.3g} |", flush=True)


if __name__ == "__main__":
    main()
