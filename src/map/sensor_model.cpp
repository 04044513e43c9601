#include "relief/sensor_model.hpp"

#include <numbers>

#include "relief/error.hpp"

namespace relief {

namespace {
struct Preset {
  const char* name;
  double range_sigma, beam_divergence, min_range, max_range, vertical_resolution, top_elevation;
};
constexpr double kDeg = std::numbers::pi / 180;
// Datasheet figures: range accuracy (1-σ), beam divergence (full angle / 2 as 1-σ spread), and
// the largest angle between adjacent beams and the highest beam's elevation (the beam tables of
// src/sim/lidar_model.cpp, whose simulated sensors take their divergence from here).
constexpr Preset kPresets[] = {
    // Velodyne VLP-16: ±3 cm, 3 mrad divergence, 16 beams over 30° (±15°)
    {"vlp16", 0.03, 0.0015, 0.5, 100.0, 2.0 * kDeg, 15.0 * kDeg},
    // Velodyne HDL-32E: ±2 cm, 32 beams over 41.34° (+10.67° to -30.67°)
    {"hdl32", 0.02, 0.0015, 0.5, 100.0, (41.34 / 31) * kDeg, 10.67 * kDeg},
    // Velodyne HDL-64E S2 (KITTI): <2 cm, 2 mrad divergence; +2° to -24.8°, lower block 1/2°
    {"hdl64", 0.02, 0.001, 0.9, 120.0, ((24.8 - 8.83) / 31) * kDeg, 2.0 * kDeg},
    // Ouster OS1 rev6: ±1.5-5 cm, 0.18° divergence, 64 beams over 33.2° (±16.6°)
    {"os1-64", 0.02, 0.0009, 0.3, 120.0, (33.2 / 63) * kDeg, 16.6 * kDeg},
    // 128 beams over 45° (±22.5°)
    {"os1-128", 0.02, 0.0009, 0.3, 120.0, (45.0 / 127) * kDeg, 22.5 * kDeg},
};
}  // namespace

SensorModel SensorModel::preset(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name)
      return {p.name, p.range_sigma, p.beam_divergence, p.min_range, p.max_range, p.vertical_resolution,
              p.top_elevation};
  std::string known;
  for (const Preset& p : kPresets) known += std::string(known.empty() ? "" : ", ") + p.name;
  throw Error("unknown sensor model '" + name + "' (known: " + known + ")");
}

std::vector<std::string> SensorModel::preset_names() {
  std::vector<std::string> names;
  for (const Preset& p : kPresets) names.emplace_back(p.name);
  return names;
}

}  // namespace relief
