#!/usr/bin/env python3
"""Tables from run.sh's results.jsonl: steps/s medians per terrain and version, the ratio
new/old, the 1.3x decision, and the trajectory agreement. Standard library only."""
import json
import statistics
import sys


def scene_name(path):
    return path.rstrip("/").split("/")[-1]


def main(path):
    rows = [json.loads(line) for line in open(path) if line.strip()]
    notes = [r for r in rows if "note" in r]
    runs = [r for r in rows if "mujoco" in r]
    old = next(r["mujoco"] for r in runs if r["header"] < 300)
    new = next(r["mujoco"] for r in runs if r["header"] >= 300)
    terrains = list(dict.fromkeys(scene_name(r["scene"]) for r in runs))

    def pick(t, version, disable, perturb=0.0):
        return [r for r in runs if scene_name(r["scene"]) == t and r["mujoco"] == version and r["disableflags"] == disable
                and r["perturb_qvel"] == perturb]

    nativeccd_off = 1 << 17
    print(f"old: MuJoCo {old} (Debian), new: MuJoCo {new} (PyPI wheel); one thread, robot after robot; "
          "medians of the interleaved runs\n")
    print("| terrain | old steps/s | new steps/s | new/old | new, nativeccd off | its /old | old / new CPU-time steps/s | runs |")
    print("|---|---|---|---|---|---|---|---|")
    ratios = {}
    for t in terrains:
        a, b, c = pick(t, old, 0), pick(t, new, 0), pick(t, new, nativeccd_off)
        if not a or not b:
            continue
        wa, wb = statistics.median(r["steps_per_s_wall"] for r in a), statistics.median(r["steps_per_s_wall"] for r in b)
        ca, cb = statistics.median(r["steps_per_s_cpu"] for r in a), statistics.median(r["steps_per_s_cpu"] for r in b)
        wc = statistics.median(r["steps_per_s_wall"] for r in c) if c else float("nan")
        ratios[t] = wb / wa
        print(f"| {t} | {wa / 1e3:.1f}k | {wb / 1e3:.1f}k | {wb / wa:.2f} | {wc / 1e3:.1f}k | {wc / wa:.2f} | "
              f"{ca / 1e3:.1f}k / {cb / 1e3:.1f}k ({cb / ca:.2f}) | {len(a)}+{len(b)}+{len(c)} |")
    paper = [t for t in ratios if t != "flat"]
    if paper:
        worst = min(ratios[t] for t in paper)
        verdict = "meets" if worst >= 1.3 else "misses"
        print(f"\nLowest new/old on the terrains: {worst:.2f}: {verdict} the 1.3x rule.")

    print("\nTrajectory agreement with the reference (Debian's 2.2.2 stepping ftquad's own model), "
          "same start states and torques; trunk position difference median / max over the segments, "
          "largest joint-angle difference:\n")
    print("| terrain | run | t = 0.02 s | 0.1 s | 0.5 s | 1 s | trunk within 1 mm at 1 s |")
    print("|---|---|---|---|---|---|---|")
    for t in terrains:
        cases = [("old (must be 0)", pick(t, old, 0)), (f"new {new}", pick(t, new, 0)),
                 (f"new, nativeccd off", pick(t, new, nativeccd_off)),
                 ("chaos floor: old, qvel + 1e-9", pick(t, old, 0, 1e-9))]
        for label, rs in cases:
            if not rs:
                continue
            ag = rs[0]["agreement"]
            cells = [f"{a['trunk_pos_diff_m']['median']:.1e} / {a['trunk_pos_diff_m']['max']:.1e} m, "
                     f"{a['max_abs_joint_diff_rad']:.1e} rad" for a in ag]
            n = rs[0]["segments"]
            print(f"| {t} | {label} | " + " | ".join(cells) + f" | {ag[-1]['segments_trunk_within_1mm']}/{n} |")

    print("\nOther per-run figures (first run of each): mean contacts per step, mean solver iterations, "
          "warnings, heightfield vertex check (max |ray hit - elevation|):\n")
    print("| terrain | version | contacts | solver iterations | warnings | hfield check |")
    print("|---|---|---|---|---|---|")
    for t in terrains:
        for label, rs in [(old, pick(t, old, 0)), (new, pick(t, new, 0)), (f"{new} nativeccd off", pick(t, new, nativeccd_off))]:
            if rs:
                r = rs[0]
                hf = f"{r['hfield_vertex_max_err_m']:.1e} m over {r['hfield_vertex_rays']} rays" if r["hfield_vertex_rays"] else "plane"
                print(f"| {t} | {label} | {r['mean_contacts']:.3f} | {r['mean_solver_iterations']:.3f} | {r['warnings']} | {hf} |")

    print("\nLoad (uptime) during the run:\n")
    for n in notes:
        print(f"- {n['note']}: {n['uptime']}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/tmp/mujoco_side_by_side/results.jsonl")
