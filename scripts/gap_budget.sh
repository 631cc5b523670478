#!/bin/bash
# scripts/gap_budget.sh FTQUAD NAME [--set ...]: the gap study's budget series, FailureEnv [T]
# and a [JT] CNN recipe (NAME, the presets' [JT] CNN with the --set arguments given, e.g. the
# best closer of scripts/gap_closers.sh) trained to 32M frames with 3 seeds each, their returns
# at 4, 8 and 16M on the way (checkpoints of the same runs: `ftquad train --until`, kept in
# RUNS/budget/) and at 32M, into docs/results/gap/budget/, each [JT] point also with its
# failure detection from the truth. At `ftquad reproduce`'s small scale
# (the paper's three terrains, the level curriculum); each run's curricula follow its 32M
# budget. FTQUAD must run MuJoCo 4.x, as the closers, and ratios divide by this series' own
# [T]. Resumable: a point whose result is there is not trained or evaluated again. SEEDS
# (default "1 2 3") and NAMES ("failure_teacher_32M" and/or NAME) pick a part.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:?usage: scripts/gap_budget.sh FTQUAD NAME [--set ...]}
JT=${2:?usage: scripts/gap_budget.sh FTQUAD NAME [--set ...]}
shift 2
RUNS=${RUNS:-runs/gap_budget}
DATA=${DATA:-docs/results/gap/budget}
THREADS=${THREADS:-2}
source scripts/gap_lib.sh
version=$(mujoco_of "$B")
[[ $version == 4.* ]] || { echo "gap_budget: $B runs MuJoCo $version; the series trains under 4.x" >&2; exit 2; }
small=(--set "terrain.types=[smooth_slope, rough_slope, discrete]" --set train.curriculum.enabled=true
  --set train.frames=32000000)
# A [JT] point's return with its failure detection from the truth (as scripts/gap_study.sh
# splits the rerun's gap): what late or missed detection costs at that budget.
true_failure() {  # NAME CHECKPOINT
  [ "$(kind_of "$1")" = students ] || return 0
  evaluate_checkpoint "$1.true_failure" "$2" return --env failure --true-failure
}
point_done() {  # NAME: its results are there
  [ -f "$DATA/results/$1.return.json" ] || return 1
  [ "$(kind_of "$1")" = teachers ] || [ -f "$DATA/results/$1.true_failure.return.json" ]
}
series() {  # NAME CONFIG SEED [--set ...]: a 32M run, its returns at 4, 8, 16 and 32M
  local name=$1 config=$2 seed=$3; shift 3
  [[ -z ${NAMES:-} || " $NAMES " == *" ${name%_seed*} "* ]] || return 0
  mkdir -p "$RUNS/budget"
  for m in 4 8 16; do
    local at=${name}_at_${m}M
    point_done "$at" && continue
    if [ ! -f "$RUNS/budget/$at.pt" ]; then
      echo "gap_budget: $name to ${m}M"
      fit "$name" "$config" "$seed" "${small[@]}" "$@" --until ${m}000000
      cp "$(newest "$name")" "$RUNS/budget/$at.pt"
    fi
    evaluate_checkpoint "$at" "$RUNS/budget/$at.pt" return --env failure
    true_failure "$at" "$RUNS/budget/$at.pt"
  done
  train "$name" "$config" "$seed" "${small[@]}" "$@"
  evaluate "$name" return --env failure
  true_failure "$name" "$DATA/$(kind_of "$name")/$name.pt"
}
for seed in ${SEEDS:-1 2 3}; do
  sfx=$([ $seed = 1 ] && echo "" || echo "_seed$seed")
  series failure_teacher_32M$sfx configs/train/failure_teacher.yaml $seed
  series "${JT}_32M$sfx" configs/train/failure_jt_cnn.yaml $seed "$@"
done
echo "gap_budget: done"
