#pragma once
// Whether a point lies in a box's footprint, from its centre, yaw, length and width: the test the
// non-convex split and the merge of covered boxes share.
#include <cmath>

#include <Eigen/Core>

#include "relief/obstacles.hpp"

namespace relief {

// `slack` (m) widens the footprint on every side.
inline bool covers(const PositiveObstacle& box, const Eigen::Vector2d& point, double slack = 0) {
  const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw)), across(-along.y(), along.x());
  const Eigen::Vector2d d = point - box.center.head<2>();
  return std::abs(d.dot(along)) <= 0.5 * box.length + slack && std::abs(d.dot(across)) <= 0.5 * box.width + slack;
}

}  // namespace relief
