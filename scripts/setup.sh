#!/usr/bin/env bash
# Installs the Debian packages ftquad needs, only those missing. Run as root (or with sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libmujoco-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libglfw3-dev ffmpeg xvfb xauth      # `ftquad play`: window, mp4, rendering with no display
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev libopenblas0-pthread   # without OpenBLAS LibTorch's matrix work is ~14x slower
  libsodium-dev                       # HMAC tags of the robot protocol (--key-file)
  libtinyxml2-dev                     # reading robot models' classes (feet given as BODY/CLASS)
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module and its tests
  chromium                            # the report test opens the HTML report headless
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
