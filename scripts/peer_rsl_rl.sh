#!/usr/bin/env bash
# The peer comparison of docs/python.md: `ftquad train` (our PPO) and rsl_rl's own
# OnPolicyRunner (examples/python/train_rsl_rl.py) on the flat FailureEnv teacher task, the
# same 128 envs, frame budget, reward and deterministic check (every 10 iterations), one
# thread each; the two sides of a seed run side by side, so both share the machine alike.
#   scripts/peer_rsl_rl.sh [SEED ...]      (default 1 2 3; BUILD=build, OUT=runs/peer, FRAMES=1536000)
# A finished side is skipped (OUT/*.done); an unfinished `ftquad train` resumes, an
# unfinished rsl_rl run starts again. Then `scripts/peer_table.py OUT` prints the table.
set -euo pipefail
build="${BUILD:-build}"
out="${OUT:-runs/peer}"
frames="${FRAMES:-1536000}"   # 500 iterations of 24 x 128 frames, so the last check falls on the last iteration
[ $# -gt 0 ] || set -- 1 2 3
mkdir -p "$out"
for seed in "$@"; do
  ours="$out/ftquad_$seed" theirs="$out/rsl_rl_$seed"
  if [ ! -e "$ours.done" ]; then
    resume=()
    [ -d "$ours/checkpoints" ] && resume=(--resume)
    { nice -n 10 "$build/ftquad" train --config configs/train/failure_teacher.yaml --threads 1 --frames "$frames" \
        --run-dir "$ours" --set train.seed="$seed" --set train.eval.every=10 --set train.progress=off "${resume[@]}" \
        >> "$ours.log" 2>&1 || true
      # Done when the whole budget is trained (a stopped run exits 0 too).
      if tail -1 "$ours/metrics.jsonl" | grep -q "\"frames\":$frames,"; then touch "$ours.done"; fi; } &
  fi
  if [ ! -e "$theirs.done" ]; then
    rm -rf "$theirs"
    { rc=0
      PYTHONPATH="$build/python" nice -n 10 "$build/venv/bin/python" examples/python/train_rsl_rl.py --threads 1 \
        --frames "$frames" --seed "$seed" --check-every 10 --run-dir "$theirs" > "$theirs.log" 2>&1 || rc=$?
      # 0: the last check passed, 1: it did not; anything else (a signal, an error) is not done.
      if [ "$rc" -le 1 ]; then tail -1 "$theirs.log" > "$theirs.summary.json"; touch "$theirs.done"; fi; } &
  fi
  wait
done
