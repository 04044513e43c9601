#!/usr/bin/env bash
# Builds the libFuzzer targets (the file readers, `relief render`, the JSON writer) with clang and runs each for
# ${RELIEF_FUZZ_SECONDS:-60} seconds from its seed corpus. A crash, leak or sanitizer report fails.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir=${RELIEF_FUZZ_BUILD_DIR:-build-fuzz}
CXX=clang++ cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRELIEF_FUZZ=ON \
  -DRELIEF_BUILD_SIM=OFF -DRELIEF_BUILD_CLI=OFF -DRELIEF_BUILD_TESTS=OFF -DRELIEF_BUILD_BENCH=OFF -DRELIEF_ROS=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_OpenCL=ON > /dev/null
cmake --build "$build_dir" --target relief_fuzz -j"$(nproc)"
seconds=${RELIEF_FUZZ_SECONDS:-60}
for name in pcd ply kitti poses config render json point_cloud2; do
  corpus=$(mktemp -d)
  cp tests/fuzz/corpus/$name/* "$corpus"/
  dict=()
  [[ -f tests/fuzz/$name.dict ]] && dict=(-dict=tests/fuzz/$name.dict)
  echo "fuzz_$name: ${seconds}s"
  log=$(mktemp)
  status=0
  "$build_dir/tests/fuzz/fuzz_$name" "${dict[@]}" -max_total_time="$seconds" -print_final_stats=1 \
    "$corpus" > "$log" 2>&1 || status=$?
  grep -E "stat::number_of_executed_units|ERROR|SUMMARY|crash-" "$log" || true
  if [[ $status -ne 0 ]]; then tail -40 "$log"; fi
  rm -rf "$corpus" "$log"
  if [[ $status -ne 0 ]]; then echo "fuzz_$name failed (exit $status)"; exit 1; fi
done
