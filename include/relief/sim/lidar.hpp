#pragma once
// A synthetic spinning lidar: beam tables of common sensors and an Embree ray caster that scans a
// Scene from a sensor pose. Part of relief::sim; no Embree type appears here.
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "relief/point_cloud.hpp"
#include "relief/pose.hpp"
#include "relief/sensor_model.hpp"
#include "relief/sim/scene.hpp"

namespace relief::sim {

// Beam table and noise of a spinning lidar. Every beam fires at `columns` azimuths per turn,
// evenly spaced counter-clockwise from +x (column c at 2 pi c / columns). The rays start at the
// sensor origin and are infinitely thin; one scan is taken from one pose (no motion during the
// sweep).
struct LidarModel {
  std::string name = "custom";
  std::vector<double> elevations_deg;  // one per beam, ascending: ring 0 is the lowest beam
  int columns = 1024;                  // firings per beam per turn
  double rotation_hz = 10;             // turns per second, the frame rate of a sequence
  double range_sigma = 0.02;           // m, 1-sigma Gaussian noise along the beam
  double dropout = 0;                  // probability that a return is lost at random
  double min_range = 0.3;              // m; nearer returns are lost
  double max_range = 100;              // m; farther returns are lost
  // rad, the 1-σ angular spread for sensor_model() (the presets: the detector's preset of the
  // sensor, SensorModel::preset); the rays themselves are thin.
  double beam_divergence = 0.003;
  // The carrying vehicle's own body as axis-aligned boxes in the sensor frame (a car's roof and
  // hood below a roof-mounted lidar, a mast beside it; see vehicle_body). Rays hit them like
  // any surface (Surface::body), before the scene when nearer; they move with the sensor. A box
  // that contains the sensor origin gives no returns at all (the ray starts inside it, and a
  // real sensor sits in a housing it does not see). Empty by default.
  std::vector<Eigen::AlignedBox3d> body;

  // "vlp16" (16 beams, -15..+15 deg, 1800 columns), "hdl32" (32 beams, -30.67..+10.67 deg,
  // 2170 columns), "os1-64" (64 beams, -16.6..+16.6 deg, 1024 columns; "os1-64-512" and
  // "os1-64-2048" with 512 and 2048), "os1-128" (128 beams, -22.5..+22.5 deg, 1024 columns;
  // "os1-128-2048" with 2048):
  // all at 10 Hz, sigma 0.02 m, no dropout, 0.3-100 m. "hdl64" is the Velodyne HDL-64E (S2) of
  // KITTI, conventionally mounted 1.73 m above the road: 64 beams in two blocks, 32 upper ones
  // from +2.0 to -8.33 deg (1/3 deg apart) and 32 lower ones from -8.83 to -24.8 deg (about
  // 1/2 deg apart), 2083 columns (0.17 deg at 10 Hz), sigma 0.02 m, 0.9-120 m (the datasheet's
  // 120 m range; returns nearer than about 0.9 m are not reported), divergence 2 mrad. No
  // preset has a body. Throws relief::Error listing the known names for an unknown one.
  static LidarModel preset(const std::string& name);
  static std::vector<std::string> preset_names();

  int beams() const { return int(elevations_deg.size()); }
  // The detector's view of this sensor: name, range_sigma, beam_divergence, min and max range,
  // and the largest angle between adjacent beams (vertical_resolution).
  SensorModel sensor_model() const;
  // Throws relief::Error naming the field when the model cannot be scanned with (no beams,
  // columns < 1, an elevation outside [-90, 90], a negative sigma, dropout outside [0, 1], a
  // body box that is not finite or has min > max, ...).
  void validate() const;
};

// A plausible ego body for a sensor `sensor_height` m above the ground, in the sensor frame
// (x forward, z up), for LidarModel::body. From 1.2 m up: a generic passenger car with a
// roof-mounted lidar (KITTI's is 1.73 m up): the sensor 0.2 m above the roof, the body 5.0 m
// long (x in [-2.8, 2.2], the sensor a little ahead of the middle) and 1.8 m wide, a lower body
// from the ground to a hood/boot line at 1.0 m (at most 65 % of the roof height) over the whole
// length, and a cabin 1.6 m wide from x = -1.6 to 0.6 up to the roof. Below 1.2 m: a small
// robot, a chassis 0.9 x 0.6 m up to 0.4 m (at most the sensor height less 0.3 m) and a mast
// or arm 1.2-1.5 m ahead of the sensor, 0.2 m wide, 0.8-1.1 m above the ground (what robot
// users see in their scans as points 0.8-1.1 m above the road, 1.2-1.5 m from the sensor).
// Throws relief::Error for a non-finite or non-positive height.
std::vector<Eigen::AlignedBox3d> vehicle_body(double sensor_height);

// The relief::Config robot.body (x_min, y_min, z_min, x_max, y_max, z_max) that holds all of
// `body`, grown by `margin` m on every side: what a user measures of the robot and adds a few
// range σ to. Empty for an empty body.
std::vector<double> body_filter_box(const std::vector<Eigen::AlignedBox3d>& body, double margin);

// What a ray hit. Hedges are obstacles; the ego body and movers have their own kinds.
enum class Surface : std::uint8_t { terrain = 0, obstacle = 1, body = 2, moving = 3 };

// One scan, points in the sensor frame, ordered by ring then column.
struct Scan {
  std::vector<float> xyzi;            // x y z intensity per point (KITTI .bin layout)
  std::vector<std::uint16_t> ring;    // beam index per point (0: lowest beam)
  std::vector<std::uint16_t> column;  // azimuth column per point
  std::vector<Surface> surface;       // what the ray hit

  std::size_t size() const { return ring.size(); }
  // Zero-copy view for relief::Pipeline / Mapper (stride 16 bytes).
  PointCloudView view() const { return {xyzi.data(), size(), 4 * sizeof(float)}; }
};

struct RayHit {
  double distance = 0;                                // m along the unit direction
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // world frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, geometric, facing the ray
  Surface surface = Surface::terrain;
};

class Scanner {
 public:
  // Copies the scene's meshes into an Embree scene and builds its BVH. Throws relief::Error for
  // an invalid model (see LidarModel::validate) or when Embree fails (with Embree's message).
  Scanner(const Scene& scene, LidarModel model);
  ~Scanner();
  Scanner(Scanner&&) noexcept;
  Scanner& operator=(Scanner&&) noexcept;

  // One full turn from the sensor pose, traced in packets of 16 rays on all OpenMP threads.
  // A ray that hits nothing within max_range, or whose noisy range falls outside
  // [min_range, max_range], or that drops out, gives no point. Noise and dropout are functions
  // of (seed, frame, ring, column) only, so the result is bit-identical for any thread count.
  // Intensity is a plausible made-up value in [0, 1]: reflectivity (terrain 0.3, obstacles
  // 0.6, body 0.5, movers 0.6) times the cosine of the incidence angle. Besides the Embree
  // meshes each ray meets, analytically, the hedges (porous, see HedgeSpec: the depth of a
  // return is drawn from (seed, frame, ring, column) too), the movers where they are at
  // frame / model().rotation_hz, and the model's body boxes; the nearest return wins. Throws
  // relief::Error for a non-finite pose.
  Scan scan(const Eigen::Isometry3d& T_world_sensor, std::uint64_t seed,
            std::uint64_t frame = 0) const;
  Scan scan(const Pose& pose, std::uint64_t seed, std::uint64_t frame = 0) const;

  // The first surface along one ray (world frame, direction need not be unit), no noise;
  // nullopt when nothing is hit within max_distance. The static scene only: the meshes and
  // the hedges' outer boxes (as if solid), no movers and no body.
  std::optional<RayHit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                             double max_distance = std::numeric_limits<double>::infinity()) const;

  const LidarModel& model() const;
  // Threads for scan(); 0 (the default) uses OpenMP's default.
  void set_threads(int threads);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relief::sim
