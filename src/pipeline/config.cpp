// The parameter table: one entry per field of relief::Config, with its key, range and meaning.
// YAML files, `--set key=value` and `relief config --dump` all go through it.
#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <variant>

#include "relief/config.hpp"
#include "relief/error.hpp"

namespace relief {

namespace {

using FieldRef = std::variant<double*, int*, std::string*, std::vector<double>*>;

struct Entry {
  const char* key;
  std::function<FieldRef(Config&)> field;
  double min, max;  // inclusive range for numbers
  const char* description;
};


#define RELIEF_FIELD(member) [](Config& c) -> FieldRef { return &c.member; }

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {"input.max_points", RELIEF_FIELD(input.max_points), 1, 2147483647, "largest cloud accepted, in points; readers and the pipeline refuse more before allocating (memory guard)"},
      {"map.resolution", RELIEF_FIELD(map.resolution), 1e-3, 10, "m per cell"},
      {"map.length", RELIEF_FIELD(map.length), 0.1, 1e4, "m, side of the square robot-centric map"},
      {"map.max_cells", RELIEF_FIELD(map.max_cells), 1, 1e10, "largest map allowed, in cells (memory guard)"},
      {"mapper.mahalanobis_gate", RELIEF_FIELD(mapper.mahalanobis_gate), 0.5, 100, "σ beyond which a scan's cell height is an outlier: higher resets the cell, lower is ignored"},
      {"mapper.top_band_sigmas", RELIEF_FIELD(mapper.top_band_sigmas), 0.5, 100, "within one scan, points this many σ (the sensor's noise) below a cell's highest point are fused with it"},
      {"mapper.min_variance", RELIEF_FIELD(mapper.min_variance), 0, 1, "m², floor of a cell's variance"},
      {"mapper.max_variance", RELIEF_FIELD(mapper.max_variance), 1e-9, 1e6, "m², cap of a cell's variance; the cell keeps its height"},
      {"mapper.movement_update_period", RELIEF_FIELD(mapper.movement_update_period), 0, 1e6, "s between movement updates (eq. 5); 0 = every frame"},
      {"mapper.free_margin", RELIEF_FIELD(mapper.free_margin), 0, 10, "m below the base height from which rays are traced as free space"},
      {"mapper.free_grade", RELIEF_FIELD(mapper.free_grade), 0, 10, "rise per metre from the sensor of that height: the steepest ground ahead on which rays still prove holes"},
      {"mapper.clear_margin", RELIEF_FIELD(mapper.clear_margin), 0, 100, "m (and mahalanobis_gate σ) below a cell's surface that a ray must pass to prove the surface gone"},
      {"sensor.name", RELIEF_FIELD(sensor.name), 0, 0, "sensor model name (informational; presets set the numbers)"},
      {"sensor.range_sigma", RELIEF_FIELD(sensor.range_sigma), 1e-4, 10, "m, 1-σ range noise along the beam"},
      {"sensor.beam_divergence", RELIEF_FIELD(sensor.beam_divergence), 0, 1, "rad, 1-σ angular spread of the beam"},
      {"sensor.min_range", RELIEF_FIELD(sensor.min_range), 0, 1e4, "m, closer returns are skipped"},
      {"sensor.max_range", RELIEF_FIELD(sensor.max_range), 0.01, 1e5, "m, farther returns are skipped"},
      {"sensor.vertical_resolution", RELIEF_FIELD(sensor.vertical_resolution), 0, 1.5, "rad, largest angle between adjacent beams: unknown cells of a surface between two rings, no wider than this seen from the sensor, join its obstacle cells (0: never); a top less than this times its distance under the sensor counts as unseen"},
      {"sensor.top_elevation", RELIEF_FIELD(sensor.top_elevation), -1.5708, 1.5708, "rad, elevation of the highest beam above the horizontal: an obstacle whose top reaches it may go on above, and its height is flagged a lower bound"},
      {"ground.tile_size", RELIEF_FIELD(ground.tile_size), 0.1, 100, "m, side of one ground-plane segment"},
      {"ground.n_iter", RELIEF_FIELD(ground.n_iter), 1, 100, "GPF plane refinements per segment (N_iter)"},
      {"ground.n_lpr", RELIEF_FIELD(ground.n_lpr), 1, 1e6, "cells averaged into the lowest point representative (N_LPR)"},
      {"ground.th_seeds", RELIEF_FIELD(ground.th_seeds), 0, 10, "m above the LPR that a seed may lie (Th_seeds), or mapper.mahalanobis_gate σ of a noisier cell's height"},
      {"ground.th_dist", RELIEF_FIELD(ground.th_dist), 1e-3, 10, "m from the plane that a cell counts as ground (Th_dist), or mapper.mahalanobis_gate σ of a noisier cell's height"},
      {"ground.seed_band", RELIEF_FIELD(ground.seed_band), 1e-3, 10, "m around the predicted ground that seed candidates must lie in"},
      {"ground.max_grade", RELIEF_FIELD(ground.max_grade), 0, 10, "extra seed band per metre of distance from ground already found"},
      {"ground.above_threshold", RELIEF_FIELD(ground.above_threshold), 1e-3, 100, "m above the ground that a cell is an obstacle, and mapper.mahalanobis_gate σ of its height"},
      {"ground.below_threshold", RELIEF_FIELD(ground.below_threshold), 1e-3, 100, "m below the ground that a cell is a hole, and mapper.mahalanobis_gate σ of its height"},
      {"ground.min_support", RELIEF_FIELD(ground.min_support), 3, 1e6, "ground cells a segment needs to fit a plane of its own"},
      {"cluster.radius", RELIEF_FIELD(cluster.radius), 1e-3, 100, "m between cell centres that joins two obstacle cells"},
      {"cluster.min_cells", RELIEF_FIELD(cluster.min_cells), 1, 1e9, "smallest cluster reported as an obstacle"},
      {"cluster.step_ratio", RELIEF_FIELD(cluster.step_ratio), 0, 1, "share of the higher of two neighbouring obstacle cells' heights that the lower must reach to join it; a cluster with a step below it (a pole beside a kerb) is split"},
      {"cluster.max_ground_area", RELIEF_FIELD(cluster.max_ground_area), 0, 1e9, "m² of cells seen as ground that one box may cover; a cluster whose box covers more is split"},
      {"negative.detection_radius", RELIEF_FIELD(negative.detection_radius), 0.1, 1e4, "m from the robot searched for holes (Th_dist of section 3.4)"},
      {"negative.blind_radius", RELIEF_FIELD(negative.blind_radius), 0, 1e4, "m around the robot never searched (0: none)"},
      {"negative.min_cells", RELIEF_FIELD(negative.min_cells), 1, 1e9, "hole cells a negative obstacle needs"},
      {"negative.hole_depth", RELIEF_FIELD(negative.hole_depth), 1e-3, 100, "m below the ground that a ray must prove before an unseen cell is a hole"},
      {"negative.edge_margin", RELIEF_FIELD(negative.edge_margin), 0, 100, "m below the ground that an unseen cell crossed by a ray joins a proven hole"},
      {"negative.th_height", RELIEF_FIELD(negative.th_height), 1e-3, 100, "m, Th: far-side cells within base ± Th make a trench"},
      {"negative.trench_min_cells", RELIEF_FIELD(negative.trench_min_cells), 1, 1e9, "N: far-side cells that confirm a trench"},
      {"negative.max_trench_span", RELIEF_FIELD(negative.max_trench_span), 0.05, 100, "m beyond the edge that a trench's far side may lie"},
      {"robot.sensor_height", RELIEF_FIELD(robot.sensor_height), 0.01, 100, "m, sensor origin above the ground under the robot (the base height)"},
      {"robot.wheelbase", RELIEF_FIELD(robot.wheelbase), 0.01, 100, "m, front to rear axle"},
      {"robot.wheel_radius", RELIEF_FIELD(robot.wheel_radius), 0.001, 100, "m; a trench narrower than a wheel is crossed on both rims, sinking by the wheel's sag"},
      {"robot.ground_clearance", RELIEF_FIELD(robot.ground_clearance), 0, 100, "m under the chassis"},
      {"robot.max_step_height", RELIEF_FIELD(robot.max_step_height), 0, 100, "m, tallest step the robot climbs"},
      {"robot.max_gap", RELIEF_FIELD(robot.max_gap), 0, 100, "m, widest gap the robot spans"},
      {"robot.max_drop", RELIEF_FIELD(robot.max_drop), 0, 100, "m, deepest drop the robot drives down and out of"},
      {"robot.body", RELIEF_FIELD(robot.body), -1e3, 1e3, "x_min,y_min,z_min,x_max,y_max,z_max (m, sensor frame): returns inside are the robot's own body and dropped; empty: none"},
      {"grid.crossable_cost", RELIEF_FIELD(grid.crossable_cost), 0, 100, "planner grid cost of the cells of an obstacle or hole the robot can cross (0 free, 100 lethal)"},
      {"grid.unknown_cost", RELIEF_FIELD(grid.unknown_cost), -1, 100, "planner grid value of cells never seen; -1 is OccupancyGrid's unknown"},
      {"pose.position_sigma", RELIEF_FIELD(pose.position_sigma), 0, 100, "m, 1σ of x y z given to poses without a covariance (poses.txt, --pose); eq. 4's Σ_r"},
      {"pose.angle_sigma", RELIEF_FIELD(pose.angle_sigma), 0, 1, "rad, 1σ of roll pitch yaw given to poses without a covariance; eq. 4's Σ_R"},
      {"pose.max_speed", RELIEF_FIELD(pose.max_speed), 1e-3, 1e4, "m/s along the ground since the last accepted pose; faster poses are refused for their frame"},
      {"pose.max_vertical_speed", RELIEF_FIELD(pose.max_vertical_speed), 1e-3, 1e4, "m/s up or down since the last accepted pose; faster poses are refused"},
      {"pose.max_turn_rate", RELIEF_FIELD(pose.max_turn_rate), 1e-3, 1e4, "rad/s of rotation since the last accepted pose; faster poses are refused"},
      {"pose.relocalize_after", RELIEF_FIELD(pose.relocalize_after), 1, 1e9, "refused poses in a row after which the map is cleared and the pose taken (a relocalisation)"},
      {"backend", RELIEF_FIELD(backend), 0, 0, "cpu | opencl | auto (env RELIEF_BACKEND overrides auto)"},
      {"threads", RELIEF_FIELD(threads), 0, 1024, "OpenMP threads per frame; 0: OpenMP's default (OMP_NUM_THREADS, else all cores); 1 suits cores shared with other processes"},
  };
  return table;
}

#undef RELIEF_FIELD

const Entry& find(std::string_view key) {
  for (const Entry& e : entries())
    if (key == e.key) return e;
  throw Error("unknown configuration key '" + std::string(key) + "' (see `relief config --dump`)");
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string to_text(const FieldRef& ref) {
  if (auto d = std::get_if<double*>(&ref)) return format_number(**d);
  if (auto i = std::get_if<int*>(&ref)) return std::to_string(**i);
  if (auto list = std::get_if<std::vector<double>*>(&ref)) {
    std::string text;
    for (const double v : **list) {
      if (!text.empty()) text += ',';
      text += format_number(v);
    }
    return text;
  }
  return *std::get<std::string*>(ref);
}

void check_range(const Entry& e, double v) {
  if (!std::isfinite(v) || v < e.min || v > e.max)
    throw Error("configuration key '" + std::string(e.key) + "': value " + format_number(v) +
                " is out of range [" + format_number(e.min) + ", " + format_number(e.max) + "]");
}

// A box as six numbers (min corner, then max corner), or none.
constexpr const char* kAxisMin[] = {"x_min", "y_min", "z_min"};
constexpr const char* kAxisMax[] = {"x_max", "y_max", "z_max"};
void check_box(const Entry& e, const std::vector<double>& box) {
  if (box.empty()) return;
  if (box.size() != 6)
    throw Error("configuration key '" + std::string(e.key) + "': " + std::to_string(box.size()) +
                " numbers, expected 6 (x_min,y_min,z_min,x_max,y_max,z_max) or none");
  for (const double v : box) check_range(e, v);
  for (int k = 0; k < 3; ++k)
    if (box[k] > box[k + 3])
      throw Error(std::string("configuration key '") + e.key + "': " + kAxisMin[k] + " " + format_number(box[k]) +
                  " is above " + kAxisMax[k] + " " + format_number(box[k + 3]));
}

double parse_number(const std::string& key, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw Error("configuration key '" + key + "': '" + text + "' is not a number");
  return v;
}

}  // namespace

std::vector<ParameterInfo> parameter_table() {
  Config defaults;
  std::vector<ParameterInfo> out;
  for (const Entry& e : entries()) out.push_back({e.key, to_text(e.field(defaults)), e.description});
  return out;
}

void set_parameter(Config& config, std::string_view key, std::string_view value) {
  const Entry& e = find(key);
  const FieldRef ref = e.field(config);
  const std::string text(value);
  const auto bad_value = [&](const char* what) {
    return Error("configuration key '" + std::string(key) + "': '" + text + "' is not " + what);
  };
  if (auto s = std::get_if<std::string*>(&ref)) {
    if (key == "backend" && text != "cpu" && text != "opencl" && text != "auto")
      throw Error("configuration key 'backend': '" + text + "' is not one of cpu, opencl, auto");
    **s = text;
    return;
  }
  if (auto i = std::get_if<int*>(&ref)) {
    int v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size()) throw bad_value("an integer");
    check_range(e, v);
    **i = v;
    return;
  }
  if (auto list = std::get_if<std::vector<double>*>(&ref)) {
    // Comma-separated numbers, optionally in brackets; empty for none.
    std::string inner = text;
    if (inner.size() >= 2 && inner.front() == '[' && inner.back() == ']') inner = inner.substr(1, inner.size() - 2);
    std::vector<double> values;
    if (inner.find_first_not_of(" \t") != std::string::npos) {
      std::stringstream in(inner);
      std::string item;
      while (std::getline(in, item, ',')) {
        const auto first = item.find_first_not_of(" \t"), last = item.find_last_not_of(" \t");
        values.push_back(parse_number(e.key, first == std::string::npos ? "" : item.substr(first, last - first + 1)));
      }
      if (!inner.empty() && inner.back() == ',') values.push_back(parse_number(e.key, ""));
    }
    check_box(e, values);
    **list = values;
    return;
  }
  const double v = parse_number(e.key, text);
  check_range(e, v);
  *std::get<double*>(ref) = v;
}

std::string get_parameter(const Config& config, std::string_view key) {
  return to_text(find(key).field(const_cast<Config&>(config)));
}

bool is_list_parameter(std::string_view key) {
  Config probe;
  for (const Entry& e : entries())
    if (key == e.key) return std::holds_alternative<std::vector<double>*>(e.field(probe));
  return false;
}

void validate(const Config& config) {
  Config copy = config;
  for (const Entry& e : entries()) {
    const FieldRef ref = e.field(copy);
    if (auto d = std::get_if<double*>(&ref)) check_range(e, **d);
    if (auto i = std::get_if<int*>(&ref)) check_range(e, **i);
    if (auto list = std::get_if<std::vector<double>*>(&ref)) check_box(e, **list);
  }
  if (config.backend != "cpu" && config.backend != "opencl" && config.backend != "auto")
    throw Error("configuration key 'backend': '" + config.backend + "' is not one of cpu, opencl, auto");
  if (config.sensor.min_range >= config.sensor.max_range)
    throw Error("configuration key 'sensor.min_range': " + format_number(config.sensor.min_range) +
                " must be below sensor.max_range " + format_number(config.sensor.max_range));
  const double cells_per_side = std::round(config.map.length / config.map.resolution);
  if (cells_per_side * cells_per_side > config.map.max_cells)
    throw Error("configuration key 'map.length': a " + format_number(config.map.length) + " m map at " +
                format_number(config.map.resolution) + " m has " + format_number(cells_per_side * cells_per_side) +
                " cells, more than map.max_cells = " + format_number(config.map.max_cells));
  if (config.mapper.min_variance >= config.mapper.max_variance)
    throw Error("configuration key 'mapper.min_variance' must be below mapper.max_variance");
  // Cell indices are 32-bit (the mapper's per-point slots, Grid::index, cluster labels).
  if (cells_per_side * cells_per_side > double(std::numeric_limits<std::int32_t>::max()))
    throw Error("configuration key 'map.length': a " + format_number(config.map.length) + " m map at " +
                format_number(config.map.resolution) + " m has " + format_number(cells_per_side * cells_per_side) +
                " cells, more than the 2^31 - 1 that relief's 32-bit cell indices address");
  // A relative tolerance so that exactly three cells passes whatever the rounding (3 * 0.1 m).
  if (config.ground.tile_size < 3 * config.map.resolution * (1 - 1e-9))
    throw Error("configuration key 'ground.tile_size': must span at least 3 cells of map.resolution");
  if (config.robot.ground_clearance > config.robot.sensor_height)
    throw Error("configuration key 'robot.ground_clearance': larger than robot.sensor_height");
}

Eigen::Matrix<double, 6, 6> default_pose_covariance(const PoseConfig& pose) {
  const double p2 = pose.position_sigma * pose.position_sigma, a2 = pose.angle_sigma * pose.angle_sigma;
  Eigen::Matrix<double, 6, 1> diagonal;
  diagonal << p2, p2, p2, a2, a2, a2;
  return diagonal.asDiagonal();
}

}  // namespace relief
