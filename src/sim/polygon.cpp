#include "sim/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace relief::sim {

double signed_area(const Polygon& polygon) {
  double twice = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i)
    twice += cross2(polygon[i], polygon[(i + 1) % polygon.size()]);
  return 0.5 * twice;
}

bool is_convex_ccw(const Polygon& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const Eigen::Vector2d& c = polygon[(i + 2) % n];
    if (cross2(b - a, c - b) <= 0) return false;
  }
  return true;
}

Polygon clip_left(const Polygon& polygon, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  Polygon out;
  const Eigen::Vector2d direction = b - a;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& current = polygon[i];
    const Eigen::Vector2d& next = polygon[(i + 1) % n];
    const double side_current = cross2(direction, current - a);
    const double side_next = cross2(direction, next - a);
    if (side_current >= 0) out.push_back(current);
    if ((side_current >= 0) != (side_next >= 0)) {
      const double t = side_current / (side_current - side_next);
      out.push_back(current + t * (next - current));
    }
  }
  if (out.size() < 3) out.clear();
  return out;
}

bool contains_convex(const Polygon& polygon, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    if (cross2(b - a, p - a) < 0) return false;
  }
  return !polygon.empty();
}

namespace {

// True when some edge normal of `a` separates the two polygons (touching counts as separated).
bool has_separating_edge(const Polygon& a, const Polygon& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector2d edge = a[(i + 1) % a.size()] - a[i];
    const Eigen::Vector2d axis(edge.y(), -edge.x());
    double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
    double b_min = a_min, b_max = -a_min;
    for (const auto& p : a)
      a_min = std::min(a_min, axis.dot(p)), a_max = std::max(a_max, axis.dot(p));
    for (const auto& p : b)
      b_min = std::min(b_min, axis.dot(p)), b_max = std::max(b_max, axis.dot(p));
    if (a_max <= b_min || b_max <= a_min) return true;
  }
  return false;
}

}  // namespace

bool convex_overlap(const Polygon& a, const Polygon& b) {
  return !has_separating_edge(a, b) && !has_separating_edge(b, a);
}

Polygon convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const auto& p, const auto& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  Polygon hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross2(hull[k - 1] - hull[k - 2], points[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

Rectangle min_area_rectangle(const std::vector<Eigen::Vector2d>& points) {
  const Polygon hull = convex_hull(points);
  Rectangle best;
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (edge.norm() == 0) continue;
    const Eigen::Vector2d u = edge.normalized();
    const Eigen::Vector2d v(-u.y(), u.x());
    double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
    double v_min = u_min, v_max = -u_min;
    for (const auto& p : hull) {
      u_min = std::min(u_min, u.dot(p)), u_max = std::max(u_max, u.dot(p));
      v_min = std::min(v_min, v.dot(p)), v_max = std::max(v_max, v.dot(p));
    }
    const double area = (u_max - u_min) * (v_max - v_min);
    if (area < best_area) {
      best_area = area;
      best.center = u * (0.5 * (u_min + u_max)) + v * (0.5 * (v_min + v_max));
      best.length = u_max - u_min;
      best.width = v_max - v_min;
      best.yaw = std::atan2(u.y(), u.x());
    }
  }
  return best;
}

Rectangle normalized(Rectangle rectangle) {
  if (rectangle.length < rectangle.width) {
    std::swap(rectangle.length, rectangle.width);
    rectangle.yaw += std::numbers::pi / 2;
  }
  // Wrap into [-pi/2, pi/2): a rectangle is the same after a half turn.
  rectangle.yaw -=
      std::numbers::pi * std::floor((rectangle.yaw + std::numbers::pi / 2) / std::numbers::pi);
  if (rectangle.yaw >= std::numbers::pi / 2) rectangle.yaw -= std::numbers::pi;  // rounding
  return rectangle;
}

Polygon corners(const Rectangle& rectangle) {
  const Eigen::Vector2d u(std::cos(rectangle.yaw), std::sin(rectangle.yaw));
  const Eigen::Vector2d v(-u.y(), u.x());
  const Eigen::Vector2d half_u = 0.5 * rectangle.length * u, half_v = 0.5 * rectangle.width * v;
  return {rectangle.center - half_u - half_v, rectangle.center + half_u - half_v,
          rectangle.center + half_u + half_v, rectangle.center - half_u + half_v};
}

}  // namespace relief::sim
