// Beam tables of common spinning lidars (datasheet figures).
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include "relief/error.hpp"
#include "relief/sensor_model.hpp"
#include "relief/sim/lidar.hpp"

namespace relief::sim {

namespace {

std::vector<double> evenly_spaced(int beams, double lowest_deg, double highest_deg) {
  std::vector<double> elevations(beams);
  for (int i = 0; i < beams; ++i)
    elevations[i] = lowest_deg + (highest_deg - lowest_deg) * i / (beams - 1);
  return elevations;
}

// The HDL-64E's two laser blocks, ascending: 32 lower beams from -24.8 to -8.83 deg (about
// 1/2 deg apart) and 32 upper beams from -8.33 to +2.0 deg (1/3 deg apart).
std::vector<double> hdl64_elevations() {
  std::vector<double> elevations = evenly_spaced(32, -24.8, -8.83);
  const std::vector<double> upper = evenly_spaced(32, -8.33, 2.0);
  elevations.insert(elevations.end(), upper.begin(), upper.end());
  return elevations;
}

// The beam divergence (1-σ angular spread) is the detector's preset `sensor`'s
// (src/map/sensor_model.cpp, the one table of it), so that sensor_model() gives what `relief
// detect --sensor NAME` runs with; the variants of one sensor (os1-64-512, ...) name its preset.
LidarModel make(const std::string& name, std::vector<double> elevations, int columns, const std::string& sensor) {
  LidarModel model;
  model.name = name;
  model.elevations_deg = std::move(elevations);
  model.columns = columns;
  model.beam_divergence = SensorModel::preset(sensor).beam_divergence;
  return model;
}

const std::map<std::string, std::function<LidarModel()>>& presets() {
  static const std::map<std::string, std::function<LidarModel()>> table = {
      // 2 deg apart; 0.2 deg azimuth steps at 10 Hz.
      {"vlp16", [] { return make("vlp16", evenly_spaced(16, -15, 15), 1800, "vlp16"); }},
      // 1.33 deg apart; about 695,000 points/s single return at 10 Hz.
      {"hdl32", [] { return make("hdl32", evenly_spaced(32, -30.67, 10.67), 2170, "hdl32"); }},
      {"os1-64", [] { return make("os1-64", evenly_spaced(64, -16.6, 16.6), 1024, "os1-64"); }},
      {"os1-64-512", [] { return make("os1-64-512", evenly_spaced(64, -16.6, 16.6), 512, "os1-64"); }},
      {"os1-64-2048", [] { return make("os1-64-2048", evenly_spaced(64, -16.6, 16.6), 2048, "os1-64"); }},
      {"os1-128", [] { return make("os1-128", evenly_spaced(128, -22.5, 22.5), 1024, "os1-128"); }},
      {"os1-128-2048", [] { return make("os1-128-2048", evenly_spaced(128, -22.5, 22.5), 2048, "os1-128"); }},
      // KITTI's sensor: about 1.3 million points/s in 2083 azimuths per turn at 10 Hz, 120 m
      // range, nothing reported nearer than about 0.9 m.
      {"hdl64",
       [] {
         LidarModel model = make("hdl64", hdl64_elevations(), 2083, "hdl64");
         model.min_range = 0.9;
         model.max_range = 120;
         return model;
       }},
  };
  return table;
}

// rad, the largest angle between adjacent beams of an ascending table; 0 for a single beam (no
// ring gap to bridge).
double largest_beam_gap(const std::vector<double>& elevations_deg) {
  double gap = 0;
  for (std::size_t i = 1; i < elevations_deg.size(); ++i)
    gap = std::max(gap, std::abs(elevations_deg[i] - elevations_deg[i - 1]));
  return gap * std::numbers::pi / 180;
}

void require(bool ok, const LidarModel& model, const std::string& what) {
  if (!ok) throw Error("LidarModel '" + model.name + "': " + what);
}

}  // namespace

LidarModel LidarModel::preset(const std::string& name) {
  const auto it = presets().find(name);
  if (it == presets().end()) {
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown lidar model '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

std::vector<std::string> LidarModel::preset_names() {
  return {"vlp16", "hdl32", "hdl64", "os1-64", "os1-64-512", "os1-64-2048", "os1-128", "os1-128-2048"};
}

SensorModel LidarModel::sensor_model() const {
  SensorModel sensor;
  sensor.name = name;
  sensor.range_sigma = range_sigma;
  sensor.beam_divergence = beam_divergence;
  sensor.min_range = min_range;
  sensor.max_range = max_range;
  sensor.vertical_resolution = largest_beam_gap(elevations_deg);
  if (!elevations_deg.empty())
    sensor.top_elevation = *std::max_element(elevations_deg.begin(), elevations_deg.end()) * std::numbers::pi / 180;
  return sensor;
}

void LidarModel::validate() const {
  require(!elevations_deg.empty() && elevations_deg.size() <= 65535, *this,
          "elevations_deg must hold 1 to 65535 beams");
  for (std::size_t i = 0; i < elevations_deg.size(); ++i)
    require(std::isfinite(elevations_deg[i]) && std::abs(elevations_deg[i]) <= 90, *this,
            "elevations_deg[" + std::to_string(i) + "] must be in [-90, 90]");
  require(columns >= 1 && columns <= 65535, *this, "columns must be in [1, 65535]");
  require(std::isfinite(rotation_hz) && rotation_hz > 0, *this, "rotation_hz must be positive");
  require(std::isfinite(range_sigma) && range_sigma >= 0, *this, "range_sigma must be >= 0");
  require(std::isfinite(dropout) && dropout >= 0 && dropout <= 1, *this,
          "dropout must be in [0, 1]");
  require(std::isfinite(min_range) && min_range >= 0, *this, "min_range must be >= 0");
  require(std::isfinite(max_range) && max_range > min_range, *this,
          "max_range must be > min_range");
  require(std::isfinite(beam_divergence) && beam_divergence >= 0, *this,
          "beam_divergence must be >= 0");
  for (std::size_t i = 0; i < body.size(); ++i)
    require(body[i].min().allFinite() && body[i].max().allFinite() &&
                (body[i].min().array() <= body[i].max().array()).all(),
            *this, "body[" + std::to_string(i) + "] must be finite with min <= max");
}

}  // namespace relief::sim
