// Straight drives through a scene, with the sensor tilted by the ground under the robot.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "relief/error.hpp"
#include "relief/sim/sequence.hpp"
#include "sim/polygon.hpp"
#include "sim/random.hpp"

namespace relief::sim {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("make_trajectory: " + what);
}

// Nearest distance ahead at which `outline` enters the corridor, in the robot's frame at start.
double entry_distance(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& start,
                      const Eigen::Vector2d& ahead, double half_width) {
  const Eigen::Vector2d left(-ahead.y(), ahead.x());
  Polygon local;
  for (const auto& p : outline) local.emplace_back(ahead.dot(p - start), left.dot(p - start));
  if (signed_area(local) < 0) std::reverse(local.begin(), local.end());
  local = clip_left(local, {0, -half_width}, {1, -half_width});  // keeps l >= -half_width
  local = clip_left(local, {1, half_width}, {0, half_width});    // keeps l <= half_width
  local = clip_left(local, {0, 1}, {0, 0});                      // keeps s >= 0
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& p : local) nearest = std::min(nearest, p.x());
  return nearest;
}

}  // namespace

double free_distance(const Scene& scene, const Eigen::Vector2d& start, double yaw,
                     double half_width) {
  const Eigen::Vector2d ahead(std::cos(yaw), std::sin(yaw));
  double nearest = std::numeric_limits<double>::infinity();
  for (const PositiveObstacle& box : scene.truth().positives)
    nearest = std::min(nearest, entry_distance({box.footprint.begin(), box.footprint.end()}, start,
                                               ahead, half_width));
  for (const HoleOutline& hole : scene.holes())
    nearest = std::min(nearest, entry_distance(hole.polygon, start, ahead, half_width));
  return nearest;
}

Trajectory make_trajectory(const Scene& scene, const TrajectoryOptions& options) {
  return make_trajectory_part(scene, options, 0, options.frames);
}

Trajectory make_trajectory_part(const Scene& scene, const TrajectoryOptions& options, int first, int count) {
  require(first >= 0 && count >= 0, "a part needs first >= 0 and count >= 0");
  require(options.frames >= 1, "frames must be >= 1, got " + std::to_string(options.frames));
  require(std::isfinite(options.rate_hz) && options.rate_hz > 0, "rate_hz must be positive");
  require(std::isfinite(options.speed) && options.speed >= 0, "speed must be >= 0");
  require(std::isfinite(options.sensor_height) && options.sensor_height > 0,
          "sensor_height must be positive");
  require(std::isfinite(options.stop_distance) && options.stop_distance >= 0,
          "stop_distance must be >= 0");
  require(std::isfinite(options.corridor_half_width) && options.corridor_half_width >= 0,
          "corridor_half_width must be >= 0");
  require(std::isfinite(options.position_sigma) && options.position_sigma >= 0,
          "position_sigma must be >= 0");
  require(std::isfinite(options.angle_sigma) && options.angle_sigma >= 0,
          "angle_sigma must be >= 0");
  require(options.glitch_frame >= -1 && options.glitch_frame < options.frames,
          "glitch_frame must be in [-1, frames), got " + std::to_string(options.glitch_frame));
  require(options.glitch_offset.allFinite(), "glitch_offset must be finite");
  require(std::isfinite(options.glitch_yaw), "glitch_yaw must be finite");
  const Eigen::Vector2d start = options.start.value_or(scene.spec().robot_start);
  const double yaw = options.yaw.value_or(scene.spec().robot_yaw);
  require(start.allFinite() && std::isfinite(yaw), "start and yaw must be finite");

  const Eigen::Vector2d ahead(std::cos(yaw), std::sin(yaw));
  const double max_travel = std::max(
      0.0, free_distance(scene, start, yaw, options.corridor_half_width) - options.stop_distance);

  Trajectory trajectory;
  trajectory.sensor_height = options.sensor_height;
  trajectory.rate_hz = options.rate_hz;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  covariance.diagonal().head<3>().setConstant(options.position_sigma * options.position_sigma);
  covariance.diagonal().tail<3>().setConstant(options.angle_sigma * options.angle_sigma);

  const int end = int(std::min<std::int64_t>(std::int64_t(first) + count, options.frames));
  for (int k = first; k < end; ++k) {
    const double stamp = k / options.rate_hz;
    const Eigen::Vector2d xy = start + std::min(options.speed * stamp, max_travel) * ahead;
    // The robot's z axis is the ground normal; its x axis the heading laid onto the ground.
    const Eigen::Vector3d z_axis = scene.ground_normal(xy);
    const Eigen::Vector3d heading(ahead.x(), ahead.y(), 0);
    const Eigen::Vector3d x_axis = (heading - heading.dot(z_axis) * z_axis).normalized();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() << x_axis, z_axis.cross(x_axis), z_axis;
    T.translation() << xy, scene.surface_height(xy) + options.sensor_height;
    trajectory.true_poses.push_back(T);

    Pose pose;
    pose.T_world_sensor = T;
    pose.covariance = covariance;
    pose.stamp = stamp;
    const std::uint64_t key = stream_key(options.noise_seed, std::uint64_t(k));
    if (options.position_sigma > 0)
      for (int axis = 0; axis < 3; ++axis)
        pose.T_world_sensor.translation()[axis] +=
            options.position_sigma * counter_gaussian(key, axis);
    if (options.angle_sigma > 0) {
      // Noise on roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll), as relief::Pose has it.
      const Eigen::Matrix3d& R = T.linear();
      const double roll =
          std::atan2(R(2, 1), R(2, 2)) + options.angle_sigma * counter_gaussian(key, 3);
      const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0)) +
                           options.angle_sigma * counter_gaussian(key, 4);
      const double noisy_yaw =
          std::atan2(R(1, 0), R(0, 0)) + options.angle_sigma * counter_gaussian(key, 5);
      pose.T_world_sensor.linear() = (Eigen::AngleAxisd(noisy_yaw, Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    }
    if (k == options.glitch_frame) {
      // A jump of the localiser (a bad loop closure, a GNSS multipath fix): moved and turned
      // about the world's vertical through the sensor, while the covariance stays confident.
      pose.T_world_sensor.translation() += options.glitch_offset;
      pose.T_world_sensor.linear() =
          Eigen::AngleAxisd(options.glitch_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
          pose.T_world_sensor.linear();
    }
    trajectory.poses.push_back(pose);
  }
  return trajectory;
}

}  // namespace relief::sim
