#include "relief/sensor_model.hpp"

#include "relief/error.hpp"

namespace relief {

namespace {
struct Preset {
  const char* name;
  double range_sigma, beam_divergence, min_range, max_range;
};
// Datasheet figures: range accuracy (1-σ) and beam divergence (full angle / 2 as 1-σ spread).
constexpr Preset kPresets[] = {
    {"vlp16", 0.03, 0.0015, 0.5, 100.0},    // Velodyne VLP-16: ±3 cm, 3 mrad divergence
    {"hdl32", 0.02, 0.0015, 0.5, 100.0},    // Velodyne HDL-32E: ±2 cm
    {"hdl64", 0.02, 0.001, 0.9, 120.0},     // Velodyne HDL-64E S2 (KITTI): <2 cm, 2 mrad divergence
    {"os1-64", 0.02, 0.0009, 0.3, 120.0},   // Ouster OS1 rev6: ±1.5-5 cm, 0.18° divergence
    {"os1-128", 0.02, 0.0009, 0.3, 120.0},
};
}  // namespace

SensorModel SensorModel::preset(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return {p.name, p.range_sigma, p.beam_divergence, p.min_range, p.max_range};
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
