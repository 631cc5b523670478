#!/usr/bin/env python3
"""The figures of docs/results/gap.md, the student's gap study, from its result files.

    scripts/gap_reading.py [--svg DIR]   (run from the repository's root)

Reads the 2026-12-17 rerun's results (docs/results/rerun/data/results) and the study's own
(docs/results/gap/data/results: scripts/gap_study.sh and scripts/gap_train.sh write them)
and the closers' (docs/results/gap/closers: scripts/gap_closers.sh, MuJoCo 4.x, their own
[T] B), and prints the page's tables in Markdown. Every ratio is a return (return protocol, all
terrains) over the mean of its env's three [T] B seeds, the teachers' mean taken as fixed,
as the rerun's page divides; a cell gets Student's t 95 % interval over its three seeds,
and a difference between two recipes Welch's (its degrees of freedom as they come, not
floored). The detection latencies pool the robots of an env's three seeds. With --svg, also
draws the failure coordinate around the failure, one robot's z and z_hat there, and the
ratio against the budget into DIR.
A missing result is named and its cell left "pending".
"""
import json
import math
import os
import sys

from intervals import mean, seed_interval, t_975, welch

RERUN = "docs/results/rerun/data/results"
GAP = "docs/results/gap/data/results"
CLOSERS = "docs/results/gap/closers"
SERIES = "docs/results/gap/budget"  # scripts/gap_budget.sh: [T] and a [JT] recipe to 32M
SEEDS = ("", "_seed2", "_seed3")
ENVS = (("failure", "FailureEnv"), ("base", "BaseEnv"))
missing = []


def load(path):
    if not os.path.exists(path):
        missing.append(path)
        return None
    try:
        with open(path) as f:
            return json.load(f)
    except ValueError as e:
        print(f"{path}: not JSON ({e})", file=sys.stderr)
        sys.exit(2)


# The return protocol's keys: the agent's return, and a [JT] checkpoint's own mu + pi's.
RETURN, OWN_RETURN = ("terrains", "all", "mean_return"), ("terrains", "all", "teacher_return")


def by_seed(folder, stem, key=RETURN):
    """One value per seed of SEEDS, None where its result is missing."""
    out = []
    for s in SEEDS:
        j = load(f"{folder}/{stem.format(s=s)}.json")
        if j is not None:
            for k in key:
                j = j[k]
        out.append(j)
    return out


def seeds_of(folder, stem, key=RETURN):
    return [v for v in by_seed(folder, stem, key) if v is not None]


def paired_differences(a, b, over):
    """(a - b) / over for each seed that both have (the same checkpoint or teacher, the same episodes)."""
    return [(x - y) / over for x, y in zip(a, b) if x is not None and y is not None]


def paired(a, b, over):
    """a - b paired by seed, with Student's t over the seeds."""
    d = paired_differences(a, b, over)
    if not d:
        return "pending"
    m, lo, hi = seed_interval(d)
    return f"{m:+.3f} [{lo:+.3f}, {hi:+.3f}]" if lo is not None else f"{m:+.3f} (1 seed)"


def cell(values, over):
    if not values:
        return "pending"
    m, lo, hi = seed_interval([v / over for v in values])
    seeds = f"{len(values)} seed" + ("s" if len(values) > 1 else "")
    return f"{m:.3f} [{lo:.3f}, {hi:.3f}]" if lo is not None else f"{m:.3f} ({seeds})"


def seeds_needed(a, b, over, effect=0.1):
    """How many seeds a paired comparison needs to tell a difference of EFFECT (of [T] B) from 0
    at 80 % power and 5 % two-sided, at the spread of the paired differences seen (the normal
    approximation: n = ((z_0.975 + z_0.8) sd / effect)^2); None below two pairs."""
    d = paired_differences(a, b, over)
    if len(d) < 2:
        return None
    sd = math.sqrt(sum((x - mean(d)) ** 2 for x in d) / (len(d) - 1))
    return math.ceil(((1.959964 + 0.841621) * sd / effect) ** 2)


def difference(a, b, over):
    if len(a) < 2 or len(b) < 2:
        return "pending"
    d, lo, hi = welch([x / over for x in a], [x / over for x in b])
    return f"{d:+.3f} [{lo:+.3f}, {hi:+.3f}]"


def decomposition():
    print("| env | [T] B | [T] B, flat height map | blind [T] B | [JT] CNN | [JT] CNN, true failure | "
          "the [JT] checkpoint's own mu + pi |")
    print("|---|---|---|---|---|---|---|")
    rows = {}
    for env, name in ENVS:
        teacher = seeds_of(RERUN, env + "_teacher{s}.return")
        if not teacher:
            print(f"| {name} | pending |")
            continue
        over = mean(teacher)
        jt_stem = env + "_jt_cnn_ramp_iterations_return0.1{s}.return"
        pairs = {"flat": paired(by_seed(RERUN, env + "_teacher{s}.return"),
                                by_seed(GAP, env + "_teacher{s}.flat_heights.return"), over),
                 "true": paired(by_seed(GAP, env + "_jt{s}.true_failure.return"), by_seed(RERUN, jt_stem), over)
                 if env == "failure" else "0 (no failures)"}
        r = {"teacher": teacher,
             "flat": seeds_of(GAP, env + "_teacher{s}.flat_heights.return"),
             "blind": seeds_of(GAP, env + "_teacher_blind{s}.return"),
             "jt": seeds_of(RERUN, jt_stem),
             "true": seeds_of(GAP, env + "_jt{s}.true_failure.return") if env == "failure" else [],
             "own": seeds_of(RERUN, jt_stem, OWN_RETURN)}
        rows[env] = (r, over, pairs)
        true_cell = cell(r["true"], over) if env == "failure" else "= [JT] CNN (no failures)"
        print(f"| {name} | {cell(r['teacher'], over)} | {cell(r['flat'], over)} | {cell(r['blind'], over)} | "
              f"{cell(r['jt'], over)} | {true_cell} | {cell(r['own'], over)} |")
    print()
    print("| env | what the flat height map costs [T] B (paired by seed) | failure detection: true failure - [JT] "
          "(paired by seed) | blind [T] B - [JT] (Welch: what the student's information allows and it does not reach) |")
    print("|---|---|---|---|")
    for env, name in ENVS:
        if env not in rows:
            continue
        r, over, pairs = rows[env]
        print(f"| {name} | {pairs['flat']} | {pairs['true']} | {difference(r['blind'], r['jt'], over)} |")


def quartiles(values):
    """Percentiles 25, 50, 75 with linear interpolation; undetected (inf) beyond every latency."""
    v = sorted(values)
    out = []
    for p in (25, 50, 75):
        k = (len(v) - 1) * p / 100
        lo, hi = math.floor(k), math.ceil(k)
        x = v[lo] + (v[hi] - v[lo]) * (k - lo) if math.isfinite(v[hi]) else (v[lo] if lo == k else math.inf)
        out.append(x)
    return out


def fmt_latency(q):
    return ", ".join("not reached" if not math.isfinite(x) else f"{x:.2f}" for x in q)


def latencies():
    print("| env | robots | detected within 3 s | within 1 s | false alarms in the second before | "
          "latency quartiles, s (25 %, median, 75 %) | by joint type: median latency, s (hip, thigh, calf) |")
    print("|---|---|---|---|---|---|---|")
    pooled = {}
    for env, name in ENVS:
        robots, alarms = [], []
        for s in SEEDS:
            j = load(f"{GAP}/{env}_jt{s}.latent.json")
            if j is not None:
                robots += [(math.inf if l is None else l, joint)
                           for l, joint in zip(j["per_robot"]["latency_s"], j["per_robot"]["joint"])]
                alarms.append((j["terrains"]["all"]["false_alarms"], j["terrains"]["all"]["robots"]))
        if not robots:
            print(f"| {name} | pending |")
            continue
        pooled[env] = robots
        detected = sum(math.isfinite(l) for l, _ in robots) / len(robots)
        within_1 = sum(l <= 1.0 for l, _ in robots) / len(robots)
        false_alarms = sum(a * n for a, n in alarms) / sum(n for _, n in alarms)
        by_type = [fmt_latency(quartiles([l for l, joint in robots if joint.endswith(t)])[1:2])
                   for t in ("hip", "thigh", "calf")]
        print(f"| {name} | {len(robots)} | {100 * detected:.1f} % | {100 * within_1:.1f} % | {100 * false_alarms:.1f} % | "
              f"{fmt_latency(quartiles([l for l, _ in robots]))} | {', '.join(by_type)} |")
    return pooled


def latent_errors():
    print("| env | terrain | (z - z_hat)^2 summed over the 8 dimensions, before the failure | after | "
          "the largest dimension's share after |")
    print("|---|---|---|---|---|")
    for env, name in ENVS:
        for terrain in ("smooth_slope", "rough_slope", "discrete", "all"):
            before, after = [], []
            for s in SEEDS:
                j = load(f"{GAP}/{env}_jt{s}.latent.json")
                if j is not None:
                    row = j["terrains"][terrain]
                    before.append(row["z_error_before"]), after.append(row["z_error_after"])
            if not before:
                continue
            b = [mean([x[k] for x in before]) for k in range(len(before[0]))]
            a = [mean([x[k] for x in after]) for k in range(len(after[0]))]
            print(f"| {name} | {terrain} | {sum(b):.3f} | {sum(a):.3f} | {max(a) / sum(a):.2f} |")


def ss_rollouts():
    print("| [SS] CNN B/2+B/2, FailureEnv | over [T] B/2 (its own teacher's budget) | over [T] B (Table I) |")
    print("|---|---|---|")
    half = seeds_of(RERUN, "failure_teacher_half{s}.return")
    full = seeds_of(RERUN, "failure_teacher{s}.return")
    ours = seeds_of(RERUN, "failure_ss_cnn_half{s}.return")
    bc = seeds_of(GAP, "failure_ss_cnn_half_teacher_rollouts{s}.return")
    if not half or not full:
        return
    for label, v in (("phase 2 on the student's rollouts (ours, RMA's)", ours),
                     ("phase 2 on the teacher's rollouts (behaviour cloning)", bc)):
        print(f"| {label} | {cell(v, mean(half))} | {cell(v, mean(full))} |")
    print(f"| teacher's rollouts - student's | {difference(bc, ours, mean(half))} | |")


def budget_series():
    """The rerun's 16M series: each run's held-out return at 2, 4, 8 and 16M beside its training
    curve's mean reward (the episodes that ended, whole penalties) over the million frames up to
    each point. The rerun kept slim curves (frames, reward, velocity, alpha, beta)."""
    points = ((2, "_at_2M"), (4, "_at_4M"), (8, "_at_8M"), (12, None), (16, ""))
    print("| run | seed | held-out return at 2 / 4 / 8 / 16M | training reward over the last 1M frames before 2 / 4 / 8 / "
          "12 / 16M | 8 -> 16M: return, training reward |")
    print("|---|---|---|---|---|")
    curves = os.path.join(os.path.dirname(RERUN), "curves")
    for stem, label in (("failure_teacher_16M", "[T] 16M"),
                        ("failure_jt_cnn_ramp_iterations_16M", "[JT] CNN 16M (fixed ramp)")):
        for i, s in enumerate(SEEDS):
            held = []
            for _, at in points:
                j = load(f"{RERUN}/{stem}{s}{at}.return.json") if at is not None else None
                held.append(None if j is None else j["terrains"]["all"]["mean_return"])
            path = f"{curves}/{stem}{s}.jsonl"
            if not os.path.exists(path):
                missing.append(path)
                continue
            rows = [json.loads(line) for line in open(path)]
            train = [mean([r["mean_reward"] for r in rows if (m - 1) * 1e6 < r["frames"] <= m * 1e6])
                     for m, _ in points]
            shown = " / ".join(f"{v:.2f}" for v in held if v is not None)
            print(f"| {label} | {i + 1} | {shown} | {' / '.join(f'{v:.2f}' for v in train)} | "
                  f"{held[4] - held[2]:+.2f}, {train[4] - train[2]:+.2f} |")


# The closers' recipes (scripts/gap_closers.sh's run names without the env's prefix), each
# against the rerun's recipe.
RECIPES = (("_jt_cnn", "[JT] CNN, the rerun's recipe"),
           ("_jt_cnn_regularized", "regularized online adaptation (weight 0 -> 0.1)"),
           ("_jt_cnn_phi_clip", "phi's gradient clipped apart"),
           ("_jt_cnn_dagger", "DAgger inside [JT], every 20 iterations"),
           ("_jt_cnn_kl_guard", "the hand-over's KL guard (kl_stop 0.05)"),
           ("_jt_cnn_from_teacher", "[JT] B/2 from a trained [T] B/2 (the public reproduction's)"),
           ("_ss_cnn_half", "[SS] CNN B/2+B/2 from the same [T] B/2"))


def hand_over(stem):
    """The largest update KL (and KL after the first step, kl_first) in the 20 iterations from the
    first with alpha > 0, and in the 20 before it, over the seeds' curves; None without a hand-over."""
    before, after = [], []
    for s in SEEDS:
        path = f"{CLOSERS}/curves/{stem}{s}.jsonl"
        if not os.path.exists(path):
            continue
        rows = [json.loads(line) for line in open(path)]
        start = next((i for i, r in enumerate(rows) if r.get("alpha", 0) > 0 and r.get("phase") != "adaptation"), None)
        if start is None or start == 0:
            continue
        for out, part in ((before, rows[max(0, start - 20):start]), (after, rows[start:start + 20])):
            out.append((max(r["kl"] for r in part), max(r["kl_first"] for r in part)))
    if not after:
        return None
    return tuple(f"{max(k for k, _ in x):.4f} ({max(f for _, f in x):.4f})" for x in (before, after))


def closers(env):
    """Table I's ratio of each closer in ENV (its return over the closers' own [T] B mean, the
    same build and seeds) and Welch against the rerun's recipe; the hand-over's KL from the
    curves. In BaseEnv, only the recipes that ran there (the best closer's check)."""
    results = f"{CLOSERS}/results"
    teacher = seeds_of(results, env + "_teacher{s}.return")
    if not teacher:
        print("(pending: the closers' [T] B)")
        return
    over = mean(teacher)
    print(f"[T] B (MuJoCo 4.1.0, the closers' own): {' / '.join(f'{v:.2f}' for v in teacher)}\n")
    print("| recipe | returns by seed | ratio to [T] B | minus the rerun's recipe (Welch) | the same, paired by seed | "
          "hand-over: largest update KL (after the first step), 20 iterations before / after alpha starts |")
    print("|---|---|---|---|---|---|")
    preset = env + "_jt_cnn"
    base_by_seed = by_seed(results, preset + "{s}.return")
    base = [x for x in base_by_seed if x is not None]
    needed = []
    for suffix, label in RECIPES:
        stem = env + suffix
        if env != "failure" and not any(os.path.exists(f"{results}/{stem}{s}.return.json") for s in SEEDS):
            continue
        v_by_seed = by_seed(results, stem + "{s}.return")
        v = [x for x in v_by_seed if x is not None]
        kl = hand_over(stem)
        pair = paired(v_by_seed, base_by_seed, over)
        n = seeds_needed(v_by_seed, base_by_seed, over)
        if stem != preset and suffix != "_ss_cnn_half" and n is not None:
            needed.append(f"{label} {n}")
        print(f"| {label} | {' / '.join(f'{x:.2f}' for x in v) or 'pending'} | {cell(v, over)} | "
              f"{'' if stem == preset else difference(v, base, over)} | "
              f"{'' if stem == preset else pair} | "
              f"{'-' if kl is None else f'{kl[0]} / {kl[1]}'} |")
    if needed:
        print(f"\nSeeds a paired comparison with the rerun's recipe needs to tell +0.1 of [T] B from 0 (80 % power, "
              f"5 % two-sided, at the spread of the differences seen): {'; '.join(needed)}")
    if env != "failure":
        return
    half = seeds_of(results, "failure_teacher_half{s}.return")
    jt, ss = (by_seed(results, n + "{s}.return") for n in ("failure_jt_cnn_from_teacher", "failure_ss_cnn_half"))
    welch_cell = difference([x for x in jt if x is not None], [x for x in ss if x is not None], over)
    print(f"\n[T] B/2: {' / '.join(f'{x:.2f}' for x in half) or 'pending'}; [JT] from it minus [SS] from it, over "
          f"[T] B: {welch_cell} (Welch), {paired(jt, ss, over)} (paired by seed)")
    print(f"\nThe terrain level at 2M (before any hand-over) against the return at 4M, the [JT] runs from "
          f"scratch: {curriculum_and_return()}")


def curriculum_and_return():
    """Pearson's r between a FailureEnv [JT] run's terrain level before any hand-over (its mean over
    the curve's last 0.1M frames up to 2M) and its return at 4M, over the closers' runs from
    scratch (the KL guard's left out: it repeats the rerun's recipe's run until it first fires), with
    the two-sided 5 % threshold of r at that many runs."""
    level, ret = [], []
    from_scratch = [x for x, _ in RECIPES if x not in ("_jt_cnn_kl_guard", "_jt_cnn_from_teacher", "_ss_cnn_half")]
    for suffix in from_scratch:
        for s in SEEDS:
            curve, result = f"{CLOSERS}/curves/failure{suffix}{s}.jsonl", f"{CLOSERS}/results/failure{suffix}{s}.return"
            j = load(result + ".json")
            if j is None or not os.path.exists(curve):
                continue
            window = [r["terrain_level"] for r in map(json.loads, open(curve)) if 1.9e6 < r["frames"] <= 2e6]
            level.append(mean(window))
            ret.append(j["terrains"]["all"]["mean_return"])
    n = len(level)
    if n < 3:
        return "pending"
    ml, mr = mean(level), mean(ret)
    cov = sum((a - ml) * (b - mr) for a, b in zip(level, ret))
    r = cov / math.sqrt(sum((a - ml) ** 2 for a in level) * sum((b - mr) ** 2 for b in ret))
    t = t_975(n - 2)
    return f"r = {r:.2f} over {n} runs (the 5 % threshold at {n} runs: {t / math.sqrt(n - 2 + t * t):.2f})"


SERIES_POINTS = (("_at_4M", 4), ("_at_8M", 8), ("_at_16M", 16), ("", 32))


def series_stems(jt_only=False):
    """The 32M series' run names (without _32M), from its result files."""
    results = f"{SERIES}/results"
    names = os.listdir(results) if os.path.isdir(results) else []
    return sorted({f.split("_32M")[0] for f in names if "_32M" in f and ("_jt_" in f or not jt_only)})


def budget_points():
    """(frames, ratio, seeds' interval or None, seeds, source): [JT] CNN over [T] at the same budget, FailureEnv."""
    pts = []

    def point(frames, folder, jt_stem, t_stem, source):
        jt, t = seeds_of(folder, jt_stem), seeds_of(folder, t_stem)
        if jt and t:
            pts.append((frames, *seed_interval([v / mean(t) for v in jt]), len(jt), source))

    for m, at in ((2, "_at_2M"), (4, "_at_4M"), (8, "_at_8M"), (16, "")):
        point(m * 1e6, RERUN, "failure_jt_cnn_ramp_iterations_16M{s}" + at + ".return",
              "failure_teacher_16M{s}" + at + ".return", "rerun, 2.2.2, the 16M series")
    point(4e6, RERUN, "failure_jt_cnn_ramp_iterations_return0.1{s}.return", "failure_teacher{s}.return",
          "rerun, 2.2.2, the return criterion")
    point(4e6, f"{CLOSERS}/results", "failure_jt_cnn{s}.return", "failure_teacher{s}.return",
          "closers, 4.1.0, the rerun's recipe")
    for stem in series_stems(jt_only=True):
        for at, m in SERIES_POINTS:
            point(m * 1e6, f"{SERIES}/results", stem + "_32M{s}" + at + ".return",
                  "failure_teacher_32M{s}" + at + ".return", f"32M series, 4.1.0, {stem}")
    return pts


def svg_budget(path):
    """[JT] CNN's ratio to [T] against the budget (log frames): ours with their seed intervals,
    the paper's (600M, return) and the public reproduction's (about 3 billion, survival matched)."""
    w, h, left, top, right, bottom = 560, 320, 50, 20, 20, 45
    f0, f1, r0, r1 = 1e6, 1e10, 0.0, 1.2
    X = lambda f: left + (math.log10(f) - math.log10(f0)) / (math.log10(f1) - math.log10(f0)) * (w - left - right)
    Y = lambda r: top + (r1 - r) / (r1 - r0) * (h - top - bottom)
    colours = {"rerun, 2.2.2, the 16M series": "#1f77b4", "rerun, 2.2.2, the return criterion": "#2ca02c",
               "closers, 4.1.0, the rerun's recipe": "#ff7f0e"}
    points = budget_points()
    for *_, src in points:
        colours.setdefault(src, "#9467bd")
    body = [f'<rect x="{X(f0):.1f}" y="{Y(1.0):.1f}" width="{X(f1) - X(f0):.1f}" height="{Y(0.85) - Y(1.0):.1f}" '
            f'fill="#eee"/>',
            f'<line x1="{X(f0)}" y1="{Y(0.85):.1f}" x2="{X(f1)}" y2="{Y(0.85):.1f}" stroke="#999" stroke-dasharray="3,3"/>']
    series, seeds = {}, {}
    for f, m, lo, hi, n, src in points:
        series.setdefault(src, []).append((f, m))
        seeds[src] = n
        x = X(f) + (4 if "closers" in src else -4 if "criterion" in src else 8 if "32M" in src else 0)
        if lo is not None:
            body.append(f'<line x1="{x:.1f}" y1="{Y(hi):.1f}" x2="{x:.1f}" y2="{Y(lo):.1f}" stroke="{colours[src]}"/>')
        body.append(f'<circle cx="{x:.1f}" cy="{Y(m):.1f}" r="3.5" fill="{colours[src]}"/>')
    for src, pts in series.items():
        if len(pts) > 1:
            line = " ".join(f"{X(f):.1f},{Y(m):.1f}" for f, m in pts)
            body.append(f'<polyline fill="none" stroke="{colours[src]}" points="{line}"/>')
    body += [f'<rect x="{X(6e8) - 4:.1f}" y="{Y(0.97) - 4:.1f}" width="8" height="8" fill="#333"/>',
             f'<text x="{X(6e8) - 8:.1f}" y="{Y(0.97) - 8:.1f}" font-size="11" text-anchor="end">the paper, 600M: 0.97</text>',
             f'<polygon points="{X(3e9):.1f},{Y(1.0) - 6:.1f} {X(3e9) - 5:.1f},{Y(1.0) + 4:.1f} {X(3e9) + 5:.1f},'
             f'{Y(1.0) + 4:.1f}" fill="none" stroke="#333"/>',
             f'<text x="{X(3e9) + 4:.1f}" y="{Y(1.0) + 18:.1f}" font-size="11" text-anchor="middle">public '
             f'reproduction, ~3B:</text>',
             f'<text x="{X(3e9) + 4:.1f}" y="{Y(1.0) + 31:.1f}" font-size="11" text-anchor="middle">survival matched</text>']
    for k, src in enumerate(seeds):
        n = f"{seeds[src]} seed" + ("s, t interval" if seeds[src] > 1 else "")
        body.append(f'<text x="{left + 8}" y="{h - bottom - 10 - 14 * (len(seeds) - 1 - k)}" fill="{colours[src]}" '
                    f'font-size="11">{src} ({n})</text>')
    for e in range(6, 11):
        body.append(f'<text x="{X(10 ** e):.0f}" y="{h - bottom + 15}" font-size="11" text-anchor="middle">1e{e}</text>')
    for r in (0, 0.25, 0.5, 0.75, 0.85, 1.0):
        body.append(f'<text x="{left - 5}" y="{Y(r) + 4:.0f}" font-size="11" text-anchor="end">{r}</text>')
    body += [f'<line x1="{left}" y1="{Y(r0)}" x2="{left}" y2="{Y(r1)}" stroke="#333"/>',
             f'<text x="{w / 2:.0f}" y="{h - 8}" font-size="12" text-anchor="middle">frames (FailureEnv, log scale)</text>',
             f'<text x="12" y="{h / 2:.0f}" font-size="12" transform="rotate(-90 12 {h / 2:.0f})" '
             f'text-anchor="middle">[JT] CNN return / [T] return</text>']
    write_svg(path, w, h, body)


def series_table():
    """The 32M series: each point's ratio ([JT] over the series' own [T] of the same frames) with
    its seeds' interval, and the seeds' returns."""
    results = f"{SERIES}/results"
    if not os.path.isdir(results):
        print("(pending: scripts/gap_budget.sh)")
        return
    print("| run | 4M | 8M | 16M | 32M |")
    print("|---|---|---|---|---|")
    teacher = {m: seeds_of(results, "failure_teacher_32M{s}" + at + ".return") for at, m in SERIES_POINTS}
    for stem in series_stems():
        student = "_jt_" in stem  # the ratio's numerator; [T]'s row gives its returns alone
        # A [JT] run's points also with its own teacher path (mu + pi on z, in the same result)
        # and with its failure detection from the truth (--true-failure).
        variants = [("", ".return", RETURN)]
        if student:
            variants += [(", its own mu + pi", ".return", OWN_RETURN),
                         (", failure from the truth", ".true_failure.return", RETURN)]
        for label, suffix, key in variants:
            cells = []
            for at, m in SERIES_POINTS:
                v = seeds_of(results, stem + "_32M{s}" + at + suffix, key)
                returns = " / ".join(f"{x:.2f}" for x in v)
                cells.append(f"{returns}; {cell(v, mean(teacher[m]))}" if student and v and teacher[m] else returns or "pending")
            what = "returns; over [T] at the same frames" if student else "returns"
            print(f"| {stem}{label} ({what}) | {' | '.join(cells)} |")


CURVE_PANELS = ("mean_reward", "terrain_level", "penalty_weight", "action_std", "lr", "kl", "value_loss",
                "adaptation_loss")


def svg_curves(path, title, runs):
    """Small multiples of training curves against frames: one panel per CURVE_PANELS key, a line
    per run (label, curves file), each averaged over 10 iterations. Runs not there are left out."""
    palette = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#17becf",
               "#bcbd22"]
    data = []
    for label, curve in runs:
        if os.path.exists(curve):
            data.append((label, [json.loads(line) for line in open(curve)]))
    if not data:
        return
    cols, pw, ph, pad = 4, 200, 120, 48
    w, h = cols * (pw + pad) + pad, 40 + 2 * (ph + pad + 10) + 14 * len(data)
    f1 = max(r["frames"] for _, rows in data for r in rows)
    body = [f'<text x="{w / 2:.0f}" y="18" font-size="13" text-anchor="middle">{title}</text>']
    for k, key in enumerate(CURVE_PANELS):
        x0, y0 = pad + (k % cols) * (pw + pad), 40 + (k // cols) * (ph + pad + 10)
        lines = []
        for label, rows in data:
            pts = [(r["frames"], r[key]) for r in rows if isinstance(r.get(key), (int, float))]
            pts = [(pts[i][0], mean([v for _, v in pts[max(0, i - 9):i + 1]])) for i in range(len(pts))]
            lines.append(pts)
        values = [v for pts in lines for _, v in pts]
        if not values:
            continue
        v0, v1 = min(values + [0.0]), max(values)
        v1 = v1 if v1 > v0 else v0 + 1
        X = lambda f: x0 + f / f1 * pw
        Y = lambda v: y0 + ph - (v - v0) / (v1 - v0) * ph
        body += [f'<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="#ccc"/>',
                 f'<text x="{x0 + pw / 2:.0f}" y="{y0 - 4}" font-size="11" text-anchor="middle">{key}</text>',
                 f'<text x="{x0 - 3}" y="{y0 + 9}" font-size="9" text-anchor="end">{v1:.3g}</text>',
                 f'<text x="{x0 - 3}" y="{y0 + ph}" font-size="9" text-anchor="end">{v0:.3g}</text>',
                 f'<text x="{x0 + pw}" y="{y0 + ph + 11}" font-size="9" text-anchor="end">{f1 / 1e6:.0f}M</text>']
        for c, pts in enumerate(lines):
            line = " ".join(f"{X(f):.1f},{Y(v):.1f}" for f, v in pts[::max(1, len(pts) // 200)])
            body.append(f'<polyline fill="none" stroke="{palette[c % 10]}" stroke-width="1" points="{line}"/>')
    for c, (label, _) in enumerate(data):
        body.append(f'<text x="{pad}" y="{h - 8 - 14 * (len(data) - 1 - c)}" fill="{palette[c % 10]}" '
                    f'font-size="11">{label}</text>')
    write_svg(path, w, h, body)


def svg_coordinate(path):
    """The failure coordinate s around the failure: each env's median over its robots (seed 1) with its quartiles."""
    w, h, left, top, right, bottom = 560, 300, 50, 20, 20, 40
    colours = {"failure": "#d62728", "base": "#1f77b4"}
    body = []
    curves = {}
    for env, _ in ENVS:
        j = load(f"{GAP}/{env}_jt.latent.json")
        if j is not None:
            fc = j["terrains"]["all"]["failure_coordinate"]
            curves[env] = [(t, q1, m, q3) for t, q1, m, q3 in zip(j["trace_t"], fc["q25"], fc["median"], fc["q75"])
                           if m is not None]
    # The axis spans the quartiles (within [-3, 3]) and 0 to 1, the coordinate's two marks.
    lows = [q1 for c in curves.values() for _, q1, _, _ in c] + [0.0]
    highs = [q3 for c in curves.values() for _, _, _, q3 in c] + [1.0]
    t0, t1, s0, s1 = -1.0, 3.0, max(-3.0, min(lows)), min(3.0, max(highs)) + 0.1
    X = lambda t: left + (t - t0) / (t1 - t0) * (w - left - right)
    Y = lambda s: top + (s1 - min(max(s, s0), s1)) / (s1 - s0) * (h - top - bottom)
    for k, (env, name) in enumerate(ENVS):
        if env not in curves:
            continue
        pts = curves[env]
        band = [f"{X(t):.1f},{Y(q3):.1f}" for t, _, _, q3 in pts] + [f"{X(t):.1f},{Y(q1):.1f}" for t, q1, _, _ in reversed(pts)]
        body.append(f'<polygon fill="{colours[env]}" fill-opacity="0.15" stroke="none" points="{" ".join(band)}"/>')
        line = " ".join(f"{X(t):.1f},{Y(m):.1f}" for t, _, m, _ in pts)
        body.append(f'<polyline fill="none" stroke="{colours[env]}" stroke-width="1.5" points="{line}"/>')
        body.append(f'<text x="{left + 8}" y="{top + 14 + 16 * k}" fill="{colours[env]}" '
                    f'font-size="12">{name} [JT] CNN, seed 1: median and quartiles over the robots</text>')
    axes = [f'<line x1="{X(t0)}" y1="{Y(0)}" x2="{X(t1)}" y2="{Y(0)}" stroke="#999"/>',
            f'<line x1="{X(t0)}" y1="{Y(1)}" x2="{X(t1)}" y2="{Y(1)}" stroke="#999" stroke-dasharray="3,3"/>',
            f'<line x1="{X(0)}" y1="{Y(s0)}" x2="{X(0)}" y2="{Y(s1)}" stroke="#333"/>',
            f'<line x1="{X(t0)}" y1="{Y(0.5)}" x2="{X(t1)}" y2="{Y(0.5)}" stroke="#bbb" stroke-dasharray="1,3"/>']
    for t in range(-1, 4):
        axes.append(f'<text x="{X(t):.0f}" y="{h - bottom + 15}" font-size="11" text-anchor="middle">{t}</text>')
    for s in sorted({0, 0.5, 1, round(s0), round(s0 / 2)}):
        axes.append(f'<text x="{left - 5}" y="{Y(s) + 4:.0f}" font-size="11" text-anchor="end">{s}</text>')
    axes.append(f'<text x="{w / 2:.0f}" y="{h - 5}" font-size="12" text-anchor="middle">s after the lock</text>')
    axes.append(f'<text x="12" y="{h / 2:.0f}" font-size="12" transform="rotate(-90 12 {h / 2:.0f})" '
                f'text-anchor="middle">failure coordinate of z_hat</text>')
    write_svg(path, w, h, axes + body)


def svg_example(path):
    """One FailureEnv robot's z (solid) and z_hat (dashed) around its lock, each latent dimension."""
    j = load(f"{GAP}/failure_jt.latent.json")
    if j is None:
        return
    ex = j["example"]
    w, h, left, top, right, bottom = 560, 300, 50, 30, 20, 40
    ts = ex["t"]
    lo = min(min(min(r) for r in ex["z"]), min(min(r) for r in ex["z_hat"]))
    hi = max(max(max(r) for r in ex["z"]), max(max(r) for r in ex["z_hat"]))
    X = lambda t: left + (t - ts[0]) / (ts[-1] - ts[0]) * (w - left - right)
    Y = lambda v: top + (hi - v) / (hi - lo) * (h - top - bottom)
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
    body = [f'<line x1="{X(0):.1f}" y1="{top}" x2="{X(0):.1f}" y2="{h - bottom}" stroke="#333"/>',
            f'<text x="{w / 2:.0f}" y="16" font-size="12" text-anchor="middle">FailureEnv [JT] CNN seed 1, '
            f'robot 1 ({ex["joint"]} locks at 0): z solid, z_hat dashed</text>',
            f'<text x="{w / 2:.0f}" y="{h - 5}" font-size="12" text-anchor="middle">s after the lock</text>']
    for k in range(len(ex["z"][0])):
        for key, dash in (("z", ""), ("z_hat", ' stroke-dasharray="4,2"')):
            pts = " ".join(f"{X(t):.1f},{Y(r[k]):.1f}" for t, r in zip(ts, ex[key]))
            body.append(f'<polyline fill="none" stroke="{palette[k % 8]}" stroke-width="1.2"{dash} points="{pts}"/>')
    for t in range(math.ceil(ts[0]), math.floor(ts[-1]) + 1):
        body.append(f'<text x="{X(t):.0f}" y="{h - bottom + 15}" font-size="11" text-anchor="middle">{t}</text>')
    write_svg(path, w, h, body)


def write_svg(path, w, h, parts):
    with open(path, "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" '
                f'font-family="sans-serif">\n<rect width="{w}" height="{h}" fill="white"/>\n')
        f.write("\n".join(parts) + "\n</svg>\n")


def main():
    args = sys.argv[1:]
    svg = None
    if args[:1] == ["--svg"]:
        if len(args) < 2:
            print("gap_reading.py: --svg needs a folder", file=sys.stderr)
            sys.exit(2)
        svg = args[1]
    print("### The split\n")
    decomposition()
    print("\n### Failure detection\n")
    latencies()
    print()
    latent_errors()
    print("\n### [SS] on the teacher's rollouts\n")
    ss_rollouts()
    print("\n### The 16M series\n")
    budget_series()
    print("\n### The closers (FailureEnv, B = 4M)\n")
    closers("failure")
    if os.path.exists(f"{CLOSERS}/results/base_teacher.return.json"):
        print("\n### The best closer in BaseEnv (B = 4M)\n")
        closers("base")
    print("\n### The 32M series (FailureEnv)\n")
    series_table()
    if svg:
        os.makedirs(svg, exist_ok=True)
        svg_coordinate(os.path.join(svg, "failure_coordinate.svg"))
        svg_example(os.path.join(svg, "latent_example.svg"))
        svg_budget(os.path.join(svg, "budget.svg"))
        svg_curves(os.path.join(svg, "closers_curves.svg"), "The closers' training curves, FailureEnv, seed 1 "
                   "(MuJoCo 4.1.0, B = 4M; 10-iteration means)",
                   [(label, f"{CLOSERS}/curves/{stem}.jsonl") for stem, label in
                    (("failure_teacher", "[T] B"), ("failure_teacher_half", "[T] B/2")) +
                    tuple(("failure" + suffix, label) for suffix, label in RECIPES)])
    if missing:
        print(f"\n(pending: {len(set(missing))} result files, e.g. {sorted(set(missing))[0]})")


if __name__ == "__main__":
    main()
