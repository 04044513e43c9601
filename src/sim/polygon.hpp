#pragma once
// Small 2-D polygon tools for building scenes and their ground truth. A convex outline is a
// vertex list in counter-clockwise order, without repeating the first vertex.
#include <Eigen/Core>
#include <vector>

namespace relief::sim {

using Polygon = std::vector<Eigen::Vector2d>;

inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signed_area(const Polygon& polygon);
bool is_convex_ccw(const Polygon& polygon);

// The part of a convex polygon on the left of (or on) the directed line a->b: one step of
// Sutherland-Hodgman. Empty when fewer than three vertices remain.
Polygon clip_left(const Polygon& polygon, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

// True when p lies inside or on a convex CCW polygon.
bool contains_convex(const Polygon& polygon, const Eigen::Vector2d& p);

// True when the interiors of two convex polygons overlap (separating-axis test).
bool convex_overlap(const Polygon& a, const Polygon& b);

// Convex hull (Andrew's monotone chain), CCW, collinear points dropped.
Polygon convex_hull(std::vector<Eigen::Vector2d> points);

struct Rectangle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 0;  // along yaw
  double width = 0;   // across
  double yaw = 0;
};

// The smallest-area rectangle around the points, by trying every hull edge as a side.
Rectangle min_area_rectangle(const std::vector<Eigen::Vector2d>& points);

// A rectangle in relief's box convention: length >= width, yaw in [-pi/2, pi/2).
Rectangle normalized(Rectangle rectangle);

// The corners of a rectangle, counter-clockwise, starting at the (-length/2, -width/2) corner.
Polygon corners(const Rectangle& rectangle);

}  // namespace relief::sim
