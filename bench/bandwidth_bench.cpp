// The memory-bandwidth reference the stages are compared with, measured in the same run:
//   reference/scan_copy/<sensor>/threads:<n>       copy a scan's bytes (16 per point) once
//   reference/scan_copy/points:<n>/threads:<n>     the same for the point-sweep clouds
//   reference/map_touch/map:<metres>/threads:<n>   read every layer of a map and write a copy
// A stage's "x bandwidth" is its time over the reference that moves the bytes it must at least
// move (scripts/plot_bench.py; docs/benchmarks.md says which reference each stage gets).
#include <benchmark/benchmark.h>

#include <omp.h>

#include <cstring>

#include "bench_inputs.hpp"
#include "relief/elevation_map.hpp"

namespace relief::bench {

namespace {

// Copies `bytes` from src to dst in one contiguous chunk per OpenMP thread.
void parallel_copy(const std::byte* src, std::byte* dst, std::size_t bytes) {
#pragma omp parallel
  {
    const std::size_t threads = std::size_t(omp_get_num_threads()), t = std::size_t(omp_get_thread_num());
    const std::size_t lo = bytes * t / threads, hi = bytes * (t + 1) / threads;
    std::memcpy(dst + lo, src + lo, hi - lo);
  }
}

void run_scan_copy(benchmark::State& state, const std::vector<float>& xyzi, int threads) {
  use_threads(threads);
  const std::size_t bytes = xyzi.size() * sizeof(float);
  std::vector<float> dst(xyzi.size());
  for (auto _ : state) {
    parallel_copy(reinterpret_cast<const std::byte*>(xyzi.data()), reinterpret_cast<std::byte*>(dst.data()), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(std::int64_t(bytes) * state.iterations());
  state.counters["points/s"] =
      benchmark::Counter(double(xyzi.size() / 4) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["scan_points"] = double(xyzi.size() / 4);
}

void run_map_touch(benchmark::State& state, double length, int threads) {
  use_threads(threads);
  const Config config = make_config("os1-64", "cpu", length);
  ElevationMap map(config.map.resolution, config.map.length, std::int64_t(config.map.max_cells));
  const std::size_t cells = std::size_t(map.size()) * map.size();
  std::vector<float> dst(cells * kLayerCount);
  for (auto _ : state) {
    for (int l = 0; l < kLayerCount; ++l)
      parallel_copy(reinterpret_cast<const std::byte*>(map.raw(Layer(l))),
                    reinterpret_cast<std::byte*>(dst.data() + cells * std::size_t(l)), cells * sizeof(float));
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(std::int64_t(cells * kLayerCount * sizeof(float)) * state.iterations());
  state.counters["cells/s"] = benchmark::Counter(double(cells) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["map_cells"] = double(cells);
}

template <typename F>
void add(const std::string& name, F fn) {
  benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
  for (int threads : {1, 2}) {
    const std::string t = "/threads:" + std::to_string(threads);
    for (const std::string& sensor : sensors())
      add("reference/scan_copy/" + sensor + t, [=](benchmark::State& state) {
        run_scan_copy(state, drive(sensor).scans[kDriveFrames - 1].xyzi, threads);
      });
    for (int shift = 14; shift <= 20; ++shift)
      add("reference/scan_copy/points:" + std::to_string(1 << shift) + t, [=](benchmark::State& state) {
        run_scan_copy(state, cloud_of_size(std::size_t(1) << shift), threads);
      });
    for (int length : {10, 20, 40, 60, 80, 100})
      add("reference/map_touch/map:" + std::to_string(length) + t,
          [=](benchmark::State& state) { run_map_touch(state, length, threads); });
  }
  return true;
}();

}  // namespace

}  // namespace relief::bench
