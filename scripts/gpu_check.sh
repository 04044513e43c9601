#!/usr/bin/env bash
# The OpenCL backend on a GPU machine that has none of relief's Debian packages and no network
# (the development `device` tool's NVIDIA machines): the OpenCL test suite and the frame benchmark
# at issue 14's goal size (docs/opencl.md, "On a GPU").
#
#   bash scripts/gpu_check.sh pack        here, after the README's build (build/ holds the binaries):
#                                         .gpu/relief-gpu.tar.xz with the test and benchmark
#                                         programs, relief's libraries and the shared libraries
#                                         they load (glibc's excepted), the OpenCL ICD loader too
#   bash scripts/gpu_check.sh run [DIR]   there, with .gpu carried: unpacks, registers the NVIDIA
#                                         driver's OpenCL library with the carried ICD loader, runs
#                                         relief_test_opencl and the gpu_goal benchmarks, and writes
#                                         nvidia-smi.txt, tests.log, bench.json and bench.log to
#                                         DIR (default $OUT, else /tmp/relief-gpu-out)
#
# RELIEF_OPENCL_DEVICE (default NVIDIA) picks the device. Without an NVIDIA OpenCL library the ICD
# loader reads the system's vendors, so `RELIEF_OPENCL_DEVICE=pocl bash scripts/gpu_check.sh run`
# is a dry run on a machine with PoCL.
set -euo pipefail
cd "$(dirname "$0")/.."

pack() {
  local programs=(build/tests/relief_test_opencl build/bench/relief_bench)
  for p in "${programs[@]}"; do
    [ -x "$p" ] || { echo "gpu_check: $p is missing: build first (README)" >&2; exit 1; }
  done
  local stage
  stage=$(mktemp -d)
  mkdir -p "$stage/bin" "$stage/lib" .gpu
  cp "${programs[@]}" "$stage/bin/"
  # Every shared library the programs load but glibc's own, which the GPU machine has (a newer one:
  # programs built against Debian 12's glibc 2.36 run on it).
  ldd "${programs[@]}" | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u |
    grep -v -E '/(libc|libm|libpthread|libdl|librt)\.so|/ld-linux' |
    while read -r lib; do cp -L "$lib" "$stage/lib/"; done
  tar -C "$stage" -cJf .gpu/relief-gpu.tar.xz bin lib
  rm -rf "$stage"
  du -h .gpu/relief-gpu.tar.xz
}

run() {
  local out=${1:-${OUT:-/tmp/relief-gpu-out}} root=/tmp/relief-gpu
  mkdir -p "$out" "$root"
  tar -C "$root" -xJf .gpu/relief-gpu.tar.xz
  export LD_LIBRARY_PATH="$root/lib"
  local lib
  # (awk reads to the end: a reader that stops early fails the pipeline under pipefail)
  lib=$(ldconfig -p | awk '/libnvidia-opencl\.so/ && !found {print $NF; found = 1}')
  [ -n "$lib" ] || lib=$(find /usr/local/nvidia /usr/lib /usr/lib64 -name 'libnvidia-opencl.so*' 2>/dev/null |
                         awk '!found {print; found = 1}' || true)
  if [ -n "$lib" ]; then
    mkdir -p "$root/icd"
    echo "$lib" > "$root/icd/nvidia.icd"
    export OCL_ICD_VENDORS="$root/icd"
  fi
  export RELIEF_OPENCL_DEVICE=${RELIEF_OPENCL_DEVICE:-NVIDIA}
  { nvidia-smi -L || true; echo "OpenCL library: ${lib:-none, the system ICD vendors}"; } > "$out/nvidia-smi.txt" 2>&1
  cat "$out/nvidia-smi.txt"
  local status=0
  # The OpenCL suite against the CPU backend on this machine, then the frame at the goal's size on
  # both backends (the CPU's on one thread, two and every core).
  "$root/bin/relief_test_opencl" 2>&1 | tee "$out/tests.log" || status=1
  "$root/bin/relief_bench" --benchmark_filter='gpu_goal/frame/|^frame/(cpu|opencl)/os1-128/' \
    --benchmark_out="$out/bench.json" --benchmark_out_format=json 2>&1 | tee "$out/bench.log" || status=1
  return $status
}

case "${1:-}" in
  pack) pack ;;
  run) run "${2:-}" ;;
  *) echo "usage: bash scripts/gpu_check.sh pack | run [DIR]" >&2; exit 2 ;;
esac
