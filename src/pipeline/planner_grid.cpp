// The planner grid: what relief reported, per cell, in nav_msgs/OccupancyGrid's values.
#include <algorithm>
#include <cmath>

#include "pipeline/stages.hpp"

namespace relief {

namespace {
constexpr std::int8_t kFree = 0, kLethal = 100;
constexpr std::int8_t kNothing = -128;  // no obstacle or hole over the cell (below every value)

// Whether p lies inside the convex polygon `corners` (counter-clockwise, as box footprints are).
bool inside(const std::array<Eigen::Vector2d, 4>& corners, const Eigen::Vector2d& p) {
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % corners.size()];
    const Eigen::Vector2d edge = b - a, to_p = p - a;
    if (edge.x() * to_p.y() - edge.y() * to_p.x() < 0) return false;
  }
  return true;
}
}  // namespace

void planner_grid(const FrameLayers& frame, const FrameResult& result, const HoleCells& holes,
                  const GridConfig& config, std::vector<std::int8_t>& cost) {
  const Grid& grid = frame.grid;
  const int cells = grid.size * grid.size;
  cost.assign(std::size_t(cells), kNothing);
  const auto cost_of = [&](const Crossing& crossing) {
    return crossing.crossable ? std::int8_t(config.crossable_cost) : kLethal;
  };
  const auto cover = [&](int index, std::int8_t value) { cost[index] = std::max(cost[index], value); };

  for (const PositiveObstacle& box : result.positives) {
    Eigen::Vector2d lo = box.footprint[0], hi = box.footprint[0];
    for (const Eigen::Vector2d& c : box.footprint) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    const Eigen::Vector2i first = grid.cell_of(lo).cwiseMax(0), last = grid.cell_of(hi).cwiseMin(grid.size - 1);
    for (int iy = first.y(); iy <= last.y(); ++iy)
      for (int ix = first.x(); ix <= last.x(); ++ix)
        if (inside(box.footprint, grid.center(ix, iy))) cover(grid.index(ix, iy), cost_of(box.crossing));
  }
  for (std::size_t k = 0; k < result.negatives.size() && k < holes.negatives.size(); ++k)
    for (int index : holes.negatives[k]) cover(index, cost_of(result.negatives[k].crossing));
  for (std::size_t k = 0; k < result.trenches.size() && k < holes.trenches.size(); ++k)
    for (int index : holes.trenches[k]) cover(index, cost_of(result.trenches[k].crossing));

  // The rest: unknown or free. Written as a select on every cell, which the compiler vectorises.
  const std::int8_t unknown_cost = std::int8_t(config.unknown_cost);
  std::int8_t* out = cost.data();
  const CellClass* cls = frame.cls.data();
  for (int i = 0; i < cells; ++i) {
    const std::int8_t rest = cls[i] == CellClass::unknown ? unknown_cost : kFree;
    out[i] = out[i] == kNothing ? rest : out[i];
  }
}

}  // namespace relief
