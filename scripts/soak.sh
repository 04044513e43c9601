#!/usr/bin/env bash
# The long soak: the reliability test's circuit drive for FRAMES frames (default 10,000, about 26
# laps of a 30 m circle; ctest runs the same test for 400). Builds relief_test_reliability in
# ${RELIEF_BUILD_DIR:-build} (Release) first. Usage: scripts/soak.sh [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${RELIEF_BUILD_DIR:-build}
frames=${1:-10000}
[[ -f "$build_dir/CMakeCache.txt" ]] || cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$(nproc)" --target relief_test_reliability
RELIEF_SOAK_FRAMES=$frames "$build_dir/tests/relief_test_reliability" --gtest_filter='Soak.*'
