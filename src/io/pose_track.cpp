// Poses looked up between their samples (relief/io/pose_track.hpp).
#include "relief/io/pose_track.hpp"

#include <algorithm>
#include <iterator>

namespace relief::io {

bool bracketed(const std::vector<double>& sorted, double stamp, double max_gap) {
  const auto after = std::lower_bound(sorted.begin(), sorted.end(), stamp);
  if (after == sorted.end() || *after - stamp > max_gap) return false;
  if (*after == stamp) return true;
  return after != sorted.begin() && stamp - *std::prev(after) <= max_gap;
}

void PoseTrack::add(const StampedPose& pose) {
  // Sources publish in order, so this is almost always an append.
  const auto at = std::lower_bound(stamps_.begin(), stamps_.end(), pose.stamp);
  const auto index = at - stamps_.begin();
  if (at != stamps_.end() && *at == pose.stamp) {
    poses_[std::size_t(index)] = pose;
    return;
  }
  stamps_.insert(at, pose.stamp);
  poses_.insert(poses_.begin() + index, pose);
}

void PoseTrack::drop_before(double stamp) {
  const auto end = std::lower_bound(stamps_.begin(), stamps_.end(), stamp);
  poses_.erase(poses_.begin(), poses_.begin() + (end - stamps_.begin()));
  stamps_.erase(stamps_.begin(), end);
}

std::optional<StampedPose> PoseTrack::at(double stamp, double max_gap) const {
  if (!bracketed(stamps_, stamp, max_gap)) return std::nullopt;
  const std::size_t after = std::size_t(std::lower_bound(stamps_.begin(), stamps_.end(), stamp) - stamps_.begin());
  if (stamps_[after] == stamp) return poses_[after];
  const StampedPose& a = poses_[after - 1];
  const StampedPose& b = poses_[after];
  const double t = (stamp - a.stamp) / (b.stamp - a.stamp);
  StampedPose pose;
  pose.stamp = stamp;
  pose.T_world_sensor.linear() =
      Eigen::Quaterniond(a.T_world_sensor.linear())
          .slerp(t, Eigen::Quaterniond(b.T_world_sensor.linear()))
          .normalized()
          .toRotationMatrix();
  pose.T_world_sensor.translation() =
      (1 - t) * a.T_world_sensor.translation() + t * b.T_world_sensor.translation();
  if (a.covariance && b.covariance) pose.covariance = (1 - t) * *a.covariance + t * *b.covariance;
  return pose;
}

}  // namespace relief::io
