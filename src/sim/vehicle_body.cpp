// Plausible ego bodies for LidarModel::body. The car is a generic mid-size passenger car (about
// 5.0 x 1.8 x 1.5 m, hood and boot near 1.0 m) with the lidar on a roof rack 0.2 m above the
// roof, as on KITTI's car (sensor 1.73 m up); the robot is a small wheeled platform with a mast
// or arm ahead of the sensor, at the place where users of such robots find their own points.
#include <algorithm>
#include <cmath>
#include <string>

#include "relief/error.hpp"
#include "relief/sim/lidar.hpp"

namespace relief::sim {

std::vector<Eigen::AlignedBox3d> vehicle_body(double sensor_height) {
  if (!std::isfinite(sensor_height) || sensor_height <= 0)
    throw Error("vehicle_body: sensor_height must be positive and finite, got " +
                std::to_string(sensor_height));
  const double ground = -sensor_height;  // sensor frame
  std::vector<Eigen::AlignedBox3d> body;
  if (sensor_height >= 1.2) {
    const double roof = sensor_height - 0.2;            // above the ground
    const double belt = std::min(1.0, 0.65 * roof);     // hood and boot
    body.emplace_back(Eigen::Vector3d(-2.8, -0.9, ground),
                      Eigen::Vector3d(2.2, 0.9, ground + belt));
    body.emplace_back(Eigen::Vector3d(-1.6, -0.8, ground + belt),
                      Eigen::Vector3d(0.6, 0.8, ground + roof));
    return body;
  }
  const double deck = std::min(0.4, sensor_height - 0.3);  // top of the chassis
  if (deck > 0)
    body.emplace_back(Eigen::Vector3d(-0.45, -0.3, ground),
                      Eigen::Vector3d(0.45, 0.3, ground + deck));
  body.emplace_back(Eigen::Vector3d(1.2, -0.1, ground + 0.8),
                    Eigen::Vector3d(1.5, 0.1, ground + 1.1));
  return body;
}

std::vector<double> body_filter_box(const std::vector<Eigen::AlignedBox3d>& body, double margin) {
  if (body.empty()) return {};
  Eigen::AlignedBox3d all;
  for (const auto& b : body) all.extend(b);
  const Eigen::Vector3d lo = all.min().array() - margin, hi = all.max().array() + margin;
  return {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
}

}  // namespace relief::sim
