#!/usr/bin/env bash
# LibTorch side by side: the teacher's and the CNN student's PPO update at the preset's sizes,
# Debian's LibTorch 1.13 (old) against the LibTorch in PyPI's torch wheel (new). See README.md.
#
#   bench/libtorch_side_by_side/run.sh      # from anywhere; builds with build.sh if needed
#
# Environment (all optional; build.sh's too):
#   WORK      binaries and results (/tmp/libtorch_side_by_side)
#   REPEATS   interleaved rounds, old then new, per thread count (3)
#   UPDATES   timed updates per run (15), after WARMUP (3) untimed ones
#   THREADS   thread counts (1 2)
#   OUT       results file ($WORK/results.jsonl); the table goes beside it (..._summary.md)
# Both binaries run with OMP_WAIT_POLICY=PASSIVE, as the ftquad binary sets for itself
# (src/ftquad/cli/main.cpp): without it, on a busy 2-core machine, each build's spinning
# OpenMP threads made its update 3-55x slower (README.md).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
work=${WORK:-/tmp/libtorch_side_by_side}
repeats=${REPEATS:-3}
updates=${UPDATES:-15}
warmup=${WARMUP:-3}
threads=(${THREADS:-1 2})
if [[ ! -x $work/update_bench_old || ! -x $work/update_bench_new || $here/update_bench.cpp -nt $work/update_bench_new ]]; then
  WORK=$work "$here/build.sh"
fi
export OMP_WAIT_POLICY=PASSIVE

out=${OUT:-$work/results.jsonl}
: >"$out"
note() { printf '{"kind": "note", "note": "%s", "uptime": "%s"}\n' "$1" "$(uptime | sed 's/.*load/load/')" >>"$out"; }
note "$(tr '\n' ';' <"$work/build_info.txt") $(nproc) cores, OMP_WAIT_POLICY=$OMP_WAIT_POLICY"
for t in "${threads[@]}"; do
  for r in $(seq "$repeats"); do
    for b in old new; do
      note "run $b threads=$t round=$r"
      "$work/update_bench_$b" --threads "$t" --updates "$updates" --warmup "$warmup" --label "$b" >>"$out"
    done
  done
done
note "end"
python3 "$here/summarize.py" "$out" | tee "${out%.jsonl}_summary.md"
