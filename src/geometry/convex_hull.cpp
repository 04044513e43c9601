#include "geometry/convex_hull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/side_model.hpp"

namespace relief {

namespace {
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
}  // namespace

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  if (points.size() < 2) return points;
  // Work relative to the lowest (then leftmost) point, where the hull starts, so that huge world
  // coordinates keep their precision.
  const auto pivot_it = std::min_element(points.begin(), points.end(), [](const auto& a, const auto& b) {
    return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x());
  });
  const Eigen::Vector2d pivot = *pivot_it;
  for (auto& p : points) p -= pivot;
  // Andrew's monotone chain: Graham's scan over the points sorted by x, then y. A lexicographic
  // order is a strict weak order whatever the rounding; the polar angle about the pivot is not: a
  // row of cell centres is collinear only up to rounding, the angle comparison turned
  // intransitive on it, and the scan kept interior points (and any two sorts could disagree).
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  std::vector<Eigen::Vector2d> hull;
  const auto turn_left = [&](const Eigen::Vector2d& p) {
    return cross(hull[hull.size() - 2], hull.back(), p) > 0;
  };
  for (const auto& p : points) {  // lower chain, left to right
    while (hull.size() >= 2 && !turn_left(p)) hull.pop_back();
    hull.push_back(p);
  }
  const std::size_t lower = hull.size();
  for (std::size_t i = points.size() - 1; i-- > 1;) {  // upper chain, right to left
    while (hull.size() > lower && !turn_left(points[i])) hull.pop_back();
    hull.push_back(points[i]);
  }
  while (hull.size() > lower && !turn_left(points.front())) hull.pop_back();
  // Counter-clockwise from the pivot; collinear input has kept its two ends.
  std::rotate(hull.begin(), std::find(hull.begin(), hull.end(), Eigen::Vector2d::Zero().eval()), hull.end());
  for (auto& p : hull) p += pivot;
  return hull;
}

Rectangle min_area_rectangle(const std::vector<Eigen::Vector2d>& hull) {
  Rectangle best;
  const int h = int(hull.size());
  if (h == 0) return best;
  if (h == 1) {
    best.center = hull[0];
    best.corners.fill(hull[0]);
    return best;
  }
  const Eigen::Vector2d ref = hull[0];  // local origin for precision
  std::vector<Eigen::Vector2d> p(hull.size());
  for (int i = 0; i < h; ++i) p[i] = hull[i] - ref;
  double best_area = std::numeric_limits<double>::infinity();
  int j = 1, k = 1, m = 1;  // farthest along the edge, farthest from it, farthest back
  for (int i = 0; i < h; ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d edge = p[(i + 1) % h] - a;
    const double len = edge.norm();
    if (len == 0) continue;
    const Eigen::Vector2d e = edge / len, n(-e.y(), e.x());  // n points into the hull
    const auto proj = [&](int q) { return (p[q % h] - a).dot(e); };  // eq. 6: projection on l1
    const auto dist = [&](int q) { return (p[q % h] - a).dot(n); };
    if (i == 0) j = 1;
    for (int guard = 0; guard < h && proj(j + 1) > proj(j); ++guard) j = (j + 1) % h;
    if (i == 0) k = j;
    for (int guard = 0; guard < h && dist(k + 1) > dist(k); ++guard) k = (k + 1) % h;
    if (i == 0) m = k;
    for (int guard = 0; guard < h && proj(m + 1) < proj(m); ++guard) m = (m + 1) % h;
    const double lo = std::min(0.0, proj(m)), hi = std::max(len, proj(j)), wide = std::max(0.0, dist(k));
    const double area = (hi - lo) * wide;
    if (!std::isfinite(best_area) || area < best_area - 1e-12 * (1 + best_area)) {
      best_area = area;
      // p and q are the feet of the extreme points on l1, m the foot of the farthest one;
      // the centre is the mean of the four corners (eq. 8).
      const Eigen::Vector2d pf = a + lo * e, qf = a + hi * e, up = wide * n;
      best.corners = {pf + ref, qf + ref, qf + up + ref, pf + up + ref};
      best.center = (pf + qf + (pf + up) + (qf + up)) / 4.0 + ref;
      const bool across = wide > hi - lo;
      side::box_axis(e.x(), e.y(), across, &best.axis.x(), &best.axis.y());
      best.length = across ? wide : hi - lo;
      best.width = across ? hi - lo : wide;
      best.yaw = std::atan2(best.axis.y(), best.axis.x());
    }
  }
  return best;
}

}  // namespace relief
