#!/usr/bin/env bash
# The README's clip and the viewer's terrain frames, made from `ftquad play --video` (under
# xvfb-run, so no display is needed) and never edited by hand:
#   scripts/clip.sh [ROBOT...]   a shipped policy on rough terrain through a hardlock, as an
#                                animated GIF and a poster frame: docs/media/clip_ROBOT.{gif,png}
#                                (ROBOT: a1, the default, or go2)
#   scripts/clip.sh --frames     one frame of the A1 on each terrain type: docs/media/terrain_*.png
# Environment: FTQUAD (the binary, build/ftquad), CLIP_OUT (docs/media), CLIP_SIZE (the video's
# width, 640), CLIP_WIDTH (the GIF's width, 400), CLIP_FPS (its frame rate, 10), CLIP_STILL
# (the PNGs' width, 480).
# Needs xvfb-run and ffmpeg. Bad input: one message, exit 2, no file written.
set -euo pipefail
cd "$(dirname "$0")/.."
ftquad=${FTQUAD:-build/ftquad}
out=${CLIP_OUT:-docs/media}
size=${CLIP_SIZE:-640}
width=${CLIP_WIDTH:-400}
fps=${CLIP_FPS:-10}
still=${CLIP_STILL:-480}
max_bytes=$((2 * 1024 * 1024))  # the README's budget for its clip

fail() {
  echo "clip: $*" >&2
  exit 2
}

# A robot's clip: POLICY TERRAIN LOCK SECONDS SEED POSTER_AT (s: a frame after the lock).
# The seed is one where the robot walks the whole clip (the script checks it).
clip_of() {
  case "$1" in
    a1) echo "results/failure_jt_cnn/no_power_guard_8m/policy.pt rough_slope FR_calf@2 6 1 3.5" ;;
    # The Go2's policy for the lab's floor, through the hardlock of its sim-to-sim runs.
    go2) echo "results/go2_failure_jt_cnn_flat/policy.pt flat FR_thigh@2 6 1 3.5" ;;
    *) fail "no clip for robot '$1' (known: a1, go2)" ;;
  esac
}

for tool in xvfb-run ffmpeg python3; do
  command -v "$tool" > /dev/null || fail "needs $tool (scripts/setup.sh installs it)"
done
[ -x "$ftquad" ] || fail "no binary '$ftquad' (make build, or set FTQUAD)"
[[ "$size" =~ ^[0-9]+$ && "$width" =~ ^[0-9]+$ && "$fps" =~ ^[0-9]+$ && "$still" =~ ^[0-9]+$ ]] ||
  fail "CLIP_SIZE, CLIP_WIDTH, CLIP_FPS and CLIP_STILL must be whole numbers"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# play POLICY TERRAIN SECONDS SEED VIDEO [LOCK]: the video, and how often the robot fell;
# without LOCK no joint fails.
play() {
  local lock=(--set failure.enabled=false)
  [ -n "${6:-}" ] && lock=(--lock "$6")
  xvfb-run -a -s "-screen 0 1280x720x24" "$ftquad" play --checkpoint "$1" --terrain "$2" --seconds "$3" \
    --seed "$4" "${lock[@]}" --size "$size" --headless --video "$5" --log "$5.json" > "$tmp/play.log" 2>&1 ||
    fail "ftquad play failed: $(tail -n 3 "$tmp/play.log")"
  python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["steps"][-1]["fell"])' "$5.json"
}

# frame VIDEO AT PNG: one frame at AT s, CLIP_STILL wide, in 256 colours (a small file).
frame() {
  ffmpeg -loglevel error -y -ss "$2" -i "$1" -frames:v 1 \
    -vf "scale=$still:-2:flags=lanczos,split[a][b];[a]palettegen=max_colors=256[p];[b][p]paletteuse=dither=none" \
    "$3" || fail "ffmpeg could not take a frame of $1"
}

clip() {
  local policy terrain lock seconds seed poster
  read -r policy terrain lock seconds seed poster <<< "$(clip_of "$1")"
  [ -f "$policy" ] || fail "no policy '$policy' for robot '$1'"
  local fell
  fell=$(play "$policy" "$terrain" "$seconds" "$seed" "$tmp/$1.mp4" "$lock")
  [ "$fell" = 0 ] || fail "the $1 fell $fell times in its clip (seed $seed): the clip must show it walking on"
  # 64 colours, not dithered: the rough ground's noise would double the file.
  ffmpeg -loglevel error -y -i "$tmp/$1.mp4" -vf "fps=$fps,scale=$width:-2:flags=lanczos,split[a][b];\
[a]palettegen=max_colors=64:stats_mode=diff[p];[b][p]paletteuse=dither=none:diff_mode=rectangle" \
    "$tmp/clip_$1.gif" || fail "ffmpeg could not make the GIF"
  frame "$tmp/$1.mp4" "$poster" "$tmp/clip_$1.png"
  local bytes
  bytes=$(stat -c %s "$tmp/clip_$1.gif")
  [ "$bytes" -le "$max_bytes" ] || fail "clip_$1.gif is $bytes bytes, over 2 MB (lower CLIP_WIDTH or CLIP_FPS)"
  mkdir -p "$out"
  mv "$tmp/clip_$1.gif" "$tmp/clip_$1.png" "$out/"
  echo "clip: $out/clip_$1.gif ($bytes bytes) and $out/clip_$1.png"
}

# Each terrain 0.9 s into the walk (a step where all four legs show), the robot on the
# easiest level the env starts it on.
frames() {
  local terrain
  for terrain in flat smooth_slope rough_slope discrete stairs; do
    play results/failure_jt_cnn/no_power_guard_8m/policy.pt "$terrain" 1 1 "$tmp/$terrain.mp4" > /dev/null
    frame "$tmp/$terrain.mp4" 0.9 "$tmp/terrain_$terrain.png"
  done
  mkdir -p "$out"
  for terrain in flat smooth_slope rough_slope discrete stairs; do mv "$tmp/terrain_$terrain.png" "$out/"; done
  echo "clip: $out/terrain_{flat,smooth_slope,rough_slope,discrete,stairs}.png"
}

if [ "${1:-}" = --frames ]; then
  [ $# = 1 ] || fail "--frames takes nothing after it"
  frames
else
  [ $# -gt 0 ] || set -- a1
  for robot in "$@"; do clip_of "$robot" > /dev/null; done  # every name known before any video
  for robot in "$@"; do clip "$robot"; done
fi
