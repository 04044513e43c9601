#include "geometry/convex_hull.hpp"

#include <cmath>

#include "geometry/hull.hpp"
#include "geometry/side_model.hpp"

namespace relief {

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  // (x, y) interleaved for kernels/hull.cl, with room for the chain's stack (twice the input).
  thread_local std::vector<double> pts, hull;
  const int n = int(points.size());
  pts.resize(2 * std::size_t(n));
  hull.resize(4 * std::size_t(n));
  for (int k = 0; k < n; ++k) pts[2 * k] = points[k].x(), pts[2 * k + 1] = points[k].y();
  const int h = hull::convex_hull_of(pts.data(), n, hull.data());
  points.resize(std::size_t(h));
  for (int k = 0; k < h; ++k) points[k] = {hull[2 * k], hull[2 * k + 1]};
  return points;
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
  thread_local std::vector<double> p;
  p.resize(2 * std::size_t(h));
  for (int k = 0; k < h; ++k) p[2 * k] = hull[k].x(), p[2 * k + 1] = hull[k].y();
  const hull::CaliperEdge edge = hull::min_area_edge(p.data(), h);
  if (!edge.found) return best;
  // The feet on the edge's line of the points farthest back and farthest along it, and the
  // rectangle's side through the point farthest from it; the centre is the mean of the four
  // corners (eq. 8). Relative to the hull's first point, for precision.
  const Eigen::Vector2d ref = hull[0], a(edge.ax, edge.ay), e(edge.ex, edge.ey), n(-e.y(), e.x());
  const Eigen::Vector2d pf = a + edge.lo * e, qf = a + edge.hi * e, up = edge.wide * n;
  best.corners = {pf + ref, qf + ref, qf + up + ref, pf + up + ref};
  best.center = (pf + qf + (pf + up) + (qf + up)) / 4.0 + ref;
  const bool across = edge.wide > edge.hi - edge.lo;
  side::box_axis(e.x(), e.y(), across, &best.axis.x(), &best.axis.y());
  best.length = across ? edge.wide : edge.hi - edge.lo;
  best.width = across ? edge.hi - edge.lo : edge.wide;
  best.yaw = std::atan2(best.axis.y(), best.axis.x());
  return best;
}

}  // namespace relief
