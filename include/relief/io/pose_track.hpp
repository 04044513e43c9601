#pragma once
// Poses that arrive at their own rate (a localiser's topic, tf), looked up at a cloud's stamp.
// Part of relief::io; the bag reader and the ROS node pair each cloud with its pose through it.
#include <optional>
#include <vector>

#include <Eigen/Geometry>

namespace relief::io {

// Seconds within which a cloud's stamp must have a pose sample on each side (`relief detect --bag`,
// relief_node's covariance topic).
inline constexpr double kMaxPoseGap = 0.1;

struct StampedPose {
  double stamp = 0;  // s
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
  // x y z roll pitch yaw (m², rad²) when the source gave one.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
};

// True when `stamp` has a sample at or before it and one at or after it (the same one if equal),
// each at most max_gap seconds away. `sorted` is in ascending order.
bool bracketed(const std::vector<double>& sorted, double stamp, double max_gap);

class PoseTrack {
 public:
  // Any order; a pose with the stamp of one already held replaces it.
  void add(const StampedPose& pose);
  // Forgets the samples older than `stamp` (a node keeps a few seconds).
  void drop_before(double stamp);
  std::size_t size() const { return poses_.size(); }

  // The pose at `stamp` between the samples around it: translation linear, rotation by slerp,
  // covariance the same blend of theirs (or none when either has none). nullopt unless the
  // samples' stamps bracket it within max_gap (bracketed): no extrapolation, no bridging of a gap
  // in the source.
  std::optional<StampedPose> at(double stamp, double max_gap) const;

 private:
  std::vector<double> stamps_;
  std::vector<StampedPose> poses_;
};

}  // namespace relief::io
