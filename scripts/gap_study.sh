#!/bin/bash
# scripts/gap_study.sh FTQUAD [OUT]: the evaluations of the student's gap study on the
# 2026-12-17 rerun's own checkpoints (docs/results/rerun/data), every [T] B and presets' [JT]
# CNN seed of both envs, on the rerun's protocols and held-out tiles (200 robots per terrain,
# seed 1). FTQUAD must be a MuJoCo 2.2.2 build (`make build MUJOCO=2`), the rerun's physics.
# Each result is written once: run it again and it goes on where it stopped. OUT defaults to
# docs/results/gap/data/results. docs/results/gap.md reads them (scripts/gap_reading.py).
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:?usage: scripts/gap_study.sh FTQUAD [OUT]}
OUT=${2:-docs/results/gap/data/results}
version=$(ldd "$B" | sed -n 's/.*libmujoco\.so\.\([0-9.]*\) =>.*/\1/p')
[ "$version" = 2.2.2 ] || { echo "gap_study: $B runs MuJoCo $version; the rerun's checkpoints trained under 2.2.2" >&2; exit 2; }
DATA=docs/results/rerun/data
THREADS=${THREADS:-2}
mkdir -p "$OUT"
run() {  # NAME ARGS...: one evaluation into OUT/NAME.json, unless it is there
  local name=$1; shift
  [ -f "$OUT/$name.json" ] && return
  echo "gap_study: $name"
  # The rerun's checkpoints name the model in its own copy of the tree (runs/rerun/assets):
  # the same file as assets/robots/a1/a1.xml, unchanged since.
  "$B" eval --instances 200 --seed 1 --threads "$THREADS" --set robot.model=assets/robots/a1/a1.xml \
    --json "$OUT/$name.json" "$@" > /dev/null
}
for env in failure base; do
  for seed in 1 2 3; do
    sfx=$([ $seed = 1 ] && echo "" || echo "_seed$seed")
    jt=$DATA/students/${env}_jt_cnn_ramp_iterations_return0.1$sfx.pt
    teacher=$DATA/teachers/${env}_teacher$sfx.pt
    # How z_hat follows z, on Table II's episodes (one failure each).
    run "${env}_jt$sfx.latent" --checkpoint "$jt" --protocol latent
    # The teacher without the terrain it sees: every height-map point as flat ground under the base.
    run "${env}_teacher$sfx.flat_heights.return" --checkpoint "$teacher" --protocol return --env "$env" \
      --set terrain.height_map=flat
    # In FailureEnv: the student with its failure detection from the truth, both protocols.
    if [ $env = failure ]; then
      run "${env}_jt$sfx.true_failure.return" --checkpoint "$jt" --protocol return --env failure --true-failure
      run "${env}_jt$sfx.true_failure.survival" --checkpoint "$jt" --protocol survival --true-failure
    fi
  done
done
echo "gap_study: all results in $OUT"
