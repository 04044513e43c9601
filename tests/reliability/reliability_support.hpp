#pragma once
// Shared by the reliability tests: bit-exact records of a map and of a frame's results, simulated
// drives, and the process's resident memory.
#include <bit>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "relief/relief.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::test {

// Every layer of a map, unwrapped, as raw bits (so NaN equals NaN and -0 differs from +0), with
// the map's origin.
struct MapRecord {
  Eigen::Vector2i origin{0, 0};
  std::vector<std::uint32_t> bits;
  bool operator==(const MapRecord&) const = default;
};

inline MapRecord record_map(const ElevationMap& map) {
  MapRecord r;
  r.origin = map.origin_index();
  for (int l = 0; l < kLayerCount; ++l)
    for (float v : map.layer(Layer(l))) r.bits.push_back(std::bit_cast<std::uint32_t>(v));
  return r;
}

// Everything a frame produced except its timings: every number of every obstacle, the counters,
// the detection layers and the map, as raw bits.
struct FrameRecord {
  std::vector<std::uint64_t> obstacles;
  FrameCounters counters;
  std::vector<std::uint32_t> layers;
  MapRecord map;
  bool operator==(const FrameRecord&) const = default;
};

inline FrameRecord record_frame(const Pipeline& pipeline, const FrameResult& result) {
  FrameRecord r;
  const auto put = [&](double v) { r.obstacles.push_back(std::bit_cast<std::uint64_t>(v)); };
  const auto put_vec = [&](const auto& v) {
    for (int i = 0; i < v.size(); ++i) put(v[i]);
  };
  const auto put_edge = [&](const HoleEdge& e) {
    put_vec(e.center);
    put_vec(e.ends[0]);
    put_vec(e.ends[1]);
    put(e.normal_yaw), put(e.width), put(e.base_height);
  };
  for (const PositiveObstacle& p : result.positives) {
    put_vec(p.center);
    put(p.length), put(p.width), put(p.height), put(p.yaw), put(p.ground_height), put(p.cells);
    put(p.length_is_lower_bound), put(p.width_is_lower_bound), put(p.height_is_lower_bound);
    for (const auto& corner : p.footprint) put_vec(corner);
    put(p.crossing.crossable);
  }
  for (const NegativeObstacle& n : result.negatives) {
    put_edge(n.edge);
    put(n.depth), put(n.depth_is_lower_bound), put(n.cells), put(n.crossing.crossable);
  }
  for (const Trench& t : result.trenches) {
    put_edge(t.edge);
    put(t.span), put(t.depth.value_or(-1)), put(t.cells), put(t.crossing.crossable);
  }
  r.counters = result.counters;
  const DetectionLayers& d = pipeline.layers();
  for (float g : d.ground) r.layers.push_back(std::bit_cast<std::uint32_t>(g));
  for (CellClass c : d.cls) r.layers.push_back(std::uint32_t(c));
  for (std::int32_t l : d.label) r.layers.push_back(std::uint32_t(l));
  r.map = record_map(pipeline.map());
  return r;
}

// A drive through a preset scene with its scans taken in advance (x y z intensity per point).
struct Drive {
  std::vector<Pose> poses;
  std::vector<std::vector<float>> clouds;
  Config config;
};

inline PointCloudView view(const std::vector<float>& xyzi) {
  return {xyzi.data(), xyzi.size() / 4, 4 * sizeof(float)};
}

inline Drive simulate_drive(const std::string& preset, std::uint64_t seed, int frames, double speed = 2.0) {
  const sim::Scene scene = sim::Scene::preset(preset, seed);
  const sim::LidarModel lidar = sim::LidarModel::preset("os1-64");
  const sim::Scanner scanner(scene, lidar);
  sim::TrajectoryOptions options;
  options.frames = frames;
  options.speed = speed;
  options.position_sigma = 0.01;
  options.angle_sigma = 0.002;
  options.noise_seed = seed;
  const sim::Trajectory trajectory = sim::make_trajectory(scene, options);
  Drive drive;
  drive.config.sensor = lidar.sensor_model();
  drive.config.robot.sensor_height = options.sensor_height;
  drive.poses = trajectory.poses;
  for (int f = 0; f < frames; ++f)
    drive.clouds.push_back(scanner.scan(trajectory.true_poses[f], seed, std::uint64_t(f)).xyzi);
  return drive;
}

// Runs a whole drive through a fresh Pipeline and records every frame.
inline std::vector<FrameRecord> run_drive(const Drive& drive) {
  Pipeline pipeline(drive.config);
  std::vector<FrameRecord> records;
  for (std::size_t f = 0; f < drive.poses.size(); ++f)
    records.push_back(record_frame(pipeline, pipeline.process(view(drive.clouds[f]), drive.poses[f])));
  return records;
}

// Resident set size of this process in bytes (second field of /proc/self/statm).
inline std::int64_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::int64_t total = 0, resident = 0;
  statm >> total >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

}  // namespace relief::test
