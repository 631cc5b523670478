#!/usr/bin/env python3
"""The two ramps of [JT] CNN paired by env and seed, from a reproduction's results.

    scripts/ramp_pairs.py [RESULTS]   (default docs/results/rerun/data/results)

Each agent's return (return protocol, all terrains) over its own seed's [T] B; then the
fixed ramp (iterations) minus the budget ramp per pair, with a 95 % Student's t interval
over the pairs, per env and over both. Pairs with a missing result are named and left out.
"""
import json
import math
import os
import sys

# Student's t, two-sided 95 %, by degrees of freedom.
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def mean_return(results, agent):
    path = os.path.join(results, agent + ".return.json")
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            return json.load(f)["terrains"]["all"]["mean_return"]
    except (ValueError, KeyError, TypeError) as e:
        print(f"{path}: not a return protocol result ({e!r})", file=sys.stderr)
        sys.exit(2)


def interval(diffs):
    n = len(diffs)
    m = sum(diffs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in diffs) / (n - 1))
    h = T95[n - 1] * sd / math.sqrt(n)
    return m, m - h, m + h


def main():
    results = sys.argv[1] if len(sys.argv) > 1 else "docs/results/rerun/data/results"
    if not os.path.isdir(results):
        print(f"ramp_pairs.py: no results folder at {results}", file=sys.stderr)
        sys.exit(2)
    pairs = {}
    for env in ("failure", "base"):
        for seed in (1, 2, 3):
            suffix = "" if seed == 1 else f"_seed{seed}"
            teacher = mean_return(results, f"{env}_teacher{suffix}")
            budget = mean_return(results, f"{env}_jt_cnn_ramp_budget{suffix}")
            fixed = mean_return(results, f"{env}_jt_cnn_ramp_iterations{suffix}")
            if None in (teacher, budget, fixed):
                print(f"{env} seed {seed}: a result is missing")
                continue
            b, i = budget / teacher, fixed / teacher
            pairs.setdefault(env, []).append((b, i))
            print(f"{env} seed {seed}: [T] B {teacher:.2f}, budget ramp {b:.3f}, fixed ramp {i:.3f}, "
                  f"fixed - budget {i - b:+.3f}")
    for label, sel in [("FailureEnv", pairs.get("failure", [])), ("BaseEnv", pairs.get("base", [])),
                       ("both", pairs.get("failure", []) + pairs.get("base", []))]:
        if len(sel) < 2:
            continue
        m, lo, hi = interval([i - b for b, i in sel])
        print(f"{label}: {len(sel)} pairs, budget mean {sum(b for b, _ in sel) / len(sel):.3f}, "
              f"fixed mean {sum(i for _, i in sel) / len(sel):.3f}, fixed - budget {m:+.3f} [{lo:+.3f}, {hi:+.3f}]")


if __name__ == "__main__":
    main()
