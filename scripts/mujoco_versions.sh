#!/bin/bash
# scripts/mujoco_versions.sh bench|agents|shipped MJ2 MJ4 [OUT]: MuJoCo 4.1.0 against Debian's 2.2.2,
# two builds of the same source (`make build MUJOCO=2` and the default). bench: the learning
# benchmark on the paper's three terrains, 3 runs of each build alternating (and 4.1.0 with
# nativeccd off), and the env benchmark (run it on an otherwise idle machine). agents: the
# 2026-12-17 rerun's Table II agents (the presets' [JT] CNN, 3 seeds per env, trained
# under 2.2.2) under 4.1.0 with the survival and return protocols on the rerun's seeds and
# held-out tiles; their 2.2.2 figures are the rerun's own files (docs/results/rerun/data).
# FailureEnv's agents also run with nativeccd off (the collider they trained with). shipped:
# each policy in results/ under both builds, `ftquad eval` with failures on (64 episodes of
# 20 s, on the flat ground they trained on). Each
# file is written once (resumable). scripts/mujoco_versions.py reads OUT
# (default results/performance/mujoco4).
set -euo pipefail
cd "$(dirname "$0")/.."
USAGE="usage: scripts/mujoco_versions.sh bench|agents|shipped MJ2 MJ4 [OUT]"
MODE=${1:?$USAGE} MJ2=${2:?$USAGE} MJ4=${3:?$USAGE}
OUT=${4:-results/performance/mujoco4}
mkdir -p "$OUT"
TERRAINS=smooth_slope,rough_slope,discrete
[ "$MODE" = bench ] && for run in 1 2 3; do
  for build in mj2 mj4 mj4_nativeccd_off; do
    f=$OUT/bench_learn_${build}_$run.json
    [ -f "$f" ] && continue
    B=$MJ4; [ $build = mj2 ] && B=$MJ2
    sets=(); [ $build = mj4_nativeccd_off ] && sets=(--set env.nativeccd=false)
    "$B" bench learn --terrain $TERRAINS --threads 2 --iterations 24 --json "${sets[@]}" > "$f.tmp" && mv "$f.tmp" "$f"
  done
  for build in mj2 mj4; do
    for terrain in flat rough_slope; do
      f=$OUT/bench_env_${build}_${terrain}_$run.json
      [ -f "$f" ] && continue
      B=$MJ4; [ $build = mj2 ] && B=$MJ2
      "$B" bench env --threads 2 --terrain $terrain --json > "$f.tmp" && mv "$f.tmp" "$f"
    done
  done
done
DATA=docs/results/rerun/data
[ "$MODE" = agents ] && for env in failure base; do
  for seed in 1 2 3; do
    sfx=$([ $seed = 1 ] && echo "" || echo "_seed$seed")
    agent=${env}_jt_cnn_ramp_iterations_return0.1$sfx
    for protocol in survival return; do
      variants=(nativeccd_on); [ $env = failure ] && variants+=(nativeccd_off)
      for v in "${variants[@]}"; do
        f=$OUT/$agent.$protocol.$v.json
        [ -f "$f" ] && continue
        echo "mujoco_versions: $agent $protocol $v"
        args=(--protocol $protocol); [ $protocol = return ] && args+=(--env $env)
        "$MJ4" eval --checkpoint $DATA/students/$agent.pt "${args[@]}" --instances 200 --seed 1 --threads 2 \
          --set env.nativeccd=$([ $v = nativeccd_on ] && echo true || echo false) \
          --set robot.model=assets/robots/a1/a1.xml --json "$f" > /dev/null  # the rerun's copy of the same file
      done
    done
  done
done
[ "$MODE" = shipped ] && for policy in results/*/policy.pt; do
  name=$(basename "$(dirname "$policy")")
  for build in mj2 mj4; do
    f=$OUT/shipped_${name}_$build.json
    [ -f "$f" ] && continue
    B=$MJ4; [ $build = mj2 ] && B=$MJ2
    "$B" eval --checkpoint "$policy" --failures on --threads 2 --json "$f" > /dev/null
  done
done
echo "mujoco_versions: $MODE in $OUT"
