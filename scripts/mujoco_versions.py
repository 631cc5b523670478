#!/usr/bin/env python3
"""MuJoCo 4.1.0 against 2.2.2: the figures of docs/performance.md's "MuJoCo 4, the default".

    scripts/mujoco_versions.py [OUT]   (default results/performance/mujoco4; scripts/mujoco_versions.sh writes it,
    the benchmarks of each sitting moved into a folder of their own)

The benchmarks: each run's rates and the 4.1.0 / 2.2.2 ratio of the runs made side by side,
their mean and range. The rerun's Table II agents (trained under 2.2.2): each seed's figures
under 2.2.2 (the rerun's own results) and 4.1.0 (nativeccd on, and off for FailureEnv's), and
4.1.0 - 2.2.2 paired by agent with a 95 % Student's t interval over the 3 seeds of an env.
"""
import json
import os
import sys

from ramp_pairs import interval

RERUN = "docs/results/rerun/data/results"
SEEDS = ("", "_seed2", "_seed3")


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except ValueError as e:
        print(f"{path}: not JSON ({e})", file=sys.stderr)
        sys.exit(2)


def benchmarks(out):
    keys = [("bench_learn", "train_fps", "[JT] CNN train fps"), ("bench_learn", "teacher_train_fps", "[T] train fps"),
            ("bench_learn", "env_steps_per_s", "[JT] env steps/s")]
    print("| figure (3 terrains, 2 threads) | 2.2.2 | 4.1.0 | 4.1.0 nativeccd off | 4.1.0 / 2.2.2, mean (median; range) | off / 2.2.2 |")
    print("|---|---|---|---|---|---|")
    for kind, key, label in keys:
        runs = {b: [load(f"{out}/{kind}_{b}_{r}.json") for r in (1, 2, 3)] for b in ("mj2", "mj4", "mj4_nativeccd_off")}
        if any(j is None for v in runs.values() for j in v):
            print(f"| {label} | (runs missing) |")
            continue
        rate = {b: [j[key] for j in v] for b, v in runs.items()}
        ratio = [a / b for a, b in zip(rate["mj4"], rate["mj2"])]
        off = [a / b for a, b in zip(rate["mj4_nativeccd_off"], rate["mj2"])]
        mean = lambda v: sum(v) / len(v)
        print(f"| {label} | {mean(rate['mj2']):.0f} | {mean(rate['mj4']):.0f} | {mean(rate['mj4_nativeccd_off']):.0f} | "
              f"{mean(ratio):.2f} ({sorted(ratio)[1]:.2f}; {min(ratio):.2f}-{max(ratio):.2f}) | {mean(off):.2f} |")
    for terrain in ("flat", "rough_slope"):
        runs = {b: [load(f"{out}/bench_env_{b}_{terrain}_{r}.json") for r in (1, 2, 3)] for b in ("mj2", "mj4")}
        if any(j is None for v in runs.values() for j in v):
            continue
        ratio = [a["env_steps_per_s"] / b["env_steps_per_s"] for a, b in zip(runs["mj4"], runs["mj2"])]
        raw = [a["raw_physics_steps_per_s"] / b["raw_physics_steps_per_s"] for a, b in zip(runs["mj4"], runs["mj2"])]
        print(f"| bench env {terrain}: env steps/s 4.1.0 / 2.2.2 | | | | {sum(ratio) / 3:.2f} ({min(ratio):.2f}-{max(ratio):.2f}) "
              f"| raw physics {sum(raw) / 3:.2f} |")


def figures(result, protocol):
    if result is None:
        return None
    a = result["terrains"]["all"]
    return {"return": a["mean_return"]} if protocol == "return" else {"walking": a["walking_avg"], "survival": a["survival_avg"]}


def agents(out):
    print()
    print("| env | protocol | figure | variant | 2.2.2 by seed | 4.1.0 by seed | 4.1.0 - 2.2.2, 95 % t over seeds |")
    print("|---|---|---|---|---|---|---|")
    for env in ("failure", "base"):
        for protocol in ("survival", "return"):
            for variant in ("nativeccd_on", "nativeccd_off"):
                if env == "base" and variant == "nativeccd_off":
                    continue
                old, new = [], []
                for s in SEEDS:
                    agent = f"{env}_jt_cnn_ramp_iterations_return0.1{s}"
                    o = figures(load(f"{RERUN}/{agent}.{protocol}.json"), protocol)
                    n = figures(load(f"{out}/{agent}.{protocol}.{variant}.json"), protocol)
                    if o and n:
                        old.append(o), new.append(n)
                if len(old) < 2:
                    print(f"| {env} | {protocol} | | {variant} | ({len(old)} of 3 seeds) | | |")
                    continue
                for figure in old[0]:
                    d = [n[figure] - o[figure] for o, n in zip(old, new)]
                    m, lo, hi = interval(d)
                    fmt = lambda v: ", ".join(f"{x[figure]:.2f}" for x in v)
                    print(f"| {env} | {protocol} | {figure} | {variant} | {fmt(old)} | {fmt(new)} | "
                          f"{m:+.2f} [{lo:+.2f}, {hi:+.2f}] |")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results/performance/mujoco4"
    if not os.path.isdir(out):
        print(f"mujoco_versions.py: no folder {out}", file=sys.stderr)
        sys.exit(2)
    # The benchmarks of each sitting (a folder of bench_*.json), then the agents.
    for sitting in sorted(d for d in os.listdir(out) if os.path.isdir(os.path.join(out, d))):
        print(f"\n{sitting}:\n")
        benchmarks(os.path.join(out, sitting))
    agents(out)


if __name__ == "__main__":
    main()
