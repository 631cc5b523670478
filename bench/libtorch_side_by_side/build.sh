#!/usr/bin/env bash
# Builds update_bench.cpp twice, into $WORK (default /tmp/libtorch_side_by_side):
#   update_bench_old  against Debian's LibTorch 1.13 (libtorch-dev: /usr/include/torch, -ltorch_cpu -lc10)
#   update_bench_new  against the LibTorch inside PyPI's torch wheel, in the venv $VENV
#
# Environment (all optional):
#   WORK         output folder (/tmp/libtorch_side_by_side)
#   VENV         virtual environment holding the wheel (/tmp/venv-torch); made if missing
#   TORCH_WHEEL  pip requirement for the wheel (torch==2.15.0)
#   CUDA_RT      pip requirement for the two CUDA libraries libtorch_cpu.so links against
#                even for CPU work (libcudart.so.13, libcupti.so.13): (cuda-toolkit[cudart,cupti]==13.2.2)
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
work=${WORK:-/tmp/libtorch_side_by_side}
venv=${VENV:-/tmp/venv-torch}
wheel=${TORCH_WHEEL:-torch==2.15.0}
cuda_rt=${CUDA_RT:-cuda-toolkit[cudart,cupti]==13.2.2}
mkdir -p "$work"

# 1. The wheel without its CUDA dependencies (several GB), then only the two CUDA runtime
#    libraries that libtorch_cpu.so names as NEEDED; no GPU is used.
if [[ ! -x $venv/bin/python ]]; then /usr/bin/python3 -m venv "$venv"; fi
if ! "$venv/bin/python" -m pip show torch >/dev/null 2>&1; then "$venv/bin/python" -m pip install -q --no-deps "$wheel"; fi
if ! "$venv/bin/python" -m pip show nvidia-cuda-runtime >/dev/null 2>&1; then
  "$venv/bin/python" -m pip install -q "$cuda_rt"
fi
site=$("$venv/bin/python" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
tdir=$site/torch
[[ -f $tdir/lib/libtorch_cpu.so && -f $tdir/lib/libc10.so && -d $tdir/include/torch ]] ||
  { echo "the wheel has no LibTorch in $tdir (include/, lib/libtorch_cpu.so, lib/libc10.so)" >&2; exit 1; }
if ldd "$tdir/lib/libtorch_cpu.so" | grep -q "not found"; then
  echo "libtorch_cpu.so has unresolved libraries:" >&2; ldd "$tdir/lib/libtorch_cpu.so" | grep "not found" >&2; exit 1
fi

# 2. The C++ ABI of each library. `import torch` in the venv needs cuDNN (libtorch_python
#    links libtorch_cuda), so torch._C._GLIBCXX_USE_CXX11_ABI cannot be read without the
#    whole CUDA stack: the ABI is read from the libraries' symbols instead (old-ABI
#    std::string symbols are _ZNSs...; new-ABI ones name std::__cxx11).
abi_of() {
  local old new
  old=$(nm -D --defined-only "$1" | grep -c ' _ZNSs\| _ZNKSs' || true)
  new=$(nm -D --defined-only "$1" | grep -c '__cxx11' || true)
  if ((new > 0 && old == 0)); then echo 1; elif ((old > 0 && new == 0)); then echo 0; else echo "?($old/$new)"; fi
}
abi_old=$(abi_of /usr/lib/x86_64-linux-gnu/libc10.so)
abi_new=$(abi_of "$tdir/lib/libc10.so")
echo "C++ ABI: Debian libc10 $abi_old, wheel libc10 $abi_new"
[[ $abi_old == [01] && $abi_new == [01] ]] || { echo "cannot tell a library's C++ ABI" >&2; exit 1; }

common=(-O2 -DNDEBUG -Wall -Wextra -Wno-unused-parameter)
# Debian's 1.13: its TorchConfig.cmake sets -D_GLIBCXX_USE_CXX11_ABI=1; C++17 as ftquad.
g++ -std=c++17 "${common[@]}" -D_GLIBCXX_USE_CXX11_ABI="$abi_old" \
  -I/usr/include/torch/csrc/api/include "$here/update_bench.cpp" -o "$work/update_bench_old" \
  -ltorch -ltorch_cpu -lc10
# The wheel: its TorchConfig.cmake asks for C++20. libtorch.so is left out: it links
# libtorch_cuda.so (cuDNN, NCCL, ...); the CPU kernels live in libtorch_cpu.so.
g++ -std=c++20 "${common[@]}" -D_GLIBCXX_USE_CXX11_ABI="$abi_new" \
  -I"$tdir/include" -I"$tdir/include/torch/csrc/api/include" "$here/update_bench.cpp" -o "$work/update_bench_new" \
  -L"$tdir/lib" -Wl,--no-as-needed -ltorch_cpu -lc10 -Wl,--as-needed -Wl,-rpath,"$tdir/lib"

{
  echo "wheel: $("$venv/bin/python" -m pip show torch | grep ^Version) ($tdir)"
  echo "debian: $(dpkg-query -W -f '${Package} ${Version}' libtorch1.13 2>/dev/null)"
  echo "abi: old $abi_old new $abi_new"
  echo "g++: $(g++ --version | head -1)"
} >"$work/build_info.txt"
cat "$work/build_info.txt"
