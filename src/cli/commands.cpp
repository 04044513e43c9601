#include "cli/commands.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <utility>

#include "cli/json_output.hpp"
#include "cli/render.hpp"
#include "io/file_bytes.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/config_io.hpp"
#include "relief/io/sequence_io.hpp"
#include "relief/relief.hpp"
#if RELIEF_HAS_ROS
#include "ros/bag.hpp"
#endif

namespace relief::cli {

Config build_config(const ConfigOptions& o);

namespace {
// A number as set_parameter text, with every digit: std::to_string(1e-7) is "0.000000".
std::string exact_text(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", v);
  return text;
}
}  // namespace

Config build_config(const ConfigOptions& o) {
  Config config;
  if (!o.sensor.empty()) config.sensor = SensorModel::preset(o.sensor);
  if (!o.config_file.empty()) io::load_config(o.config_file, config);
  if (o.sensor_height) set_parameter(config, "robot.sensor_height", exact_text(*o.sensor_height));
  if (o.max_points) set_parameter(config, "input.max_points", exact_text(*o.max_points));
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

// Float32 x y z relative to the VIEWPOINT: at 1e8 m a float's step is 8 m, so the origin is the
// multiple of kOriginStep nearest the map's centre (x, y) and the map's height origin (z). Near
// the world origin the VIEWPOINT is 0 and the coordinates are world coordinates.
void write_map_pcd(const std::string& path, const ElevationMap& map) {
  io::Cloud cloud;
  cloud.fields = {"x", "y", "z", "variance"};
  const Eigen::Vector2d origin(nearest_origin_step(map.center().x()), nearest_origin_step(map.center().y()));
  cloud.viewpoint = {origin.x(), origin.y(), map.height_origin(), 1, 0, 0, 0};
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix) {
      if (!map.is_known(ix, iy)) continue;
      const Eigen::Vector2d xy = map.position_of(ix, iy) - origin;
      cloud.data.insert(cloud.data.end(), {float(xy.x()), float(xy.y()), map.at(Layer::height, ix, iy),
                                           map.at(Layer::variance, ix, iy)});
    }
  io::write_pcd(path, cloud, io::PcdEncoding::binary);
}

// The planner grid as ROS map_server loads it: a PGM of the costs (row 0 the map's top, +y) and a
// YAML in mode raw, which hands the pixel values to nav_msgs/OccupancyGrid unchanged (255 reads
// as -1, unknown). The thresholds are map_server's defaults, for tools that ignore the mode.
void write_grid(const std::filesystem::path& yaml_path, const DetectionLayers& layers, double resolution) {
  std::filesystem::path pgm_path = yaml_path;
  pgm_path.replace_extension(".pgm");
  const int n = layers.size;
  std::string pgm = "P5\n" + std::to_string(n) + " " + std::to_string(n) + "\n255\n";
  pgm.reserve(pgm.size() + std::size_t(n) * n);
  for (int iy = n - 1; iy >= 0; --iy)
    for (int ix = 0; ix < n; ++ix) pgm += char(std::uint8_t(layers.cost[std::size_t(iy) * n + ix]));
  io::write_file_bytes(pgm_path, pgm);
  std::string image;  // a double-quoted YAML string: the file name may hold ':' or '#'
  for (char c : pgm_path.filename().string()) image += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  const std::string yaml = "image: \"" + image + "\"\nmode: raw\nresolution: " + exact_text(resolution) +
                           "\norigin: [" + exact_text(layers.origin_index.x() * resolution) + ", " +
                           exact_text(layers.origin_index.y() * resolution) +
                           ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  io::write_file_bytes(yaml_path, yaml);
}

void write_json(const std::string& path, const nlohmann::json& j) {
  if (path.empty())
    write_stdout(json_text(j));
  else
    io::write_file_bytes(path, json_text(j));
}

}  // namespace

void write_stdout(const std::string& text) {
  std::cout << text << std::flush;
  // eval prints its tables with printf: C's stdout has its own buffer and error flag.
  const bool c_failed = std::fflush(stdout) != 0 || std::ferror(stdout);
  if (!std::cout || c_failed) throw Error("standard output: write error (disk full or pipe closed?)");
}

namespace {

// One frame of `detect`'s input: the cloud (valid until the next frame is read), its pose, and
// where both came from for messages and the JSON's "source".
struct InputFrame {
  std::string source, pose_source;
  PointCloudView cloud;
  Pose pose;
};

// The frames of --cloud with --pose, or of a --sequence folder, read one at a time.
class FileFrames {
 public:
  FileFrames(const DetectOptions& o, const Config& config) : sequence_(o.sequence) {
    limits_.max_points = std::size_t(config.input.max_points);
    if (!o.cloud.empty()) {
      clouds_.push_back(o.cloud);
      poses_.push_back(parse_pose(o.pose));
      poses_.back().covariance = default_pose_covariance(config.pose);
      return;
    }
    io::SequenceFiles files = io::read_sequence_files(o.sequence);
    clouds_ = std::move(files.clouds);
    for (std::size_t i = 0; i < clouds_.size(); ++i) {
      Pose pose;
      pose.T_world_sensor = files.poses[i];
      pose.stamp = io::kSequenceFramePeriod * double(i);
      pose.covariance = default_pose_covariance(config.pose);
      poses_.push_back(pose);
    }
  }
  std::size_t size() const { return clouds_.size(); }
  bool next(InputFrame& frame) {
    if (next_ == clouds_.size()) return false;
    cloud_ = io::read_cloud(clouds_[next_], limits_);
    frame.source = clouds_[next_].string();
    // The pipeline knows neither the file nor the line of poses.txt that the pose came from.
    frame.pose_source = sequence_.empty() ? "--pose"
                                          : (std::filesystem::path(sequence_) / "poses.txt").string() + ":" +
                                                std::to_string(next_ + 1);
    frame.cloud = cloud_.view();
    frame.pose = poses_[next_++];
    return true;
  }

 private:
  std::string sequence_;
  io::ReadLimits limits_;
  std::vector<std::filesystem::path> clouds_;
  std::vector<Pose> poses_;
  std::size_t next_ = 0;
  io::Cloud cloud_;
};

#if RELIEF_HAS_ROS
// The clouds of a --bag, each with its pose from --pose-topic or /tf (src/ros/bag.hpp).
class BagFrames {
 public:
  BagFrames(const DetectOptions& o, const Config& config)
      : reader_({o.bag, o.cloud_topic, o.pose_topic, o.tf_world}),
        pose_source_(o.pose_topic.empty() ? "/tf from '" + o.tf_world + "'" : o.pose_topic),
        default_covariance_(default_pose_covariance(config.pose)) {}
  bool next(InputFrame& frame) {
    ros1::BagFrame message;
    const bool more = reader_.next(message);
    for (const std::string& warning : reader_.take_warnings()) std::cerr << "relief: " << warning << "\n";
    if (!more) return false;
    frame.source = message.source;
    frame.pose_source = pose_source_;
    frame.cloud = message.cloud;
    frame.pose.T_world_sensor = message.T_world_sensor;
    frame.pose.stamp = message.stamp;
    frame.pose.covariance = message.covariance.value_or(default_covariance_);
    return true;
  }
  std::size_t skipped() const { return reader_.clouds_skipped(); }

 private:
  ros1::BagReader reader_;
  std::string pose_source_;
  Eigen::Matrix<double, 6, 6> default_covariance_;
};
#endif

}  // namespace

int run_detect(const DetectOptions& o) {
  const int inputs = int(!o.cloud.empty()) + int(!o.sequence.empty()) + int(!o.bag.empty());
  if (inputs != 1) throw Error("detect: give one of --cloud (with --pose), --sequence or --bag");
  if (!o.cloud.empty() && o.pose.empty()) throw Error("detect: --cloud needs --pose x,y,z,roll,pitch,yaw");
  if (o.cloud.empty() && !o.pose.empty())
    throw Error("detect: --pose goes with --cloud; a --sequence takes its poses from poses.txt, a --bag from "
                "--pose-topic or --tf");
  if (o.bag.empty() && (!o.cloud_topic.empty() || !o.pose_topic.empty() || !o.tf_world.empty()))
    throw Error("detect: --cloud-topic, --pose-topic and --tf go with --bag");
  const Config config = build_config(o.config);
  Pipeline pipeline(config);

  std::function<bool(InputFrame&)> next;
  std::size_t count = 0;  // 0: not known before reading
  std::optional<FileFrames> files;
#if RELIEF_HAS_ROS
  std::optional<BagFrames> bag;
  if (!o.bag.empty()) {
    bag.emplace(o, config);
    next = [&](InputFrame& frame) { return bag->next(frame); };
  }
#else
  if (!o.bag.empty()) throw Error("detect: --bag needs ROS 1, and this relief was built without it (docs/ros.md)");
#endif
  if (o.bag.empty()) {
    files.emplace(o, config);
    count = files->size();
    next = [&](InputFrame& frame) { return files->next(frame); };
  }

  const bool progress = count > 1 && isatty(STDERR_FILENO);
  nlohmann::json frames = nlohmann::json::array();
  FrameResult last;
  Eigen::Vector2d robot_xy = Eigen::Vector2d::Zero();
  InputFrame frame;
  for (int i = 0; next(frame); ++i) {
    try {
      last = pipeline.process(frame.cloud, frame.pose);
    } catch (const Error& e) {
      throw Error("frame " + std::to_string(i) + " (" + frame.source + ", pose from " + frame.pose_source + "): " + e.what());
    }
    for (const std::string& warning : last.warnings)
      std::cerr << (progress ? "\n" : "") << "relief: frame " << i << " (" << frame.source << "): " << warning << "\n";
    frames.push_back(frame_json(i, frame.source, last));
    robot_xy = frame.pose.T_world_sensor.translation().head<2>();
    if (progress) std::cerr << "\rframe " << i + 1 << "/" << count << std::flush;
  }
  if (progress) std::cerr << "\n";
#if RELIEF_HAS_ROS
  if (bag && frames.empty())
    throw Error("bag '" + o.bag + "': none of its " + std::to_string(bag->skipped()) + " clouds on " + o.cloud_topic +
                " had a pose (see the warnings above)");
#endif
  write_json(o.json_out, {{"frames", frames}});
  if (!o.map_out.empty()) write_map_pcd(o.map_out, pipeline.map());
  if (!o.grid_out.empty()) write_grid(o.grid_out, pipeline.layers(), pipeline.map().resolution());
  if (!o.png_out.empty()) {
    RenderInput input;
    const ElevationMap& map = pipeline.map();
    input.grid = {map.size(), map.resolution(), map.origin_index()};
    input.height = map.layer(Layer::height);
    input.height_origin = map.height_origin();
    input.obstacles = last;
    input.robot_xy = robot_xy;
    render_png(o.png_out, input);
  }
  return 0;
}

int run_render(const RenderOptions& o) {
  io::ReadLimits limits;
  if (o.max_points) {
    Config config;
    set_parameter(config, "input.max_points", exact_text(*o.max_points));
    limits.max_points = std::size_t(config.input.max_points);
  }
  RenderInput input = map_from_cloud(io::read_cloud(o.map_pcd, limits), o.resolution, o.map_pcd);
  if (!o.json_in.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(io::read_file_bytes(o.json_in));
    } catch (const nlohmann::json::exception& e) {
      throw Error("'" + o.json_in + "': " + e.what());
    }
    input.obstacles = obstacles_from_json(j, o.frame, o.json_in);
  }
  render_png(o.png_out, input);
  return 0;
}

int run_config_dump(const ConfigOptions& o) {
  write_stdout(io::dump_config_yaml(build_config(o)));
  return 0;
}

}  // namespace relief::cli
