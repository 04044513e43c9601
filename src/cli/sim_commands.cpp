// `relief simulate` and `relief eval`: the Embree simulator behind the command line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <numeric>
#include <numbers>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/eval.hpp"
#include "cli/json_output.hpp"
#include "io/file_bytes.hpp"
#include "relief/relief.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"
#if RELIEF_HAS_ROS
#include "ros/bag.hpp"
#endif

namespace relief::cli {

Config build_config(const ConfigOptions& o);

int run_simulate(const SimulateOptions& o) {
  if (o.out.empty() && o.bag.empty()) throw Error("simulate: give --out FOLDER, --bag FILE or both");
#if !RELIEF_HAS_ROS
  if (!o.bag.empty()) throw Error("simulate: --bag needs ROS 1, and this relief was built without it (docs/ros.md)");
#endif
  sim::SimulateOptions s;
  s.scene = o.scene;
  if (o.scene == "random") {
    const auto names = sim::preset_names();
    s.scene = names[o.seed % names.size()];
  }
  s.seed = o.seed;
  s.sensor = o.sensor;
  s.scan_seed = o.seed;
  s.range_sigma = o.range_sigma;
  s.trajectory.frames = o.frames;
  s.trajectory.sensor_height = o.sensor_height;
  s.trajectory.speed = o.speed * s.trajectory.rate_hz;
  s.trajectory.position_sigma = o.pose_sigma;
  s.trajectory.angle_sigma = o.angle_sigma;
  s.trajectory.glitch_frame = o.glitch_frame;
  s.ego_body = o.body;
  s.trajectory.noise_seed = o.seed;
  if (!o.out.empty()) {
    sim::simulate_sequence(o.out, s);
    std::cerr << "relief: wrote " << o.frames << " frames of scene '" << s.scene << "' to " << o.out << "\n";
  }
#if RELIEF_HAS_ROS
  if (!o.bag.empty()) {
    // The same frames again (the simulator is deterministic), a part of the drive at a time; the
    // bag is created at the first, so that refused options leave no file.
    std::optional<ros1::BagWriter> bag;
    sim::simulate_frames(s, [&](const sim::Scan& scan, const Pose& reported, const Eigen::Isometry3d&) {
      if (!bag) bag.emplace(o.bag, s.trajectory.sensor_height);
      bag->write(scan.xyzi, reported);
    });
    if (bag) bag->close();
    std::cerr << "relief: wrote " << o.frames << " frames of scene '" << s.scene << "' to " << o.bag << "\n";
  }
#endif
  return 0;
}

namespace {

// An evaluation scene type: the simulator preset behind it and the field condition it models.
struct EvalType {
  std::string name, preset;
  std::string sensor;          // lidar preset; empty: `eval --sensor`
  double sensor_height = 0;    // m; 0: robot.sensor_height of the configuration
  bool ego_body = false;       // the scan holds the carrying vehicle's body, robot.body removes it
  double position_sigma = -1;  // m of pose noise per frame; < 0: the default drive's
  double angle_sigma = 0;      // rad
  bool glitch = false;         // one frame half-way whose reported pose is 5 m too high
  double range_sigma = 0;      // m of range noise; 0: the lidar preset's
};

// The paper's scenes; the limits of accuracy: holes on 0.1 rad slopes, narrow trenches, boxes
// just over the obstacle threshold beside bumps under it, sensors 0.5 and 1.2 m up, 3 cm range
// noise, the boxes seen by a 16- and a 32-beam lidar; then the field conditions: road scans from
// a KITTI-like car (HDL-64E 1.73 m up) with parked cars and kerbs, walls, hedges and poles; the
// robot's own body in the scan; people and cars crossing; 2 cm / 0.2 deg pose noise (on flat ground,
// and on the boxes, pits and trenches scenes); a pose glitch.
const std::vector<EvalType> kTypes = {
    // name, preset, sensor, sensor height, ego body, position σ, angle σ, glitch, range σ
    {"boxes", "boxes", "", 0, false, -1, 0, false},
    {"rocks", "rocks", "", 0, false, -1, 0, false},
    {"pits", "pit", "", 0, false, -1, 0, false},
    {"dropoffs", "dropoff", "", 0, false, -1, 0, false},
    {"trenches", "trench", "", 0, false, -1, 0, false},
    {"trenches-narrow", "trench-narrow", "", 0, false, -1, 0, false},
    {"pits-uphill", "pit-uphill", "", 0, false, -1, 0, false},
    {"pits-downhill", "pit-downhill", "", 0, false, -1, 0, false},
    {"trenches-uphill", "trench-uphill", "", 0, false, -1, 0, false},
    {"trenches-downhill", "trench-downhill", "", 0, false, -1, 0, false},
    {"inclined", "inclined", "", 0, false, -1, 0, false},
    {"small", "small", "", 0, false, -1, 0, false},
    {"small-low", "small", "", 0.5, false, -1, 0, false},
    {"boxes-low", "boxes", "", 0.5, false, -1, 0, false},
    {"boxes-high", "boxes", "", 1.2, false, -1, 0, false},
    {"boxes-noisy", "boxes", "", 0, false, -1, 0, false, 0.03},
    {"flat", "flat", "", 0, false, -1, 0, false},
    {"slope", "slope", "", 0, false, -1, 0, false},
    {"rough", "rough", "", 0, false, -1, 0, false},
    {"tall", "tall", "", 0, false, -1, 0, false},
    // The boxes scanned by sparse lidars, whose rings leave unknown cells on a box's top and
    // faces (docs/algorithms.md, "Clustering").
    {"boxes-vlp16", "boxes", "vlp16", 0, false, -1, 0, false},
    {"boxes-hdl32", "boxes", "hdl32", 0, false, -1, 0, false},
    {"cars", "cars", "hdl64", 1.73, false, -1, 0, false},
    {"street", "street", "hdl64", 1.73, false, -1, 0, false},
    {"body", "body", "", 0, true, -1, 0, false},
    {"road-body", "cars", "hdl64", 1.73, true, -1, 0, false},
    {"moving", "moving", "", 0, false, -1, 0, false},
    {"pose-noise", "flat", "", 0, false, 0.02, 0.2 * std::numbers::pi / 180, false},
    {"boxes-pose-noise", "boxes", "", 0, false, 0.02, 0.2 * std::numbers::pi / 180, false},
    {"pits-pose-noise", "pit", "", 0, false, 0.02, 0.2 * std::numbers::pi / 180, false},
    {"trenches-pose-noise", "trench", "", 0, false, 0.02, 0.2 * std::numbers::pi / 180, false},
    {"glitch", "boxes", "", 0, false, -1, 0, true},
};

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

struct TypeSummary {
  std::vector<double> length, width, height, depth, span, length_rel, width_rel, height_rel, depth_rel, span_rel;
  std::vector<double> depth_bound_excess, extent_bound_excess, edge;
  int truths = 0, found = 0, hidden = 0, pieces = 0, false_obstacles = 0, scenes = 0;
  int holes_all_frames = 0, hole_free_scenes = 0;  // over the scenes without holes or trenches
  std::vector<double> frame_ms;
  std::map<std::string, KindScore> by_kind;  // errors appended over the scenes
  void add(const SceneScore& s) {
    const auto append = [](std::vector<double>& to, const std::vector<double>& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    append(length, s.length_err), append(width, s.width_err), append(height, s.height_err);
    append(depth, s.depth_err), append(span, s.span_err), append(depth_bound_excess, s.depth_bound_excess);
    append(extent_bound_excess, s.extent_bound_excess);
    append(edge, s.edge_err);
    append(length_rel, s.length_rel), append(width_rel, s.width_rel), append(height_rel, s.height_rel);
    append(depth_rel, s.depth_rel), append(span_rel, s.span_rel);
    truths += s.truths, found += s.found, hidden += s.hidden, pieces += s.pieces;
    false_obstacles += s.false_obstacles, ++scenes;
    if (s.holes_all_frames >= 0) holes_all_frames += s.holes_all_frames, ++hole_free_scenes;
    frame_ms.push_back(s.frame_ms);
    for (const auto& [name, k] : s.by_kind) {
      KindScore& to = by_kind[name];
      to.truths += k.truths, to.found += k.found, to.hidden += k.hidden;
      append(to.length_err, k.length_err), append(to.width_err, k.width_err), append(to.height_err, k.height_err);
    }
  }
};

std::string format_fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// " (N lower bounds, at most X over the truth)" for the bounds' excesses, or "".
std::string bounds_text(const std::vector<double>& excess) {
  if (excess.empty()) return "";
  return " (" + std::to_string(excess.size()) + " lower bounds, at most " +
         format_fixed(*std::max_element(excess.begin(), excess.end()), 3) + " over the truth)";
}

// The mean of `v` times `scale`, or "-" for none (a size whose every extent was a lower bound).
std::string mean_text(const std::vector<double>& v, double scale = 1, int digits = 3) {
  return v.empty() ? std::string("-") : format_fixed(scale * mean(v), digits);
}

std::string sizes(const TypeSummary& t) {
  char buf[256];
  if (!t.length.empty() || !t.width.empty() || !t.height.empty()) {
    return "L " + mean_text(t.length) + " W " + mean_text(t.width) + " H " + mean_text(t.height) +
           bounds_text(t.extent_bound_excess) + " | " + mean_text(t.length_rel, 100, 1) + " " +
           mean_text(t.width_rel, 100, 1) + " " + mean_text(t.height_rel, 100, 1);
  }
  const std::string edge = t.edge.empty() ? "" : " edge " + format_fixed(mean(t.edge), 3);
  if (!t.depth.empty() || !t.depth_bound_excess.empty()) {
    std::string text = t.depth.empty() ? "depth -" : "depth " + format_fixed(mean(t.depth), 3);
    text += bounds_text(t.depth_bound_excess);
    return text + edge + " | " + (t.depth.empty() ? std::string("-") : format_fixed(100 * mean(t.depth_rel), 1));
  }
  if (!t.span.empty()) {
    std::snprintf(buf, sizeof(buf), "span %.3f%s | %.1f", mean(t.span), edge.c_str(), 100 * mean(t.span_rel));
    return buf;
  }
  return "-";
}

}  // namespace

int run_eval(const EvalOptions& o) {
  if (o.scenes < 1) throw Error("eval: --scenes must be at least 1, not " + std::to_string(o.scenes));
  const Config base_config = build_config(o.config);
  std::vector<EvalType> types;
  if (o.types == "all") {
    types = kTypes;
  } else {
    std::stringstream in(o.types);
    std::string name;
    while (std::getline(in, name, ',')) {
      const auto it = std::find_if(kTypes.begin(), kTypes.end(), [&](const EvalType& t) { return t.name == name; });
      if (it == kTypes.end()) {
        std::string known;
        for (const EvalType& t : kTypes) known += (known.empty() ? "" : ", ") + t.name;
        throw Error("eval: unknown scene type '" + name + "' (known: " + known + ")");
      }
      types.push_back(*it);
    }
  }
  nlohmann::json per_scene = nlohmann::json::array();
  std::map<std::string, TypeSummary> summary;
  for (const EvalType& type : types) {
    sim::LidarModel lidar = sim::LidarModel::preset(type.sensor.empty() ? o.sensor : type.sensor);
    if (type.range_sigma > 0) lidar.range_sigma = type.range_sigma;
    Config config = base_config;
    config.sensor = lidar.sensor_model();
    if (type.sensor_height > 0) config.robot.sensor_height = type.sensor_height;
    if (type.ego_body) {
      lidar.body = sim::vehicle_body(config.robot.sensor_height);
      // Grown by what range noise can move a return (four σ).
      config.robot.body = sim::body_filter_box(lidar.body, 4 * lidar.range_sigma);
    }
    for (int k = 0; k < o.scenes; ++k) {
      const std::uint64_t seed = o.seed + std::uint64_t(k);
      const sim::Scene scene = sim::Scene::preset(type.preset, seed);
      const sim::Scanner scanner(scene, lidar);
      sim::TrajectoryOptions drive;
      drive.frames = o.frames;
      drive.speed = 3.0;  // 0.3 m per frame at 10 Hz: 20 frames close in from 8 m to the stop
      drive.sensor_height = config.robot.sensor_height;
      drive.noise_seed = seed;
      if (type.position_sigma >= 0) {
        drive.position_sigma = type.position_sigma;
        drive.angle_sigma = type.angle_sigma;
      }
      if (type.glitch) drive.glitch_frame = o.frames / 2;
      const sim::Trajectory trajectory = sim::make_trajectory(scene, drive);
      Pipeline pipeline(config);
      FrameResult result;
      double total_ms = 0;
      const bool hole_free = scene.truth().negatives.empty() && scene.truth().trenches.empty();
      int holes_all_frames = 0;
      std::vector<bool> seen;  // per truth box: hit by a return of some frame
      for (std::size_t f = 0; f < trajectory.poses.size(); ++f) {
        const sim::Scan scan = scanner.scan(trajectory.true_poses[f], seed, f);
        mark_seen(scene.truth_at(double(f) / lidar.rotation_hz), scan, trajectory.true_poses[f], seen);
        result = pipeline.process(scan.view(), trajectory.poses[f]);
        total_ms += result.timing_ms.total;
        holes_all_frames += int(result.negatives.size() + result.trenches.size());
      }
      const Eigen::Vector2d robot = trajectory.poses.back().T_world_sensor.translation().head<2>();
      const double last_time = double(trajectory.poses.size() - 1) / lidar.rotation_hz;
      SceneScore s = score(type.name, scene.truth_at(last_time), result, robot, config.negative.detection_radius,
                           config.ground.above_threshold, &seen);
      s.frame_ms = total_ms / double(trajectory.poses.size());
      if (hole_free) s.holes_all_frames = holes_all_frames;
      summary[type.name].add(s);
      nlohmann::json by_kind = nlohmann::json::object();
      for (const auto& [name, k] : s.by_kind)
        by_kind[name.empty() ? "unnamed" : name] = {{"truths", k.truths}, {"found", k.found},
                                                   {"hidden", k.hidden}, {"length_err", k.length_err},
                                                   {"width_err", k.width_err}, {"height_err", k.height_err}};
      per_scene.push_back({{"type", type.name}, {"seed", seed}, {"truths", s.truths}, {"found", s.found},
                           {"hidden", s.hidden}, {"pieces", s.pieces}, {"false", s.false_obstacles},
                           {"holes_all_frames", s.holes_all_frames},
                           {"frame_ms", s.frame_ms}, {"length_err", s.length_err}, {"width_err", s.width_err},
                           {"height_err", s.height_err}, {"depth_err", s.depth_err}, {"span_err", s.span_err},
                           {"edge_err", s.edge_err},
                           {"depth_lower_bound_excess", s.depth_bound_excess},
                           {"extent_lower_bound_excess", s.extent_bound_excess}, {"by_kind", by_kind}});
    }
  }
  std::printf("| Type | Mean error (m) | Error (%%) | Success | Never seen | Pieces / scene | "
              "False obstacles / scene | Holes, all frames / scene | Time per frame (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  int truths = 0, found = 0;
  for (const EvalType& type_info : types) {
    const std::string& type = type_info.name;
    const TypeSummary& t = summary[type];
    std::string err = sizes(t);
    const auto bar = err.find(" | ");
    const std::string abs_err = bar == std::string::npos ? err : err.substr(0, bar);
    const std::string rel_err = bar == std::string::npos ? "-" : err.substr(bar + 3);
    // Holes and trenches over all frames, where the scenes have none (else "-").
    const std::string holes =
        t.hole_free_scenes == t.scenes ? format_fixed(double(t.holes_all_frames) / std::max(1, t.scenes), 2) : "-";
    std::printf("| %s | %s | %s | %d/%d | %d | %.2f | %.2f | %s | %.2f |\n", type.c_str(), abs_err.c_str(),
                rel_err.c_str(), t.found, t.truths, t.hidden, double(t.pieces) / std::max(1, t.scenes),
                double(t.false_obstacles) / std::max(1, t.scenes), holes.c_str(),
                mean(t.frame_ms));
    truths += t.truths;
    found += t.found;
  }
  std::printf("| Average | - | - | %.1f %% | - | - | - | - | - |\n", truths ? 100.0 * found / truths : 100.0);
  // Types whose scenes hold more than one kind of obstacle, by kind: a car's sizes apart from a
  // kerb's or a wall's, which run past the map and are scored against their whole length.
  bool header = false;
  for (const EvalType& type_info : types) {
    const TypeSummary& t = summary[type_info.name];
    if (t.by_kind.size() < 2) continue;
    if (!header) {
      std::printf("\n| Type | Kind | Found | Mean error (m) |\n|---|---|---|---|\n");
      header = true;
    }
    for (const auto& [name, k] : t.by_kind) {
      const std::string err = k.length_err.empty() && k.width_err.empty() && k.height_err.empty()
                                  ? "-"
                                  : "L " + mean_text(k.length_err) + " W " + mean_text(k.width_err) + " H " +
                                        mean_text(k.height_err);
      const std::string hidden = k.hidden ? " (" + std::to_string(k.hidden) + " never seen)" : "";
      std::printf("| %s | %s | %d/%d%s | %s |\n", type_info.name.c_str(), name.empty() ? "unnamed" : name.c_str(),
                  k.found, k.truths, hidden.c_str(), err.c_str());
    }
  }
  if (!o.json_out.empty()) {
    io::write_file_bytes(o.json_out, json_text({{"scenes", per_scene}}));
  }
  return 0;
}

}  // namespace relief::cli
