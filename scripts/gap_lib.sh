# scripts/gap_lib.sh: the gap study's training and evaluation steps, sourced by
# scripts/gap_train.sh and scripts/gap_closers.sh. The caller sets B (the ftquad binary),
# RUNS (run folders), DATA (what is committed) and THREADS. Each step is done once: a run
# whose kept checkpoint is there is not trained again, a result that is there is not
# evaluated again, and a stopped run resumes from its newest checkpoint.
kind_of() {  # NAME: where its checkpoint is kept: students ([JT], [SS]) or teachers
  [[ $1 == *_ss_* || $1 == *_jt* ]] && echo students || echo teachers
}
fit() {  # NAME CONFIG SEED [ARGS]: train RUNS/NAME, or resume it from its newest checkpoint
  local name=$1 config=$2 seed=$3 dir=$RUNS/$1; shift 3
  mkdir -p "$RUNS"
  "$B" train --config "$config" --run-dir "$dir" --set train.seed="$seed" --set train.threads="$THREADS" \
    --set train.progress=off "$@" $([ -d "$dir/checkpoints" ] && echo --resume) >> "$RUNS/$name.log"
}
newest() {  # NAME: the newest checkpoint of RUNS/NAME
  ls "$RUNS/$1"/checkpoints/iter_*.pt | tail -1
}
train() {  # NAME CONFIG SEED [--set ...]: one run, its last checkpoint kept as DATA/KIND/NAME.pt
  local name=$1 kind; kind=$(kind_of "$name")
  [ -f "$DATA/$kind/$name.pt" ] && return
  mkdir -p "$DATA/$kind" "$DATA/curves"
  echo "$(basename "$0" .sh): $name"
  fit "$@"
  cp "$(newest "$name")" "$DATA/$kind/$name.pt"
  /usr/bin/python3 scripts/gap_curves.py "$RUNS/$name/metrics.jsonl" "$DATA/curves/$name.jsonl"
}
evaluate_checkpoint() {  # NAME CHECKPOINT PROTOCOL [ARGS]: as the rerun's stages evaluate, 200 robots per terrain, seed 1
  local name=$1 checkpoint=$2 protocol=$3; shift 3
  [ -f "$DATA/results/$name.$protocol.json" ] && return
  mkdir -p "$DATA/results"
  "$B" eval --checkpoint "$checkpoint" --protocol "$protocol" --instances 200 --seed 1 \
    --threads "$THREADS" --json "$DATA/results/$name.$protocol.json" "$@" > /dev/null
}
evaluate() {  # NAME PROTOCOL [ARGS]: the kept checkpoint of NAME
  local name=$1; shift
  evaluate_checkpoint "$name" "$DATA/$(kind_of "$name")/$name.pt" "$@"
}
mujoco_of() {  # FTQUAD: the MuJoCo version the binary loads
  ldd "$1" | sed -n 's/.*libmujoco\.so\.\([0-9.]*\) =>.*/\1/p'
}
