#!/usr/bin/env bash
# Installs the Debian packages ftquad needs to build (only those missing; run as root or with
# sudo). With FTQUAD_TEST=1 (`make test`) also what only the tests run: a headless browser,
# a display, a load generator, protoc, clang-format, the ONNX runtime from npm and the
# Python peers' packages. Argument: the build folder (default build).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libmujoco-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libglfw3-dev ffmpeg                 # `ftquad play`: window, mp4
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev libopenblas0-pthread   # without OpenBLAS LibTorch's matrix work is ~14x slower
  libgloo-dev                         # c10d's Gloo headers: data-parallel training
  python3-torch                       # torchrun (launching ranks), examples/python
  python3-torchvision python3-git     # what rsl-rl-lib declares, Debian's beside its torch
  python3-venv                        # build/venv: the Python packages of requirements-python.txt
  libsodium-dev                       # HMAC tags of the robot protocol (--key-file)
  zlib1g-dev                          # the robot protocol's CRC-32
  libtinyxml2-dev                     # reading robot models' classes (feet given as BODY/CLASS)
  cyclonedds-dev cyclonedds-tools     # the Go2's DDS (Cyclone 0.10.2, as Unitree's SDK 2) and idlc
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module and its tests
  python3-onnx                        # ftquad export --format onnx
)
test=0
[ "${FTQUAD_TEST:-0}" = 1 ] && test=1
[ $test = 1 ] && packages+=(
  xvfb xauth                          # `ftquad play --headless` with no display (xvfb-run)
  chromium                            # the report test opens the HTML report headless
  stress-ng                           # the test that loads every core
  protobuf-compiler                   # protoc --decode_raw: the TensorBoard test's independent decoder
  clang-format                        # make format-check (CI): the sources in .clang-format's style
)
# `make fuzz` only: clang and its libFuzzer runtime.
[ "${FTQUAD_FUZZ:-0}" = 1 ] && packages+=(clang libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ $test = 1 ]; then
  command -v node > /dev/null || missing+=(nodejs)   # the ONNX test's runtime (a machine may
  command -v npm > /dev/null || missing+=(npm)       # have Node from elsewhere: then keep it)
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# An ONNX runtime no one here wrote, for the ONNX export's test, into the build folder. Its
# install script would fetch optional GPU libraries from elsewhere; the CPU runtime is in
# the package itself.
build="${1:-build}"
if [ $test = 1 ] && [ ! -d "$build/npm/node_modules/onnxruntime-node" ]; then
  echo "setup: npm install onnxruntime-node into $build/npm"
  mkdir -p "$build/npm"
  npm install --ignore-scripts --silent --prefix "$build/npm" onnxruntime-node ||
    echo "setup: npm could not install onnxruntime-node; the ONNX runtime test will be skipped"
fi
# The Python side's packages (requirements-python.txt, exact versions) from PyPI into a
# virtual environment of Debian's python3 that sees its system packages (numpy, torch: the
# module is built for them), never into the system's Python. Reinstalled when the file changes.
venv="$build/venv"
requirements="$(dirname "$0")/../requirements-python.txt"
if [ $test = 1 ] && ! cmp -s "$requirements" "$venv/requirements-python.txt"; then
  echo "setup: pip install -r requirements-python.txt into $venv"
  mkdir -p "$build"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  if ! log=$("$venv/bin/pip" install --quiet --disable-pip-version-check -r "$requirements" 2>&1); then
    missing_pkg=$(sed -n 's/.*No matching distribution found for \([^ ]*\).*/\1/p' <<< "$log" | head -1)
    if [ -n "$missing_pkg" ]; then
      echo "setup: PyPI has no $missing_pkg (requirements-python.txt)" >&2
    else
      echo "setup: pip could not install requirements-python.txt: $(tail -1 <<< "$log")" >&2
    fi
    exit 2
  fi
  cp "$requirements" "$venv/requirements-python.txt"
fi
# The Go2 tests' peer: Unitree's own Python SDK 2 (requirements-dds.txt, exact versions, no
# other dependencies: opencv is for its video client, which the tests do not use) over the
# Python binding cyclonedds 0.10.2, which PyPI has only as source: it builds against
# Debian's library when CYCLONEDDS_HOME is a folder whose include, lib and bin are Debian's
# (its multiarch layout is not found otherwise). Reinstalled when the file changes.
dds_requirements="$(dirname "$0")/../requirements-dds.txt"
if [ $test = 1 ] && ! cmp -s "$dds_requirements" "$venv/requirements-dds.txt"; then
  echo "setup: pip install -r requirements-dds.txt into $venv (cyclonedds built against Debian's)"
  home="$build/cyclonedds-home"
  mkdir -p "$home"
  ln -sfn /usr/include "$home/include"
  ln -sfn "/usr/lib/$(gcc -print-multiarch)" "$home/lib"
  ln -sfn /usr/bin "$home/bin"
  if ! log=$(CYCLONEDDS_HOME="$(realpath "$home")" "$venv/bin/pip" install --quiet --disable-pip-version-check \
      --no-deps -r "$dds_requirements" 2>&1); then
    echo "setup: pip could not install requirements-dds.txt: $(tail -1 <<< "$log")" >&2
    exit 2
  fi
  cp "$dds_requirements" "$venv/requirements-dds.txt"
fi
# The A1 and Go1 tests' second reference: Unitree's binding of its UDP SDK
# (requirements-legged-sdk.txt, --no-deps), a wheel for CPython 3.11 on x86-64 alone; where pip
# finds none for this Python and machine, the tests that use it skip. Reinstalled when the file
# changes.
sdk_requirements="$(dirname "$0")/../requirements-legged-sdk.txt"
if [ $test = 1 ] && ! cmp -s "$sdk_requirements" "$venv/requirements-legged-sdk.txt"; then
  echo "setup: pip install -r requirements-legged-sdk.txt into $venv"
  if "$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps -r "$sdk_requirements"; then
    cp "$sdk_requirements" "$venv/requirements-legged-sdk.txt"
  else
    echo "setup: no unitree-legged-sdk wheel for this Python and machine; the tests that use it will be skipped" >&2
  fi
fi
# MuJoCo 4 (the default; `make build MUJOCO=2` takes Debian's 2.2.2 instead): the library and
# headers of PyPI's mujoco-core wheel, pinned, in a virtual environment of Debian's python3 in
# the build folder, linked at BUILD/mujoco4 (found at run time by the binaries' rpath, with
# no Python). Reinstalled when the pin changes.
MUJOCO4_VERSION=4.1.0
if [ "${FTQUAD_MUJOCO:-4}" = 4 ] && ! cmp -s <(echo "$MUJOCO4_VERSION") "$build/mujoco4.version"; then
  echo "setup: pip install mujoco-core==$MUJOCO4_VERSION into $build/venv"
  mkdir -p "$build"
  [ -x "$venv/bin/pip" ] || /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps "mujoco-core==$MUJOCO4_VERSION" ||
    { echo "setup: could not install mujoco-core==$MUJOCO4_VERSION from PyPI (make build MUJOCO=2 builds on Debian's 2.2.2 instead)" >&2; exit 2; }
  ln -sfn "$("$venv/bin/python" -c 'import os, sysconfig; print(os.path.join(sysconfig.get_paths()["platlib"], "mujoco"))')" "$build/mujoco4"
  echo "$MUJOCO4_VERSION" > "$build/mujoco4.version"
fi
