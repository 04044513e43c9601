// Per-stage times of both backends on a simulated drive: not a test of correctness, so disabled by
// default. docs/opencl.md quotes its output; run it with
//   relief_test_opencl --gtest_also_run_disabled_tests --gtest_filter='*StageTimes*'
// (RELIEF_TIMING_FRAMES, RELIEF_TIMING_SENSOR and RELIEF_TIMING_LENGTH change the drive).
#include <gtest/gtest.h>

#if RELIEF_TEST_WITH_SIM

#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "opencl_test_support.hpp"
#include "relief/pipeline.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

using namespace relief;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

TEST(OpenClTiming, DISABLED_StageTimes) {
  const char* frames_env = std::getenv("RELIEF_TIMING_FRAMES");
  const char* sensor_env = std::getenv("RELIEF_TIMING_SENSOR");
  const char* length_env = std::getenv("RELIEF_TIMING_LENGTH");
  const int frames = frames_env ? std::atoi(frames_env) : 30;
  const sim::Scene scene = sim::Scene::preset("complex", 3);
  const sim::LidarModel lidar = sim::LidarModel::preset(sensor_env ? sensor_env : "os1-64");
  Config config;
  config.sensor = lidar.sensor_model();
  if (length_env) config.map.length = std::atof(length_env);
  sim::TrajectoryOptions options;
  options.frames = frames;
  options.speed = 1.0;
  const sim::Trajectory trajectory = sim::make_trajectory(scene, options);
  const sim::Scanner scanner(scene, lidar);
  std::vector<sim::Scan> scans;
  for (int f = 0; f < frames; ++f) scans.push_back(scanner.scan(trajectory.true_poses[std::size_t(f)], 3, std::uint64_t(f)));

  std::map<std::string, std::map<std::string, std::vector<double>>> times;  // backend -> stage -> ms
  std::vector<std::string> order;
  for (const char* backend : {"cpu", "opencl"}) {
    Config c = config;
    c.backend = backend;
    Pipeline pipeline(c);
    for (int f = 0; f < frames; ++f) {
      const FrameResult r = pipeline.process(scans[std::size_t(f)].view(), trajectory.poses[std::size_t(f)]);
      if (f < 3) continue;  // warm-up: first launches, page faults
      for (const auto& [stage, ms] : r.timing_ms) {
        if (std::find(order.begin(), order.end(), stage) == order.end()) order.push_back(stage);
        times[backend][stage].push_back(ms);
      }
    }
  }
  std::printf("%d frames of %s (%zu points), %.0f m map at %.2f m, %d OpenMP threads; medians in ms\n", frames,
              lidar.name.c_str(), scans.back().size(), config.map.length, config.map.resolution, omp_get_max_threads());
  std::printf("| stage | cpu (OpenMP) | opencl | ratio |\n|---|---|---|---|\n");
  for (const std::string& stage : order) {
    const double a = median(times["cpu"][stage]), b = median(times["opencl"][stage]);
    std::printf("| %s | %.3f | %.3f | %.2f |\n", stage.c_str(), a, b, a > 0 ? b / a : 0.0);
  }
}

#endif  // RELIEF_TEST_WITH_SIM
