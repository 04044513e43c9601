// A box that lies inside another obstacle's box and no higher than it by an obstacle's threshold
// is a piece of it: the trailing face of a crossing car, seen at a grazing angle, is hit once per
// lidar column (0.3 m apart along it at 8 m), the road under its raised body shows between the
// hits, and the pieces cluster apart inside the car's box. Reported alone they are obstacles that
// are not there, and a planner keeps off them already; their cells join the box that covers them.
#include <algorithm>
#include <numeric>

#include "geometry/box_cover.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

// A corner on the covering box's side is inside it, to a micrometre.
constexpr double kSlack = 1e-6;

bool inside(const PositiveObstacle& inner, const PositiveObstacle& outer, double above_threshold) {
  const double top = inner.ground_height + inner.height, outer_top = outer.ground_height + outer.height;
  if (top > outer_top + above_threshold) return false;  // a pole on a kerb stands out of it
  return std::all_of(inner.footprint.begin(), inner.footprint.end(),
                     [&](const Eigen::Vector2d& corner) { return covers(outer, corner, kSlack); });
}

}  // namespace

void merge_covered_boxes(double above_threshold, std::vector<std::int32_t>& label, std::vector<std::int32_t>& roots,
                         std::vector<PositiveObstacle>& positives) {
  if (positives.size() != roots.size() || positives.size() < 2) return;
  // Largest first, so that a piece joins the largest box that covers it (ties by root).
  std::vector<std::size_t> order(positives.size());
  std::iota(order.begin(), order.end(), 0);
  const auto area = [&](std::size_t k) { return positives[k].length * positives[k].width; };
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return area(a) > area(b) || (area(a) == area(b) && roots[a] < roots[b]); });
  std::vector<std::int32_t> into(positives.size(), -1);  // the root that covers box k
  for (std::size_t n = 1; n < order.size(); ++n)
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t inner = order[n], outer = order[m];
      if (into[outer] >= 0 || !inside(positives[inner], positives[outer], above_threshold)) continue;
      into[inner] = roots[outer];
      break;
    }
  if (std::none_of(into.begin(), into.end(), [](std::int32_t r) { return r >= 0; })) return;
  std::vector<std::pair<std::int32_t, std::int32_t>> moved;  // (piece's root, covering root), sorted
  for (std::size_t k = 0; k < roots.size(); ++k)
    if (into[k] >= 0) moved.emplace_back(roots[k], into[k]);
  std::sort(moved.begin(), moved.end());
  for (std::int32_t& l : label) {
    if (l < 0) continue;
    const auto it = std::lower_bound(moved.begin(), moved.end(), std::pair{l, std::int32_t(-1)});
    if (it != moved.end() && it->first == l) l = it->second;
  }
  std::size_t kept = 0;
  for (std::size_t k = 0; k < roots.size(); ++k)
    if (into[k] < 0) {
      roots[kept] = roots[k];
      positives[kept++] = positives[k];
    }
  roots.resize(kept);
  positives.resize(kept);
}

}  // namespace relief
