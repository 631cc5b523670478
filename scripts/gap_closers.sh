#!/bin/bash
# scripts/gap_closers.sh FTQUAD [RUNS]: the field's gap closers (docs/learning.md "Gap
# closers", their keys in configs/train/gap/closers.yaml), each trained with 3 seeds in
# FailureEnv at B = 4M beside the rerun's recipe on the same seeds, at `ftquad reproduce`'s
# small scale (the paper's three terrains, the level curriculum), with their own [T] B on the
# same build, so that no ratio mixes MuJoCo versions: FTQUAD must run MuJoCo 4.x (the default
# build; keep a copy of the binary the runs started with, e.g. runs/bin/ftquad-mj4). Seed by
# seed, so that a stopped sitting leaves whole seeds. Resumable as scripts/gap_train.sh;
# checkpoints, curves and the return protocol's results into docs/results/gap/closers/. SEEDS
# (default "1 2 3") and NAMES (run names without the seed's suffix; default all) pick a part,
# so that two sittings at THREADS=1 share two cores; a part that starts from the [T] B/2's
# checkpoint (*_teacher_half) needs it there. GAP_ENV=base (default failure) trains and
# evaluates the same runs in BaseEnv (base_teacher, base_jt_cnn, ...), for the best closer's
# check there.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:?usage: scripts/gap_closers.sh FTQUAD [RUNS]}
RUNS=${2:-runs/gap_closers}
DATA=docs/results/gap/closers
THREADS=${THREADS:-2}
source scripts/gap_lib.sh
version=$(mujoco_of "$B")
[[ $version == 4.* ]] || { echo "gap_closers: $B runs MuJoCo $version; the closers train under 4.x" >&2; exit 2; }
small=(--set "terrain.types=[smooth_slope, rough_slope, discrete]" --set train.curriculum.enabled=true)
B4=(--set train.frames=4000000)
GAP_ENV=${GAP_ENV:-failure}
[[ $GAP_ENV == failure || $GAP_ENV == base ]] || { echo "gap_closers: GAP_ENV is failure or base, not '$GAP_ENV'" >&2; exit 2; }
jt=configs/train/${GAP_ENV}_jt_cnn.yaml
# The control is the rerun's recipe, the presets' when the closers first trained: regularized
# online adaptation off (the presets' since, from this study), so each closer adds one key.
rerun=(--set train.jt.regularization.weight=0)
mapfile -t closers < <(sed -n 's/^\([a-z_]*\): *\([^ #]*\).*/\1 \2/p' configs/train/gap/closers.yaml)
for seed in ${SEEDS:-1 2 3}; do
  sfx=$([ $seed = 1 ] && echo "" || echo "_seed$seed")
  run() {  # NAME CONFIG [--set ...]: a run of this seed and its return, unless NAMES leaves it out
    [[ -z ${NAMES:-} || " $NAMES " == *" $1 "* ]] || return 0
    local name=$1$sfx config=$2; shift 2
    [[ $* != *teacher_half* || -f $DATA/teachers/${GAP_ENV}_teacher_half$sfx.pt ]] ||
      { echo "gap_closers: $name starts from ${GAP_ENV}_teacher_half$sfx, not trained yet" >&2; exit 2; }
    train "$name" "$config" $seed "${small[@]}" "$@"
    evaluate "$name" return --env $GAP_ENV
  }
  run ${GAP_ENV}_teacher configs/train/${GAP_ENV}_teacher.yaml "${B4[@]}"
  run ${GAP_ENV}_jt_cnn $jt "${B4[@]}" "${rerun[@]}"
  for closer in "${closers[@]}"; do  # configs/train/gap/closers.yaml: name, key=value
    run ${GAP_ENV}_jt_cnn_${closer%% *} $jt "${B4[@]}" "${rerun[@]}" --set "${closer#* }"
  done
  # The public reproduction's recipe: [T] for B/2, then [JT] for B/2 from its mu, pi, critic,
  # optimiser state and learning rate; against [SS] B/2+B/2 from the same [T] B/2.
  run ${GAP_ENV}_teacher_half configs/train/${GAP_ENV}_teacher.yaml --set train.frames=2000000
  run ${GAP_ENV}_jt_cnn_from_teacher $jt "${B4[@]}" "${rerun[@]}" --set train.jt.teacher="$DATA/teachers/${GAP_ENV}_teacher_half$sfx.pt"
  run ${GAP_ENV}_ss_cnn_half configs/train/${GAP_ENV}_ss_cnn.yaml --set train.ss.phase1_frames=2000000 \
    --set train.ss.phase2_frames=2000000 --set train.ss.teacher="$DATA/teachers/${GAP_ENV}_teacher_half$sfx.pt"
done
echo "gap_closers: done"
