#pragma once
// Every parameter of every stage, with defaults for a 0.1 m map. Each field is also reachable by
// its dotted key ("ground.th_dist") through set_parameter / parameter_table, which is how YAML
// files and `relief detect --set key=value` reach it; docs/configuration.md lists them all.
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "relief/sensor_model.hpp"

namespace relief {

struct MapConfig {
  double resolution = 0.1;            // m per cell
  double length = 20.0;               // m, side of the square map
  double max_cells = 25e6;            // refuse maps larger than this (memory guard)
};

struct MapperConfig {
  double mahalanobis_gate = 3.0;      // a scan's cell estimate beyond this many σ is an outlier
  double top_band_sigmas = 5.0;       // within a scan, points this many sensor σ below a cell's top join it
  double min_variance = 1e-6;         // m², floor of a cell's variance
  double max_variance = 1.0;          // m², cap of a cell's variance (the cell is kept, not erased)
  double movement_update_period = 0;  // s between movement updates (eq. 5); 0 = every frame
  double free_margin = 0.0;           // m; rays are traced where they pass this far below the base
  double free_grade = 0.2;            // and below a height rising this much per metre ahead (slopes)
  // A ray that passes this far (and mahalanobis_gate σ) below a cell's surface proves the surface
  // is gone: a moved object, or a frame with a bad pose (docs/algorithms.md, "Seeing through").
  double clear_margin = 0.05;         // m
};

struct GroundConfig {
  double tile_size = 1.0;       // m, side of one plane segment (Zermas' N_segs, in 2-D)
  int n_iter = 3;               // GPF refinement iterations per segment
  int n_lpr = 20;               // cells averaged for the lowest point representative
  double th_seeds = 0.08;       // m above the LPR that a seed may lie
  double th_dist = 0.05;        // m from the plane that a cell is ground
  double seed_band = 0.15;      // m around the predicted ground a seed must lie in
  double max_grade = 0.2;       // extra seed band per metre away from supported ground
  double above_threshold = 0.1; // m over the ground that a cell is an obstacle
  double below_threshold = 0.1; // m under the ground that a cell is a hole
  int min_support = 8;          // ground cells a segment needs for a plane of its own
};

struct ClusterConfig {
  double radius = 0.25;   // m, centre distance that connects two obstacle cells
  int min_cells = 3;      // smaller clusters are dropped as noise
  // m² of cells seen as ground that one box may cover: a cluster whose box covers more (an L-shaped
  // wall, a kerb beside a parked car) is reported as several boxes.
  double max_ground_area = 0.5;
  // Two obstacle cells within the radius are one surface only where the lower stands at least this
  // share of the higher's height above the ground; a cluster that holds such a step (a pole beside
  // a kerb, a car beside it) is split there (src/cluster/height_steps.cpp). 0: never split.
  double step_ratio = 0.25;
};

struct NegativeConfig {
  double detection_radius = 8.0;  // m from the robot (Th_dist of section 3.4)
  double blind_radius = 0.0;      // m around the robot never searched (0: none)
  int min_cells = 4;              // hole cells a negative obstacle needs
  double hole_depth = 0.08;       // m below the ground that a ray must prove for an unseen hole
  double edge_margin = 0.005;      // m below the ground that a ray's crossing joins a proven hole
  double th_height = 0.1;         // m, Th of the type confirmation (far side at base height ± Th)
  int trench_min_cells = 5;       // N of the type confirmation
  double max_trench_span = 1.5;   // m beyond the edge that the far side of a trench may lie
};

struct RobotConfig {
  double sensor_height = 0.8;     // m, sensor origin above the ground under the robot
  double wheelbase = 0.6;         // m; holes whose near edge is wider need their type confirmed
  double wheel_radius = 0.15;     // m; a trench narrower than a wheel is crossed on its rims (sag)
  double ground_clearance = 0.15; // m
  double max_step_height = 0.15;  // m
  double max_gap = 0.3;           // m
  double max_drop = 0.15;         // m
  // The robot's own body as a box in the sensor frame: x_min, y_min, z_min, x_max, y_max, z_max
  // (m). Returns inside it are dropped before mapping and counted (rejected_body). Empty: none.
  std::vector<double> body;
};

// The planner grid (DetectionLayers::cost, `relief detect --grid`): nav_msgs/OccupancyGrid's
// values, 0 free and 100 lethal (obstacles and holes the robot cannot cross).
struct GridConfig {
  int crossable_cost = 50;  // cells of an obstacle or hole the robot can cross
  int unknown_cost = -1;    // cells never seen (OccupancyGrid's "unknown")
};

// What a pose may do between frames, and the uncertainty of poses that carry none.
struct PoseConfig {
  // 1σ of the position (m) and of roll, pitch, yaw (rad) for poses without a covariance of
  // their own (poses.txt, --pose): they become Σ_r and Σ_R of eq. 4.
  double position_sigma = 0.0;
  double angle_sigma = 0.0;
  // A pose that moved faster than this since the last accepted one is refused for its frame and
  // the map is not touched.
  double max_speed = 30.0;          // m/s along the ground (108 km/h)
  double max_vertical_speed = 3.0;  // m/s up or down
  double max_turn_rate = 3.0;       // rad/s, the angle of the rotation between the two poses
  // After this many refused poses in a row the robot was relocalised, not glitched: the map is
  // cleared and the pose taken.
  int relocalize_after = 10;
};

// Limits on what one frame may bring in, checked before anything is allocated for it.
struct InputConfig {
  // Points per cloud: the file readers and Pipeline::process refuse larger clouds. A 128-beam
  // lidar with dual returns makes about 1.8 million points a scan at its slowest spin (Hesai
  // Pandar128 at 5 Hz); the default leaves room for that five times over.
  double max_points = 1e7;
};

struct Config {
  InputConfig input;
  MapConfig map;
  MapperConfig mapper;
  SensorModel sensor;
  GroundConfig ground;
  ClusterConfig cluster;
  NegativeConfig negative;
  RobotConfig robot;
  GridConfig grid;
  PoseConfig pose;
  std::string backend = "cpu";  // cpu | opencl | auto
  // OpenMP threads of the CPU stages (and of the host code beside OpenCL kernels); 0: OpenMP's
  // own setting (OMP_NUM_THREADS, else one per core). One by default: a robot's cores are shared
  // with other nodes, and a frame split over threads waits for the slowest, which a busy core
  // descheduled (docs/benchmarks.md, "Shared cores"). The result does not depend on it.
  int threads = 1;
};

struct ParameterInfo {
  std::string key;
  std::string default_value;
  std::string description;
};

// Every parameter with its default and meaning, in a stable order.
std::vector<ParameterInfo> parameter_table();
// Sets one parameter from text. Throws relief::Error naming the key when it is unknown, when the
// value does not parse, or when it is out of range.
void set_parameter(Config& config, std::string_view key, std::string_view value);
std::string get_parameter(const Config& config, std::string_view key);
// Whether the key takes a list of numbers (robot.body) rather than one value; false for an
// unknown key.
bool is_list_parameter(std::string_view key);
// Checks ranges and the consistency of the whole configuration; throws relief::Error naming the key.
void validate(const Config& config);
// The covariance of eq. 4 for a pose that carries none (poses.txt, --pose, a Python call without
// one): diag(position_sigma² x3, angle_sigma² x3), x y z roll pitch yaw.
Eigen::Matrix<double, 6, 6> default_pose_covariance(const PoseConfig& pose);

}  // namespace relief
