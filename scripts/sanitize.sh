#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DRELIEF_SANITIZE=ON, -O1 with debug info) in ${RELIEF_SANITIZE_DIR:-build-sanitize} and runs
# every test under them; any report fails the run. .ci/run calls it after scripts/test.sh.
# Extra arguments go to CMake's configure step. docs/reliability.md has the figures.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build_dir=${RELIEF_SANITIZE_DIR:-build-sanitize}
# The benchmarks are not tests (their smoke run times nothing) and would double the build.
cmake -S . -B "$build_dir" -G Ninja -DRELIEF_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DRELIEF_BUILD_BENCH=OFF "$@"
cmake --build "$build_dir" -j"$(nproc)"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:check_initialization_order=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# tests/package builds an outside project against the installed, instrumented static libraries;
# it has to link the sanitizer runtimes too (CMake reads these on that project's first configure).
export CXXFLAGS="-fsanitize=address,undefined" LDFLAGS="-fsanitize=address,undefined"
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)" --timeout 1800
