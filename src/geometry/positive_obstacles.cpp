#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "geometry/convex_hull.hpp"
#include "geometry/side_model.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

// The variance along the unit m of cell i's points about `mean` (their mean along m, from the
// cell centre), from the fused second moments; NaN without the moment layers.
double spread_along(const FrameLayers& frame, int i, const Eigen::Vector2d& m, double mean) {
  if (frame.moment_xx.size() != frame.offset_x.size()) return std::numeric_limits<double>::quiet_NaN();
  return (m.x() * m.x()) * frame.moment_xx[i] + 2 * (m.x() * m.y()) * frame.moment_xy[i] +
         (m.y() * m.y()) * frame.moment_yy[i] - mean * mean;
}

}  // namespace

Eigen::Vector2d FrameLayers::surface_end(int index, const Eigen::Vector2d& u) const {
  const double half = 0.5 * grid.resolution;
  const Eigen::Vector2d centre = grid.center(index);
  const double o = Eigen::Vector2d(offset_x[index], offset_y[index]).dot(u);
  if (!std::isfinite(o)) return centre + half * u;
  // The cover and the noise spread from the points' mean and variance along u, as for a box side:
  // a rim's last ground cell may hold only the noise tail spilled past the rim.
  // Without the moments, the covered part's closed form (a uniform cover reaches twice its
  // centroid's offset past the far side).
  const double spread = spread_along(*this, index, u, o);
  if (!std::isfinite(spread)) return centre + std::clamp(2.0 * o + half, -half, half) * u;
  // A boundary that faces the sensor is the top of a face the lidar saw from the front: a hole's
  // far wall, whose top the rays into the hole hit ring after ring while the ground beyond it is
  // crossed at a grazing angle. Its cell holds that wall's top spread along the beams, which the
  // face model places (as a box's side towards the sensor).
  const bool face = (sensor().head<2>() - centre).dot(u) > 0;
  return centre + side::side_offset(o, spread, u.x(), u.y(), grid.resolution, face) * u;
}

PositiveObstacle fit_box(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root,
                         const std::vector<int>& members, std::optional<double> yaw) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const double res = grid.resolution;
  const auto in = [&](int jx, int jy) { return grid.contains(jx, jy) && label[grid.index(jx, jy)] == root; };
  // Pass 1: the orientation, from the hull of the surface centroids of the cells (monotone
  // chain and rotating calipers, eqs. 6-8).
  std::vector<Eigen::Vector2d> centroids;
  double top = -1e300, ground_sum = 0;
  for (int i : members) {
    const Eigen::Vector2d o(frame.offset_x[i], frame.offset_y[i]);
    centroids.push_back(grid.center(i) + (o.allFinite() ? o : Eigen::Vector2d::Zero()));
    top = std::max(top, double(frame.height[i]) - frame.ground[i]);
    ground_sum += frame.ground[i];
  }
  // Pass 2: each side of that rectangle placed where the cells it cuts say their surface ends
  // (sub-cell), the median over the open cells along the side. Along the rectangle's axis as it
  // is (side::box_axis), which the OpenCL box stage reads as it is too: no trigonometry between
  // the passes.
  const Eigen::Vector2d e =
      yaw ? Eigen::Vector2d(std::cos(*yaw), std::sin(*yaw)) : min_area_rectangle(convex_hull(centroids)).axis;
  const Eigen::Vector2d nrm(-e.y(), e.x());
  const Eigen::Vector2d sides[4] = {e, -e, nrm, -nrm};
  const Eigen::Vector2d sensor = frame.sensor().head<2>();
  double position[4];
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d& m = sides[side];
    const double band = res * (std::abs(m.x()) + std::abs(m.y()));
    double outermost = -1e300;
    for (int i : members) outermost = std::max(outermost, grid.center(i).dot(m));
    std::vector<double> estimates;
    for (std::size_t c = 0; c < members.size(); ++c) {
      const int i = members[c];
      const Eigen::Vector2d centre = grid.center(i);
      if (centre.dot(m) < outermost - band) continue;
      const int ix = i % n, iy = i / n;
      const bool open = (m.x() > 0.3 && !in(ix + 1, iy)) || (m.x() < -0.3 && !in(ix - 1, iy)) ||
                        (m.y() > 0.3 && !in(ix, iy + 1)) || (m.y() < -0.3 && !in(ix, iy - 1));
      if (!open) continue;
      const double target = (centroids[c] - centre).dot(m);
      // A side facing the sensor whose cell stands within the top band of the obstacle's top
      // holds a vertical face's top (SideModel); a flank rising from the ground (a rock's) stands
      // lower at its outer cells.
      const double below_top = top - (double(frame.height[i]) - frame.ground[i]);
      const bool face = (sensor - centre).dot(m) > 0 && below_top <= frame.face_band;
      const double spread = spread_along(frame, i, m, target);
      estimates.push_back(centre.dot(m) + side::side_offset(target, spread, m.x(), m.y(), res, face));
    }
    if (estimates.empty()) {
      position[side] = outermost + 0.5 * band;
      continue;
    }
    std::nth_element(estimates.begin(), estimates.begin() + estimates.size() / 2, estimates.end());
    position[side] = estimates[estimates.size() / 2];
  }
  // position[] are offsets along e, -e, n, -n from the world origin.
  const double along_hi = position[0], along_lo = -position[1], across_hi = position[2], across_lo = -position[3];
  Rectangle rect;
  rect.center = e * 0.5 * (along_hi + along_lo) + nrm * 0.5 * (across_hi + across_lo);
  rect.corners = {e * along_lo + nrm * across_lo, e * along_hi + nrm * across_lo, e * along_hi + nrm * across_hi,
                  e * along_lo + nrm * across_hi};
  rect.length = std::max(0.0, along_hi - along_lo);
  rect.width = std::max(0.0, across_hi - across_lo);
  const bool across = rect.width > rect.length;
  if (across) {
    std::swap(rect.length, rect.width);
    std::rotate(rect.corners.begin(), rect.corners.begin() + 1, rect.corners.end());
  }
  side::box_axis(e.x(), e.y(), across, &rect.axis.x(), &rect.axis.y());
  rect.yaw = std::atan2(rect.axis.y(), rect.axis.x());
  PositiveObstacle box;
  box.length = rect.length;
  box.width = rect.width;
  box.yaw = rect.yaw;
  box.footprint = rect.corners;
  box.height = top;  // the highest point over the local ground (paper: bounding box generation)
  box.ground_height = ground_sum / double(members.size());
  box.center = {rect.center.x(), rect.center.y(), box.ground_height + 0.5 * top};
  box.cells = int(members.size());
  return box;
}

std::vector<PositiveObstacle> fit_positive_obstacles(const FrameLayers& frame,
                                                     const std::vector<std::int32_t>& label,
                                                     const std::vector<std::int32_t>& roots) {
  const int n = frame.grid.size;
  std::unordered_map<std::int32_t, std::size_t> slot;
  for (std::size_t k = 0; k < roots.size(); ++k) slot[roots[k]] = k;
  std::vector<std::vector<int>> members(roots.size());
  for (int i = 0; i < n * n; ++i)
    if (label[i] >= 0) members[slot[label[i]]].push_back(i);

  std::vector<PositiveObstacle> out(roots.size());
#pragma omp parallel for schedule(dynamic)
  for (std::size_t k = 0; k < roots.size(); ++k) out[k] = fit_box(frame, label, roots[k], members[k]);
  return out;
}

}  // namespace relief
