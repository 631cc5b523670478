#!/usr/bin/env python3
"""The table from run.sh's results.jsonl: per network kind and thread count, the median over
the interleaved runs of each run's median samples/s, old and new, the ratio new/old and the
1.3x decision. Standard library only."""
import json
import statistics
import sys

MARGIN = 1.3


def main(path):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    headers = {r["label"]: r for r in rows if r["kind"] == "header"}
    runs = [r for r in rows if r["kind"] in ("teacher", "student")]
    loads = [r["uptime"] for r in rows if r["kind"] == "note"]
    old, new = headers["old"]["torch_version"], headers["new"]["torch_version"]
    print(f"old: LibTorch {old} (Debian), new: LibTorch {new} (PyPI wheel); "
          f"samples/s = minibatch samples over the update's epochs / wall s; medians over the interleaved runs (each run: the median of its timed updates)\n")
    print("| update | threads | old samples/s | new samples/s | new/old | best update old / new (ratio) | runs |")
    print("|---|---|---|---|---|---|---|")
    ratios = []
    for kind in ("teacher", "student"):
        for t in sorted({r["threads"] for r in runs}):
            a = [r for r in runs if r["kind"] == kind and r["threads"] == t and r["label"] == "old"]
            b = [r for r in runs if r["kind"] == kind and r["threads"] == t and r["label"] == "new"]
            if not a or not b:
                continue
            wa = statistics.median(r["median_samples_per_s"] for r in a)
            wb = statistics.median(r["median_samples_per_s"] for r in b)
            # The fastest single update of all runs: interference on a shared machine only slows.
            ba = max(x for r in a for x in r["samples_per_s"])
            bb = max(x for r in b for x in r["samples_per_s"])
            spread = lambda rs: "/".join(f"{r['median_samples_per_s'] / 1e3:.1f}" for r in rs) if len(rs) <= 4 else \
                f"runs {min(r['median_samples_per_s'] for r in rs) / 1e3:.1f}-{max(r['median_samples_per_s'] for r in rs) / 1e3:.1f}"
            ratios.append((kind, t, wb / wa))
            print(f"| {kind} | {t} | {wa / 1e3:.1f}k ({spread(a)}) | {wb / 1e3:.1f}k ({spread(b)}) | {wb / wa:.2f} | "
                  f"{ba / 1e3:.1f}k / {bb / 1e3:.1f}k ({bb / ba:.2f}) | {len(a)}+{len(b)} |")
    print()
    print("load (uptime) through the runs: " + "; ".join(dict.fromkeys(l.split("average: ")[-1] for l in loads)))
    adopt = all(r >= MARGIN for _, _, r in ratios)
    low = min(ratios, key=lambda x: x[2])
    print(f"\ndecision ({MARGIN}x rule, every row): " + ("adopt" if adopt else
          f"do not adopt (lowest: {low[0]} at {low[1]} thread(s), {low[2]:.2f}x)"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/tmp/libtorch_side_by_side/results.jsonl")
