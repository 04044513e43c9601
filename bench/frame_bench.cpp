// The whole frame, Pipeline::process, as a robot calls it: a drive of scans, each at its own
// pose, driven back and forth (frames 0..9, 9..0, ...) so the map moves about one cell a frame.
// Names:
//   frame/<backend>/<sensor>/threads:<n>
//   map_sweep/frame/<backend>/map:<metres>/threads:<n>       (os1-64 drive)
//   point_sweep/frame/<backend>/points:<n>/threads:<n>       (merged os1-128 cloud, fixed pose)
//   gpu_goal/frame/<backend>/os1-128-2048/map:50/threads:<n|all> (issue 14's GPU goal: an
//                                       OS1-128 at 2048 columns into a 50 m map; all: every core)
// Counters <stage>_ms are FrameResult::timing_ms averaged over the iterations.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <map>

#include "bench_inputs.hpp"
#include "relief/error.hpp"
#include "relief/pipeline.hpp"

namespace relief::bench {

namespace {

std::unique_ptr<Pipeline> try_pipeline(benchmark::State& state, const Config& config) {
  try {
    return std::make_unique<Pipeline>(config);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

// `next(k)` gives the cloud and pose of iteration k; the first `warm` are not timed.
template <typename Next>
void run_frames(benchmark::State& state, const Config& config, int threads, std::size_t warm, Next next) {
  use_threads(threads);
  const std::unique_ptr<Pipeline> pipeline = try_pipeline(state, config);
  if (!pipeline) return;
  std::size_t k = 0;
  for (; k < warm; ++k) {
    const auto [cloud, pose] = next(k);
    pipeline->process(cloud, pose);
  }
  std::map<std::string, double> stage_ms;  // summed over the iterations
  std::int64_t points = 0, obstacles = 0;
  for (auto _ : state) {
    const auto [cloud, pose] = next(k++);
    const FrameResult result = pipeline->process(cloud, pose);
    points += std::int64_t(cloud.size());
    obstacles = std::int64_t(result.positives.size() + result.negatives.size() + result.trenches.size());
    result.timing_ms.for_each([&](const std::string& name, double ms) { stage_ms[name] += ms; });
  }
  const double iterations = double(state.iterations());
  for (const auto& [name, ms] : stage_ms)
    state.counters[name + "_ms"] = benchmark::Counter(ms, benchmark::Counter::kAvgIterations);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
  state.counters["cells/s"] = benchmark::Counter(double(map_cells(config)) * iterations, benchmark::Counter::kIsRate);
  state.counters["scan_points"] = iterations > 0 ? double(points) / iterations : 0.0;
  state.counters["map_cells"] = double(map_cells(config));
  state.counters["obstacles"] = double(obstacles);
}

void run_drive(benchmark::State& state, const Config& config, const std::string& sensor, int threads) {
  const Drive& d = drive(sensor);
  run_frames(state, config, threads, kDriveFrames, [&](std::size_t k) {
    return std::pair{d.scans[ping_pong(k)].view(), pose_at(d, k)};
  });
}

void run_cloud(benchmark::State& state, const Config& config, std::size_t points, int threads) {
  const Drive& d = drive("os1-128");
  const PointCloudView cloud = view_of(cloud_of_size(points));
  run_frames(state, config, threads, 3, [&](std::size_t k) {
    Pose pose = d.poses[0];
    pose.stamp = 0.1 * double(k);
    return std::pair{cloud, pose};
  });
}

template <typename F>
void add(const std::string& name, F fn) {
  benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
  for (const std::string backend : {"cpu", "opencl"}) {
    for (const std::string& sensor : sensors())
      for (int threads : {1, 2})
        add("frame/" + backend + "/" + sensor + "/threads:" + std::to_string(threads),
            [=](benchmark::State& state) { run_drive(state, make_config(sensor, backend), sensor, threads); });
    for (int length : {10, 20, 40, 60, 80, 100})
      for (int threads : {1, 2})
        add("map_sweep/frame/" + backend + "/map:" + std::to_string(length) + "/threads:" + std::to_string(threads),
            [=](benchmark::State& state) { run_drive(state, make_config("os1-64", backend, length), "os1-64", threads); });
    // threads:all is one thread per core: the CPU backend a GPU is measured against.
    for (const int threads : {1, 2, 0})
      add("gpu_goal/frame/" + backend + "/os1-128-2048/map:50/threads:" + (threads ? std::to_string(threads) : "all"),
          [=](benchmark::State& state) {
            run_drive(state, make_config("os1-128-2048", backend, 50), "os1-128-2048",
                      threads ? threads : omp_get_num_procs());
          });
    for (int shift = 14; shift <= 20; ++shift)
      for (int threads : {1, 2})
        add("point_sweep/frame/" + backend + "/points:" + std::to_string(1 << shift) + "/threads:" +
                std::to_string(threads),
            [=](benchmark::State& state) {
              run_cloud(state, make_config("os1-128", backend), std::size_t(1) << shift, threads);
            });
  }
  return true;
}();

}  // namespace

}  // namespace relief::bench
