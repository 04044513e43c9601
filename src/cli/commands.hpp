#pragma once
// The subcommands of `relief`, each a thin layer over the public API.
#include <optional>
#include <string>
#include <vector>

namespace relief::cli {

struct ConfigOptions {
  std::string config_file;
  std::vector<std::string> sets;  // key=value
  std::optional<double> sensor_height;
  std::string sensor;             // preset name of the noise model
  std::string backend;
  std::string pose_sigma;         // "position[,angle]": pose.position_sigma, pose.angle_sigma
  std::optional<double> max_points;  // input.max_points
};

struct DetectOptions {
  ConfigOptions config;
  std::string cloud, pose, sequence;
  std::string bag, cloud_topic, pose_topic, tf_world;  // --bag with --cloud-topic, --pose-topic | --tf
  std::string json_out, png_out, map_out, grid_out;
};

struct SimulateOptions {
  std::string scene = "regular", sensor = "os1-64", out, bag;
  std::uint64_t seed = 1;
  int frames = 10;
  double sensor_height = 0.8, speed = 0.2, range_sigma = 0.02, pose_sigma = 0.0, angle_sigma = 0.0;
  int glitch_frame = -1;
  bool body = false;
};

struct RenderOptions {
  std::string map_pcd, json_in, png_out;
  std::optional<double> max_points;  // input.max_points for reading the map
  double resolution = 0.1;
  int frame = -1;
};

struct EvalOptions {
  ConfigOptions config;
  int scenes = 10;
  std::uint64_t seed = 1;
  std::string types = "all", json_out, sensor = "os1-64";
  int frames = 20;
};

// Writes and flushes `text` to standard output; throws relief::Error when that fails.
void write_stdout(const std::string& text);

int run_detect(const DetectOptions& options);
int run_simulate(const SimulateOptions& options);
int run_render(const RenderOptions& options);
int run_eval(const EvalOptions& options);
int run_config_dump(const ConfigOptions& options);

}  // namespace relief::cli
