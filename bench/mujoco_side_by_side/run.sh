#!/usr/bin/env bash
# MuJoCo side by side: Debian's libmujoco (2.2.2) against the library in PyPI's `mujoco` wheel,
# on ftquad's scenes (flat and each paper terrain): bare mj_step per second and trajectory
# agreement over 1 s. See README.md here.
#
#   bench/mujoco_side_by_side/run.sh            # from the repository root; ftquad built in build/
#
# Environment (all optional):
#   FTQUAD_BUILD   the ftquad build folder whose static libraries the exporter links (build)
#   WORK           where binaries, scenes and results go (/tmp/mujoco_side_by_side)
#   VENV           virtual environment for the wheel (/tmp/venv-mj); made if missing
#   MUJOCO_WHEEL   pip requirement for the wheel (mujoco==4.1.0)
#   REPEATS        interleaved rounds per terrain (7)
#   SECONDS_RUN    minimum wall seconds of one timed run (1: one pass over the segments)
#   TERRAINS       (flat smooth_slope rough_slope discrete)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${FTQUAD_BUILD:-$root/build}
work=${WORK:-/tmp/mujoco_side_by_side}
venv=${VENV:-/tmp/venv-mj}
wheel=${MUJOCO_WHEEL:-mujoco==4.1.0}
repeats=${REPEATS:-7}
seconds=${SECONDS_RUN:-1}
terrains=(${TERRAINS:-flat smooth_slope rough_slope discrete})
mkdir -p "$work/lib"

# 1. The wheel, in its own virtual environment (never the system Python).
if [[ ! -x $venv/bin/python ]]; then /usr/bin/python3 -m venv "$venv"; fi
if ! "$venv/bin/python" -m pip show mujoco >/dev/null 2>&1; then "$venv/bin/python" -m pip install -q "$wheel"; fi
wheel_dir=$("$venv/bin/python" -c "import importlib.util as u; print(u.find_spec('mujoco').submodule_search_locations[0])")
wheel_lib=$(ls "$wheel_dir"/libmujoco.so.* | head -1)
[[ -f $wheel_dir/include/mujoco/mujoco.h ]] || { echo "the wheel has no headers in $wheel_dir/include" >&2; exit 1; }

# 2. Builds: the exporter against ftquad's libraries (copied first: another build may be
#    writing them) and Debian's MuJoCo; step_bench.c once against each MuJoCo.
for l in env robot terrain common; do cp "$build/libftquad_$l.a" "$work/lib/"; done
g++ -std=c++17 -O2 -I"$root/src" "$here/export_scenes.cpp" -o "$work/export_scenes" \
  "$work"/lib/libftquad_{env,robot,terrain,common}.a -lyaml-cpp -ltinyxml2 -lmujoco -lpthread
cflags=(-std=c11 -D_POSIX_C_SOURCE=200809L -O2 -Wall)
gcc "${cflags[@]}" "$here/step_bench.c" -o "$work/step_bench_old" -lmujoco -lm
gcc "${cflags[@]}" -I"$wheel_dir/include" "$here/step_bench.c" -o "$work/step_bench_new" "$wheel_lib" \
  -Wl,-rpath,"$wheel_dir" -lm

# 3. Scenes: one folder per terrain (scene.xml, robot.xml, scene.bin with the reference).
for t in "${terrains[@]}"; do "$work/export_scenes" "$t" "$work/scenes/$t" >"$work/export_$t.json"; done

# 4. Runs, interleaved per terrain: old, new, new with nativeccd off (a diagnostic), repeated;
#    then the chaos floor (old, start qvel + 1e-9) for the agreement figures.
out=$work/results.jsonl
: >"$out"
note() { printf '{"note": "%s", "uptime": "%s"}\n' "$1" "$(uptime | sed 's/.*load/load/')" >>"$out"; }
note "old=$(dpkg-query -W -f='${Version}' libmujoco-dev 2>/dev/null || echo '?') new=$wheel $(nproc) cores"
for t in "${terrains[@]}"; do
  note "start $t"
  for r in $(seq "$repeats"); do
    "$work/step_bench_old" "$work/scenes/$t" "$seconds" >>"$out"
    "$work/step_bench_new" "$work/scenes/$t" "$seconds" >>"$out"
    STEP_BENCH_DISABLE=$((1 << 17)) "$work/step_bench_new" "$work/scenes/$t" "$seconds" >>"$out"
  done
  "$work/step_bench_old" "$work/scenes/$t" 0 1e-9 >>"$out"
  note "end $t"
done

# 5. The table.
python3 "$here/summarize.py" "$out" | tee "$work/summary.md"
