#!/usr/bin/env bash
# The small-scale rerun in the background (docs/results/README.md), over several sittings:
#   scripts/rerun.sh start [OUT]    start or resume `ftquad reproduce` in OUT (default
#                                   runs/rerun) with nohup, from OUT/ftquad and OUT/configs,
#                                   copies of build/ftquad and configs/ made at the first
#                                   start (so the rerun's stages all come from one binary
#                                   and one set of presets), and persist every 5 minutes
#                                   while it runs;
#   scripts/rerun.sh persist [OUT]  copy OUT's finished stages (results, curves, gait
#                                   diagrams, and the kept checkpoints of teachers and
#                                   students that later stages evaluate) into
#                                   docs/results/rerun/data and write
#                                   docs/results/rerun/report.{md,html} from them.
# A copy of docs/results/rerun/data in a fresh OUT is the reproduction less its run folders:
# `start` there trains only what is not finished.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-}"
out="${2:-runs/rerun}"
data=docs/results/rerun/data
args=(reproduce --scale small --threads 2 --seeds 1,2,3 --out "$out")

persist() {
  mkdir -p "$data"
  for d in results curves teachers students gait; do
    [ -d "$out/$d" ] || continue
    mkdir -p "$data/$d"
    cp -p "$out/$d"/* "$data/$d"/ 2> /dev/null || true  # an empty folder: nothing yet
  done
  [ -n "$(ls "$data/results" 2> /dev/null)" ] || return 0
  "$out/ftquad" report "$data/results" "$data/gait" "$data/curves" --out docs/results/rerun/report.html \
    --title "ftquad reproduction (small scale), the rerun of 2026-12-17" \
    --note "Made by \`ftquad ${args[*]}\` from the files in data/ (docs/results/README.md)." > /dev/null
}

case "$what" in
  start)
    mkdir -p "$out"
    [ -x "$out/ftquad" ] || cp build/ftquad "$out/ftquad"
    [ -d "$out/configs" ] || cp -r configs "$out/configs"
    [ -e "$out/assets" ] || ln -s "$PWD/assets" "$out/assets"  # the presets' ${FTQUAD_ROOT}/assets
    FTQUAD_CONFIG_DIR="$out/configs" nohup "$out/ftquad" "${args[@]}" >> "$out/log" 2>&1 &
    pid=$!
    echo "rerun: pid $pid, log $out/log, binary $out/ftquad"
    nohup bash -c "while kill -0 $pid 2> /dev/null; do sleep 300; '$0' persist '$out'; done; '$0' persist '$out'" \
      > /dev/null 2>&1 &
    ;;
  persist) persist ;;
  *)
    echo "usage: scripts/rerun.sh start|persist [OUT]" >&2
    exit 2
    ;;
esac
