#!/usr/bin/env python3
"""The peer table of docs/python.md from scripts/peer_rsl_rl.sh's runs: per run, the frames
and training seconds (checks not counted) until the deterministic check first passed
(>= 0.4 m/s, >= 90 % standing, failures off) and the last check's frames, training seconds,
return, velocity and survival.   scripts/peer_table.py [OUT]   (default runs/peer)"""
import glob
import json
import os
import statistics
import sys

PASS_VELOCITY, PASS_SURVIVAL = 0.4, 0.9  # ftquad/teacher.py's


def checks(path):
    """(frames, wall_s, check) of every line with a check: metrics.jsonl or check.jsonl."""
    with open(path) as f:
        lines = [json.loads(x) for x in f if x.strip()]
    return [(j["frames"], j["wall_s"], j["check"]) for j in lines if "check" in j]


def row(side, seed, points):
    first = next(((f, w) for f, w, c in points
                  if c["forward_velocity"] >= PASS_VELOCITY and c["survival"] >= PASS_SURVIVAL), None)
    frames, seconds, last = points[-1]
    return {"side": side, "seed": seed, "first_frames": first and first[0], "first_s": first and first[1],
            "final_frames": frames, "final_s": seconds, "return": last["mean_return"], "velocity": last["forward_velocity"],
            "survival": last["survival"]}


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "runs/peer"
    rows = []
    for side, name in (("ftquad train", "ftquad_*/metrics.jsonl"), ("rsl_rl", "rsl_rl_*/check.jsonl")):
        for path in sorted(glob.glob(os.path.join(out, name))):
            points = checks(path)
            if points:
                rows.append(row(side, os.path.basename(os.path.dirname(path)).split("_")[-1], points))
    print("| learner | seed | frames to first pass | training s to first pass | frames | training s | return | m/s | standing |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        first = (f"{r['first_frames']:,}", f"{r['first_s']:.0f}") if r["first_frames"] else ("not passed", "-")
        print(f"| {r['side']} | {r['seed']} | {first[0]} | {first[1]} | {r['final_frames']:,} | {r['final_s']:.0f} | {r['return']:.2f} | "
              f"{r['velocity']:.2f} | {r['survival']:.2f} |")
    for side in sorted({r["side"] for r in rows}):
        mine = [r for r in rows if r["side"] == side]
        passed = [r["first_frames"] for r in mine if r["first_frames"]]
        print(f"{side}: {len(passed)}/{len(mine)} passed; median frames to first pass "
              f"{statistics.median(passed) if passed else '-'}; median final return "
              f"{statistics.median(r['return'] for r in mine):.2f}")


if __name__ == "__main__":
    main()
