#pragma once
#include <array>
#include <vector>

#include <Eigen/Core>

namespace relief {

// Convex hull (paper section 3.4, step 1) by Andrew's monotone chain, a Graham scan in x order;
// counter-clockwise from the lowest (then leftmost) point, without collinear points. Handles
// empty input, one point, duplicates and collinear sets (returns the two ends).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);

struct Rectangle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 0, width = 0;  // length >= width
  double yaw = 0;                // of the length axis, in [-pi/2, pi/2): atan2 of `axis`
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();  // unit, along the length (side::box_axis)
  std::array<Eigen::Vector2d, 4> corners{};  // counter-clockwise
};

// Minimum-area enclosing rectangle of a convex polygon (counter-clockwise, as convex_hull returns)
// by rotating calipers in linear time (paper eqs. 6-8).
Rectangle min_area_rectangle(const std::vector<Eigen::Vector2d>& hull);

}  // namespace relief
