#pragma once
// The mapping stage (paper section 3.1): movement update (eq. 5) and measurement update
// (eqs. 3-4 and a 1-D Kalman fusion per cell), on the CPU with OpenMP.
#include <cstdint>
#include <memory>

#include "relief/config.hpp"
#include "relief/elevation_map.hpp"
#include "relief/point_cloud.hpp"
#include "relief/pose.hpp"

namespace relief {

struct IntegrateStats {
  std::int64_t points_in = 0;
  std::int64_t points_used = 0;
  std::int64_t rejected_nonfinite = 0;  // NaN or Inf coordinates
  std::int64_t rejected_body = 0;       // inside robot.body
  std::int64_t rejected_range = 0;      // outside [min_range, max_range]
  std::int64_t rejected_outside = 0;    // outside the map (their rays still clear cells)
  std::int64_t cells_fused = 0;         // Kalman-fused with the previous estimate
  std::int64_t cells_reset = 0;         // new, or a surface above the estimate (box appeared)
  std::int64_t cells_ignored_below = 0; // a surface below the estimate (sides under a top)
  std::int64_t cells_seen_through = 0;  // a ray passed clearly below them: forgotten or lowered
  std::int64_t rays_traced = 0;         // rays walked through the map (free space, seeing through)
  std::int64_t cells_cleared = 0;       // left the map when it recentred
};

// The height (world z; the map keeps it from its height_origin()) and variance of one point: eq. 3
// and eq. 4 with its Jacobians.
struct PointMeasurement {
  double height;
  double variance;
};
PointMeasurement measure_point(const Eigen::Vector3d& p_sensor, const Pose& pose,
                               const SensorModel& sensor);

namespace detail {

// What a map keeps of the poses it was given, for both backends: time may not go back, and
// eq. 5 grows the variances by the displacement since the last movement update.
class PoseHistory {
 public:
  // Throws relief::Error when the stamp is earlier than the last accepted one.
  void check_stamp(const Pose& pose) const;
  // Takes the pose as the last one and returns eq. 5's variance growth for it: 0 for the first
  // pose and within movement_update_period of the last movement update.
  double accept(const Pose& pose, double movement_update_period);

 private:
  bool has_last_ = false;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();
  double last_movement_stamp_ = 0;
  double last_stamp_ = 0;
};

}  // namespace detail

class Mapper {
 public:
  // Throws relief::Error naming the key of an invalid configuration. Allocates every buffer a
  // scan needs up to `reserve_points`; larger scans grow them once.
  explicit Mapper(const Config& config, std::size_t reserve_points = 1 << 17);
  ~Mapper();
  Mapper(Mapper&&) noexcept;
  Mapper& operator=(Mapper&&) noexcept;

  // Recentring, the movement update (eq. 5), then the measurement update of one scan (sensor
  // frame). Invalid points are skipped and counted. Throws relief::Error for an invalid pose,
  // before the map is touched.
  IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose);

  const ElevationMap& map() const { return map_; }
  ElevationMap& map() { return map_; }
  const Config& config() const { return config_; }

 private:
  struct Scratch;
  void movement_update(const Pose& pose);
  Config config_;
  ElevationMap map_;
  std::unique_ptr<Scratch> scratch_;
  detail::PoseHistory history_;
};

}  // namespace relief
