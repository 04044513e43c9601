#include "bench_inputs.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "relief/error.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::bench {

const sim::Scene& scene() {
  static const sim::Scene s = sim::Scene::preset("complex", kSceneSeed);
  return s;
}

const sim::Trajectory& trajectory() {
  static const sim::Trajectory t = [] {
    sim::TrajectoryOptions options;
    options.frames = kDriveFrames;
    options.position_sigma = 0.02;  // a localiser's pose noise: gives the movement update work
    options.angle_sigma = 0.002;
    options.noise_seed = 5;
    return sim::make_trajectory(scene(), options);
  }();
  return t;
}

namespace {

std::mutex& cache_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

const std::vector<std::string>& sensors() {
  static const std::vector<std::string> names = {"vlp16", "os1-64", "os1-64-2048", "os1-128"};
  return names;
}

const Drive& drive(const std::string& sensor) {
  static std::map<std::string, Drive> cache;
  std::lock_guard lock(cache_mutex());
  if (auto it = cache.find(sensor); it != cache.end()) return it->second;
  const sim::Scanner scanner(scene(), sim::LidarModel::preset(sensor));
  Drive d;
  for (int k = 0; k < kDriveFrames; ++k) {
    d.poses.push_back(trajectory().poses[k]);
    d.scans.push_back(scanner.scan(trajectory().true_poses[k], kScanSeed, std::uint64_t(k)));
  }
  return cache.emplace(sensor, std::move(d)).first->second;
}

const std::vector<float>& cloud_of_size(std::size_t points) {
  static std::vector<float> pool;
  static std::map<std::size_t, std::vector<float>> cache;
  {
    std::lock_guard lock(cache_mutex());
    if (auto it = cache.find(points); it != cache.end()) return it->second;
  }
  const std::size_t max_points = std::size_t(1) << 20;
  if (points == 0 || points > max_points) throw Error("cloud_of_size: 1 to 2^20 points");
  if (pool.empty()) {
    const sim::Scanner scanner(scene(), sim::LidarModel::preset("os1-128"));
    for (std::uint64_t seed = kScanSeed; pool.size() < 4 * max_points; ++seed) {
      const sim::Scan scan = scanner.scan(trajectory().true_poses[0], seed, 0);
      pool.insert(pool.end(), scan.xyzi.begin(), scan.xyzi.end());
    }
  }
  const std::size_t pool_points = pool.size() / 4;
  std::vector<float> out(4 * points);
  for (std::size_t i = 0; i < points; ++i) {
    const std::size_t j = i * pool_points / points;  // even subsampling keeps the spatial spread
    std::copy_n(pool.begin() + std::ptrdiff_t(4 * j), 4, out.begin() + std::ptrdiff_t(4 * i));
  }
  std::lock_guard lock(cache_mutex());
  return cache.emplace(points, std::move(out)).first->second;
}

PointCloudView view_of(const std::vector<float>& xyzi) { return {xyzi.data(), xyzi.size() / 4, 4 * sizeof(float)}; }

Config make_config(const std::string& sensor, const std::string& backend, double map_length) {
  Config config;
  config.sensor = sim::LidarModel::preset(sensor).sensor_model();
  config.robot.sensor_height = trajectory().sensor_height;
  config.backend = backend;
  config.threads = 0;  // OpenMP's setting, which use_threads makes the benchmark's
  if (map_length > 0) config.map.length = map_length;
  return config;
}

std::unique_ptr<Backend> try_backend(benchmark::State& state, const Config& config) {
  try {
    return make_backend(config);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

void load_frame(Backend& backend, const Config& config, const Pose& pose, FrameLayers& frame) {
  backend.load_frame(frame);
  frame.place_robot(pose, config.robot.sensor_height);
}

GroundPrior ground_prior(const FrameLayers& frame, const Pose& pose) {
  return {frame.robot_xy, frame.base_height, pose.T_world_sensor.linear().col(2)};
}

std::size_t ping_pong(std::size_t k) {
  const std::size_t period = 2 * (kDriveFrames - 1);
  const std::size_t m = k % period;
  return m < std::size_t(kDriveFrames) ? m : period - m;
}

Pose pose_at(const Drive& d, std::size_t k) {
  Pose pose = d.poses[ping_pong(k)];
  pose.stamp = 0.1 * double(k);
  return pose;
}

std::int64_t map_cells(const Config& config) {
  const std::int64_t side = std::int64_t(std::max(1.0, std::round(config.map.length / config.map.resolution)));
  return side * side;
}

void use_threads(int threads) { omp_set_num_threads(threads); }

}  // namespace relief::bench
