#include "cli/commands.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/json_output.hpp"
#include "cli/render.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/config_io.hpp"
#include "relief/io/sequence_io.hpp"
#include "relief/relief.hpp"

namespace relief::cli {

Config build_config(const ConfigOptions& o);

Config build_config(const ConfigOptions& o) {
  Config config;
  if (!o.sensor.empty()) config.sensor = SensorModel::preset(o.sensor);
  if (!o.config_file.empty()) io::load_config(o.config_file, config);
  if (o.sensor_height) set_parameter(config, "robot.sensor_height", std::to_string(*o.sensor_height));
  if (!o.backend.empty()) set_parameter(config, "backend", o.backend);
  if (!o.pose_sigma.empty()) {
    const auto comma = o.pose_sigma.find(',');
    try {
      set_parameter(config, "pose.position_sigma", o.pose_sigma.substr(0, comma));
      if (comma != std::string::npos) set_parameter(config, "pose.angle_sigma", o.pose_sigma.substr(comma + 1));
    } catch (const Error& e) {
      throw Error("--pose-sigma '" + o.pose_sigma + "': " + e.what());
    }
  }
  for (const std::string& kv : o.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set '" + kv + "': expected key=value");
    set_parameter(config, kv.substr(0, eq), kv.substr(eq + 1));
  }
  validate(config);
  return config;
}

namespace {

Pose parse_pose(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error("--pose '" + text + "': '" + item + "' is not a number");
    }
  }
  if (v.size() != 6) throw Error("--pose '" + text + "': expected 6 numbers x,y,z,roll,pitch,yaw, got " + std::to_string(v.size()));
  Pose pose = Pose::from_xyz_rpy(v[0], v[1], v[2], v[3], v[4], v[5]);
  validate(pose);
  return pose;
}

// Poses from poses.txt and --pose carry no covariance: eq. 4 gets the configured pose noise.
void set_covariance(Pose& pose, const PoseConfig& noise) {
  pose.covariance.setZero();
  const double p2 = noise.position_sigma * noise.position_sigma, a2 = noise.angle_sigma * noise.angle_sigma;
  pose.covariance.diagonal() << p2, p2, p2, a2, a2, a2;
}

void write_map_pcd(const std::string& path, const ElevationMap& map) {
  io::Cloud cloud;
  cloud.fields = {"x", "y", "z", "variance"};
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix) {
      if (!map.is_known(ix, iy)) continue;
      const Eigen::Vector2d xy = map.position_of(ix, iy);
      cloud.data.insert(cloud.data.end(), {float(xy.x()), float(xy.y()), map.at(Layer::height, ix, iy),
                                           map.at(Layer::variance, ix, iy)});
    }
  io::write_pcd(path, cloud, io::PcdEncoding::binary);
}

void write_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty()) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw Error("cannot write '" + path + "'");
}

}  // namespace

int run_detect(const DetectOptions& o) {
  if (o.cloud.empty() == o.sequence.empty()) throw Error("detect: give either --cloud (with --pose) or --sequence");
  if (!o.cloud.empty() && o.pose.empty()) throw Error("detect: --cloud needs --pose x,y,z,roll,pitch,yaw");
  const Config config = build_config(o.config);
  Pipeline pipeline(config);

  std::vector<std::filesystem::path> clouds;
  std::vector<Pose> poses;
  if (!o.cloud.empty()) {
    clouds.push_back(o.cloud);
    poses.push_back(parse_pose(o.pose));
    set_covariance(poses.back(), config.pose);
  } else {
    clouds = io::list_sequence_clouds(o.sequence);
    const auto poses_path = std::filesystem::path(o.sequence) / "poses.txt";
    const auto transforms = io::read_poses(poses_path);
    if (transforms.size() < clouds.size())
      throw Error(poses_path.string() + ": " + std::to_string(transforms.size()) + " poses for " +
                  std::to_string(clouds.size()) + " clouds");
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      Pose pose;
      pose.T_world_sensor = transforms[i];
      pose.stamp = 0.1 * double(i);
      set_covariance(pose, config.pose);
      poses.push_back(pose);
    }
  }
  const bool progress = clouds.size() > 1 && isatty(STDERR_FILENO);
  nlohmann::json frames = nlohmann::json::array();
  FrameResult last;
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    const io::Cloud cloud = io::read_cloud(clouds[i]);
    last = pipeline.process(cloud.view(), poses[i]);
    for (const std::string& warning : last.warnings)
      std::cerr << (progress ? "\n" : "") << "relief: frame " << i << " (" << clouds[i].string() << "): " << warning
                << "\n";
    frames.push_back(frame_json(int(i), clouds[i].string(), last));
    if (progress) std::cerr << "\rframe " << i + 1 << "/" << clouds.size() << std::flush;
  }
  if (progress) std::cerr << "\n";
  write_json(o.json_out, {{"frames", frames}});
  if (!o.map_out.empty()) write_map_pcd(o.map_out, pipeline.map());
  if (!o.png_out.empty()) {
    RenderInput input;
    const ElevationMap& map = pipeline.map();
    input.grid = {map.size(), map.resolution(), map.origin_index()};
    input.height = map.layer(Layer::height);
    input.obstacles = last;
    input.robot_xy = poses.back().T_world_sensor.translation().head<2>();
    render_png(o.png_out, input);
  }
  return 0;
}

namespace {
Eigen::Vector2d read_xy(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>()}; }

HoleEdge read_edge(const nlohmann::json& j) {
  HoleEdge e;
  e.center = read_xy(j.at("edge_center"));
  e.ends = {read_xy(j.at("edge").at(0)), read_xy(j.at("edge").at(1))};
  e.normal_yaw = j.at("normal_yaw").get<double>();
  e.width = j.at("edge_width").get<double>();
  return e;
}

// Obstacles back from the detect JSON (or truth.json), for drawing.
FrameResult read_obstacles(const nlohmann::json& list) {
  FrameResult r;
  for (const auto& o : list) {
    const std::string type = o.at("type");
    if (type == "positive") {
      PositiveObstacle b;
      const auto& c = o.at("center");
      b.center = {c.at(0).get<double>(), c.at(1).get<double>(), c.at(2).get<double>()};
      b.length = o.at("length");
      b.width = o.at("width");
      b.height = o.at("height");
      b.yaw = o.at("yaw");
      for (int k = 0; k < 4; ++k) b.footprint[k] = read_xy(o.at("footprint").at(k));
      r.positives.push_back(b);
    } else if (type == "negative") {
      NegativeObstacle n;
      n.edge = read_edge(o);
      n.depth = o.at("depth");
      n.depth_is_lower_bound = o.value("depth_is_lower_bound", false);
      r.negatives.push_back(n);
    } else if (type == "trench") {
      Trench t;
      t.edge = read_edge(o);
      t.span = o.at("span");
      r.trenches.push_back(t);
    }
  }
  return r;
}
}  // namespace

int run_render(const RenderOptions& o) {
  const io::Cloud cloud = io::read_cloud(o.map_pcd);
  if (cloud.size() == 0) throw Error("render: '" + o.map_pcd + "' has no cells");
  if (!(o.resolution > 0)) throw Error("render: --resolution must be positive");
  Eigen::Vector2i lo(INT32_MAX, INT32_MAX), hi(INT32_MIN, INT32_MIN);
  const std::size_t ch = cloud.channels();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector2i g(int(std::floor(cloud.data[i * ch] / o.resolution)),
                            int(std::floor(cloud.data[i * ch + 1] / o.resolution)));
    lo = lo.cwiseMin(g);
    hi = hi.cwiseMax(g);
  }
  const int size = std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 1;
  if (size > 20000) throw Error("render: '" + o.map_pcd + "' spans too many cells at this --resolution");
  RenderInput input;
  input.grid = {size, o.resolution, lo};
  input.height.assign(std::size_t(size) * size, NAN);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector2i g = input.grid.cell_of({cloud.data[i * ch], cloud.data[i * ch + 1]});
    input.height[input.grid.index(g.x(), g.y())] = cloud.data[i * ch + 2];
  }
  if (!o.json_in.empty()) {
    std::ifstream in(o.json_in);
    if (!in) throw Error("cannot read '" + o.json_in + "'");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
      const nlohmann::json* list = nullptr;
      if (j.contains("frames")) {
        const auto& frames = j.at("frames");
        if (frames.empty()) throw Error("render: '" + o.json_in + "' has no frames");
        const int k = o.frame < 0 ? int(frames.size()) - 1 : o.frame;
        if (k >= int(frames.size())) throw Error("render: --frame " + std::to_string(k) + " is past the last frame");
        list = &frames.at(k).at("obstacles");
      } else {
        list = &j.at("obstacles");
      }
      input.obstacles = read_obstacles(*list);
    } catch (const nlohmann::json::exception& e) {
      throw Error("'" + o.json_in + "': " + e.what());
    }
  }
  render_png(o.png_out, input);
  return 0;
}

int run_config_dump(const ConfigOptions& o) {
  std::cout << io::dump_config_yaml(build_config(o));
  return 0;
}

}  // namespace relief::cli
