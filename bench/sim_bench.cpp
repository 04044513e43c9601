// The Embree simulator's throughput: one full turn of each sensor of the suite from the first
// pose of the benchmark drive (docs/benchmarks.md). Names: sim/scan/<sensor>/threads:<n>.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>

#include "bench_inputs.hpp"

namespace relief::bench {

namespace {

void scan(benchmark::State& state, const std::string& sensor, int threads) {
  use_threads(threads);
  const sim::LidarModel model = sim::LidarModel::preset(sensor);
  const sim::Scanner scanner(scene(), model);  // BVH built once, outside the timed loop
  scanner.scan(trajectory().true_poses[0], kScanSeed);  // warm-up: first touches, thread start
  std::uint64_t frame = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const sim::Scan s = scanner.scan(trajectory().true_poses[0], kScanSeed, frame++);
    points = s.size();
    benchmark::DoNotOptimize(s.xyzi.data());
  }
  const double rays = double(model.beams()) * model.columns;
  state.counters["rays/s"] = benchmark::Counter(rays, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rays"] = rays;
  state.counters["scan_points"] = double(points);
}

const bool registered = [] {
  for (const std::string& sensor : sensors())
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(("sim/scan/" + sensor + "/threads:" + std::to_string(threads)).c_str(),
                                   [=](benchmark::State& state) { scan(state, sensor, threads); })
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace

}  // namespace relief::bench
