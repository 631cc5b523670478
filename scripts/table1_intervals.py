#!/usr/bin/env python3
"""The reading's Table I and budget figures with their intervals, from a reproduction's results.

    scripts/table1_intervals.py [RESULTS]   (default docs/results/rerun/data/results)

Every ratio is a return (return protocol, all terrains) over the mean of its env's [T] B
seeds (over [T] B/2 for [SS] B/2+B/2; over the [T] 16M seeds' mean at the same frames
for the budget series and its [SS] CNN 8M+8M), the teachers' mean taken as fixed. A cell
with several seeds gets Student's t interval over its seeds; the return criterion is paired
with the fixed ramp by env and seed, and the presets' [JT] set against [SS] B/2+B/2 and B+B
of its adaptor, and [SS] TCN B+B against CNN's, by Welch's interval over their seeds (its
Welch-Satterthwaite degrees of freedom as they come, not floored: the report's convention).
Missing results are named and left out. Per-seed ramp pairs over each seed's own teacher:
scripts/ramp_pairs.py.
"""
import math
import os
import sys

from intervals import welch
from ramp_pairs import interval, mean_return

SEEDS = ("", "_seed2", "_seed3")
ENVS = (("failure", "FailureEnv"), ("base", "BaseEnv"))


def returns(results, agent):
    found = [mean_return(results, agent + s) for s in SEEDS]
    return [r for r in found if r is not None]


def mean(values):
    return sum(values) / len(values) if values else None


def print_welch(label, a, b):
    """One line: `label`, then mean(a) - mean(b) with Welch's interval, when both have seeds to spare."""
    if len(a) > 1 and len(b) > 1:
        d, lo, hi = welch(a, b)
        print(f"  {label}, over [T] B: {d:+.3f} [{lo:+.3f}, {hi:+.3f}] (Welch over seeds)")


def describe(ratios):
    text = ", ".join(f"{r:.3f}" for r in ratios)
    if len(ratios) < 2:
        return text
    m, lo, hi = interval(ratios)
    return f"{m:.3f} [{lo:.3f}, {hi:.3f}] (seeds {text})"


def table1(results):
    for env, name in ENVS:
        teachers = returns(results, f"{env}_teacher")
        t = mean(teachers)
        if t is None:
            print(f"{name}: no [T] B result")
            continue
        print(f"{name}: [T] B {t:.3f} over {len(teachers)} seeds, lowest/best {min(teachers) / max(teachers):.3f}")
        cells = [("[JT] CNN, budget ramp", f"{env}_jt_cnn_ramp_budget"),
                 ("[JT] CNN, fixed ramp", f"{env}_jt_cnn_ramp_iterations"),
                 ("[JT] CNN, return criterion", f"{env}_jt_cnn_ramp_iterations_return0.1"),
                 ("[JT] TCN, return criterion", f"{env}_jt_tcn_ramp_iterations_return0.1"),
                 ("[SS] CNN B+B", f"{env}_ss_cnn"), ("[SS] TCN B+B", f"{env}_ss_tcn")]
        for label, agent in cells:
            r = returns(results, agent)
            print(f"  {label}: " + (describe([x / t for x in r]) if r else "missing"))
        halves = returns(results, f"{env}_teacher_half")
        if not halves:
            print("  [T] B/2: missing")
            continue
        half = mean(halves)
        print("  [T] B/2 / [T] B: " + describe([x / t for x in halves]))
        for label, agent in [("[SS] CNN B/2+B/2", f"{env}_ss_cnn_half"), ("[SS] TCN B/2+B/2", f"{env}_ss_tcn_half")]:
            r = returns(results, agent)
            print(f"  {label} / [T] B/2: " + (describe([x / half for x in r]) + " (over [T] B: " +
                                              describe([x / t for x in r]) + ")" if r else "missing"))
        def ratios(agent):
            return [x / t for x in returns(results, agent)]

        print_welch("[SS] TCN B+B - [SS] CNN B+B", ratios(f"{env}_ss_tcn"), ratios(f"{env}_ss_cnn"))
        for adaptor in ("cnn", "tcn"):
            jt = ratios(f"{env}_jt_{adaptor}_ramp_iterations_return0.1")
            for label, agent in [("B/2+B/2", f"{env}_ss_{adaptor}_half"), ("B+B", f"{env}_ss_{adaptor}")]:
                print_welch(f"[JT] {adaptor.upper()} (the presets' recipe) - [SS] {adaptor.upper()} {label}", jt,
                            ratios(agent))


def return_criterion_pairs(results):
    diffs = []
    for env, name in ENVS:
        t = mean(returns(results, f"{env}_teacher"))
        pairs = [(mean_return(results, f"{env}_jt_cnn_ramp_iterations_return0.1{s}"),
                  mean_return(results, f"{env}_jt_cnn_ramp_iterations{s}")) for s in SEEDS]
        if t is None or any(None in p for p in pairs):
            print(f"{name}: return criterion pairs incomplete")
            continue
        d = [(c - f) / t for c, f in pairs]
        diffs += d
        print(f"{name}: return criterion - fixed ramp: " + describe(d))
    if len(diffs) > 3:
        print("both envs: return criterion - fixed ramp: " + describe(diffs))


def budget_series(results):
    for point in ("_at_2M", "_at_4M", "_at_8M", ""):
        teachers = [mean_return(results, f"failure_teacher_16M{s}{point}") for s in SEEDS]
        jt = [mean_return(results, f"failure_jt_cnn_ramp_iterations_16M{s}{point}") for s in SEEDS]
        if None in teachers or None in jt:
            print(f"budget {point or '16M'}: a result is missing")
            continue
        t = mean(teachers)
        print(f"budget {point.strip('_at') or '16M'}: [T] {t:.3f}, [JT] / [T] " + describe([x / t for x in jt]))
    teachers = [mean_return(results, f"failure_teacher_16M{s}") for s in SEEDS]
    ss = mean_return(results, "failure_ss_cnn_16M_half")
    if ss is not None and None not in teachers:
        print(f"budget 16M: [SS] CNN 8M+8M / [T] {ss / mean(teachers):.3f}")


def main():
    results = sys.argv[1] if len(sys.argv) > 1 else "docs/results/rerun/data/results"
    if not os.path.isdir(results):
        print(f"table1_intervals.py: no results folder at {results}", file=sys.stderr)
        sys.exit(2)
    table1(results)
    return_criterion_pairs(results)
    budget_series(results)


if __name__ == "__main__":
    main()
