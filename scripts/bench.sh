#!/usr/bin/env bash
# Builds and runs relief's benchmark suite (bench/), writes the JSON results and the machine's
# state into ${RELIEF_BENCH_OUT:-docs/bench}, then draws the plots there and regenerates the tables
# of docs/benchmarks.md (scripts/plot_bench.py). The PCL peer is built and run when PCL is installed
# (scripts/setup.sh --with-pcl).
#
# Environment:
#   RELIEF_BUILD_DIR          build folder (default build-bench)
#   RELIEF_BENCH_OUT          results folder (default docs/bench)
#   RELIEF_BENCH_FILTER       --benchmark_filter regex (default: everything)
#   RELIEF_BENCH_REPETITIONS  repetitions per benchmark, of which the median is kept (default 5)
#   RELIEF_BENCH_MIN_TIME     seconds per repetition (default 0.2)
#   RELIEF_BENCH_DOC          Markdown file whose tables are regenerated (default
#                             docs/benchmarks.md; empty: plots and JSON only)
# Extra arguments go to CMake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${RELIEF_BUILD_DIR:-build-bench}
out_dir=${RELIEF_BENCH_OUT:-docs/bench}
filter=${RELIEF_BENCH_FILTER:-.}
repetitions=${RELIEF_BENCH_REPETITIONS:-5}
min_time=${RELIEF_BENCH_MIN_TIME:-0.2}

cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRELIEF_BUILD_BENCH=ON -DRELIEF_BENCH_PCL=ON "$@"
targets=(relief_bench)
# Not grep -q: it would stop reading, and ninja's broken pipe fails the test under pipefail.
if ninja -C "$build_dir" -t targets all 2>/dev/null | grep '^relief_bench_pcl:' >/dev/null; then targets+=(relief_bench_pcl); fi
cmake --build "$build_dir" -j"$(nproc)" --target "${targets[@]}"

mkdir -p "$out_dir"
machine="$out_dir/machine.txt"
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD 2>/dev/null || echo ' (with local changes)')"
  echo "cpu: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores"
  echo "memory: $(free -g | awk '/^Mem:/ {print $2}') GiB"
  echo "compiler: $(c++ --version | head -1)"
  echo "opencl: $(clinfo -l 2>/dev/null | tr '\n' ' ' | tr -s ' ' || echo none)"
  echo "load average (1, 5, 15 min) before: $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$machine"

run() {  # program json-name filter
  "$build_dir/bench/$1" --benchmark_filter="$3" --benchmark_repetitions="$repetitions" \
    --benchmark_report_aggregates_only=true --benchmark_min_time="$min_time" \
    --benchmark_out="$out_dir/$2.json" --benchmark_out_format=json
}
rm -f "$out_dir/relief.json" "$out_dir/opencl.json" "$out_dir/pcl.json" "$out_dir/sim.json"
if [[ "$filter" == . ]]; then
  # The OpenCL backend runs in a process of its own, so that a driver that fails cannot take the
  # CPU results with it.
  run relief_bench relief -/opencl/
  run relief_bench opencl /opencl/ || echo "bench.sh: the OpenCL benchmarks failed (exit $?)" >&2
else
  run relief_bench relief "$filter"
fi
if [[ " ${targets[*]} " == *" relief_bench_pcl "* ]]; then
  run relief_bench_pcl pcl "$filter"
fi
echo "load average (1, 5, 15 min) after: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$machine"

doc=${RELIEF_BENCH_DOC-docs/benchmarks.md}
doc_args=()
[[ -n "$doc" ]] && doc_args=(--doc "$doc")
# Debian's python3-matplotlib lives in the system interpreter, which a pyenv or venv may shadow.
python=python3
python3 -c 'import matplotlib' 2>/dev/null || python=/usr/bin/python3
"$python" scripts/plot_bench.py --results "$out_dir" --plots "$out_dir" "${doc_args[@]}"
