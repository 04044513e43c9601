#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "geometry/convex_hull.hpp"
#include "pipeline/stages.hpp"

namespace relief {

Eigen::Vector2d FrameLayers::surface_end(int index, const Eigen::Vector2d& u) const {
  const double half = 0.5 * grid.resolution;
  const Eigen::Vector2d centre = grid.center(index);
  const double o = Eigen::Vector2d(offset_x[index], offset_y[index]).dot(u);
  const double reach = std::isfinite(o) ? std::clamp(2.0 * o + half, -half, half) : half;
  return centre + reach * u;
}

std::vector<PositiveObstacle> fit_positive_obstacles(const FrameLayers& frame,
                                                     const std::vector<std::int32_t>& label,
                                                     const std::vector<std::int32_t>& roots) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  std::unordered_map<std::int32_t, std::size_t> slot;
  for (std::size_t k = 0; k < roots.size(); ++k) slot[roots[k]] = k;
  std::vector<std::vector<int>> members(roots.size());
  for (int i = 0; i < n * n; ++i)
    if (label[i] >= 0) members[slot[label[i]]].push_back(i);

  std::vector<PositiveObstacle> out(roots.size());
#pragma omp parallel for schedule(dynamic)
  for (std::size_t k = 0; k < roots.size(); ++k) {
    const std::int32_t root = roots[k];
    const double half = 0.5 * grid.resolution;
    std::vector<Eigen::Vector2d> outline;
    double top = -1e300, ground_sum = 0;
    for (int i : members[k]) {
      const int ix = i % n, iy = i / n;
      const auto in = [&](int jx, int jy) { return grid.contains(jx, jy) && label[grid.index(jx, jy)] == root; };
      // The cell's extent, refined on each open side to where its surface ends (sub-cell), so
      // the hull hugs the obstacle instead of the cell lattice.
      const Eigen::Vector2d c = grid.center(i);
      double lo_x = c.x() - half, hi_x = c.x() + half, lo_y = c.y() - half, hi_y = c.y() + half;
      const bool open_lo_x = !in(ix - 1, iy), open_hi_x = !in(ix + 1, iy);
      const bool open_lo_y = !in(ix, iy - 1), open_hi_y = !in(ix, iy + 1);
      if (open_lo_x && !open_hi_x) lo_x = frame.surface_end(i, {-1, 0}).x();
      if (open_hi_x && !open_lo_x) hi_x = frame.surface_end(i, {1, 0}).x();
      if (open_lo_y && !open_hi_y) lo_y = frame.surface_end(i, {0, -1}).y();
      if (open_hi_y && !open_lo_y) hi_y = frame.surface_end(i, {0, 1}).y();
      // A corner open on both of its sides lies on a slanted edge: the surface there is cut
      // diagonally, so that corner is left out and the hull runs between its neighbours.
      const bool corner[4] = {open_lo_x && open_lo_y, open_hi_x && open_lo_y, open_hi_x && open_hi_y,
                              open_lo_x && open_hi_y};
      const Eigen::Vector2d corners[4] = {{lo_x, lo_y}, {hi_x, lo_y}, {hi_x, hi_y}, {lo_x, hi_y}};
      const bool one_cell_wide = (open_lo_x && open_hi_x) || (open_lo_y && open_hi_y);
      if (open_lo_x || open_hi_x || open_lo_y || open_hi_y)
        for (int k = 0; k < 4; ++k)
          if (!corner[k] || one_cell_wide) outline.push_back(corners[k]);
      top = std::max(top, double(frame.height[i]) - frame.ground[i]);
      ground_sum += frame.ground[i];
    }
    const Rectangle rect = min_area_rectangle(convex_hull(std::move(outline)));
    PositiveObstacle& box = out[k];
    box.length = rect.length;
    box.width = rect.width;
    box.yaw = rect.yaw;
    box.footprint = rect.corners;
    box.height = top;  // the highest point over the local ground (paper: bounding box generation)
    box.ground_height = ground_sum / double(members[k].size());
    box.center = {rect.center.x(), rect.center.y(), box.ground_height + 0.5 * top};
    box.cells = int(members[k].size());
  }
  return out;
}

}  // namespace relief
