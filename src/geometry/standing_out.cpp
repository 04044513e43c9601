// Positive obstacles must stand out from the ground around them in the map itself, not only
// from the ground model, and by more than the heights' own uncertainty:
//  - where a tile's plane is fitted to a few noisy cells (one frame's pose error on the nearest
//    ring) and carried into its neighbours, the model can sink below flat ground, and flat
//    ground turns "above": such a cluster is no higher than the known cells around it;
//  - far away, each lidar ring is one frame's measurement, and 0.2° of pose noise moves it by
//    3.5 cm at 10 m (eq. 4's rotation term): rings a few σ apart are noise, not a step.
// So the top of the cluster must exceed the median of the known ground cells beside it by
// above_threshold, and by `gate` σ of the two heights (their variances from the map).
// "Beside" is the ring two cells out, not the cells touching the cluster: an obstacle's edge runs
// through those, and they hold its side and ground together (a box 0.12 m tall ringed by edge
// cells 0.07-0.10 m up did not stand 0.1 m above them, and was dropped). Nor does a cell on a step
// count (ground_on_step, kernels/ground_seed.cl): a face seen from the front fills more than one
// row of cells between the road's height and the top, and from 0.5 m up its outer row was most of
// the ring around a box whose sides lay in its shadow.
#include <algorithm>
#include <cmath>

#include "ground/ground_seed.hpp"
#include "pipeline/stages.hpp"

namespace relief {

void keep_standing_out(const FrameLayers& frame, double above_threshold, double step_rise, double gate,
                       std::vector<std::int32_t>& label,
                       const std::vector<std::int32_t>& roots, std::vector<PositiveObstacle>& positives) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  std::vector<PositiveObstacle> kept;
  std::vector<int> border;
  if (positives.size() != roots.size()) return;  // one box per cluster, in the order of roots
  // Each cluster's members, gathered once; a label is the cell index of its cluster's root.
  std::vector<std::pair<std::int32_t, std::int32_t>> order;  // (root, k), sorted by root
  for (std::size_t k = 0; k < roots.size(); ++k) order.emplace_back(roots[k], std::int32_t(k));
  std::sort(order.begin(), order.end());
  const auto slot_of = [&](std::int32_t root) {
    const auto it = std::lower_bound(order.begin(), order.end(), std::pair{root, std::int32_t(-1)});
    return it != order.end() && it->first == root ? it->second : -1;
  };
  std::vector<std::vector<int>> members(roots.size());
  for (int i = 0; i < n * n; ++i)
    if (label[i] >= 0) {
      const std::int32_t k = slot_of(label[i]);
      if (k >= 0) members[std::size_t(k)].push_back(i);
    }
  std::vector<bool> drop(roots.size(), false);
  // The cells within `reach` of cluster k's members, each once (visit order: members, then dy, dx).
  // Scratch kept across frames (one per thread): a fresh n x n layer per frame grew the
  // sanitizer build's memory past the soak test's bound.
  thread_local std::vector<std::int32_t> near;
  near.assign(positives.empty() ? 0 : std::size_t(n) * n, -1);
  const auto around = [&](std::size_t k, int reach, auto&& visit) {
    for (const int i : members[k]) {
      const int ix = i % n, iy = i / n;
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx)
          if (grid.contains(ix + dx, iy + dy)) visit(grid.index(ix + dx, iy + dy));
    }
  };
  for (std::size_t k = 0; k < roots.size(); ++k) {
    border.clear();
    int top = -1;
    for (const int i : members[k])
      if (top < 0 || frame.height[i] > frame.height[top]) top = i;
    around(k, 1, [&](int j) { near[j] = std::int32_t(k); });
    around(k, 2, [&](int j) {
      if (near[j] == std::int32_t(k) || frame.cls[j] == CellClass::above || frame.cls[j] == CellClass::unknown) return;
      near[j] = std::int32_t(k);  // counted once
      // A cell on a step is an edge or a face (the ground segmentation's candidates leave it out
      // too), not the ground beside.
      if (ground_seed::ground_on_step(frame.height.data(), frame.variance.data(), n, j % n, j / n, step_rise, gate))
        return;
      border.push_back(j);
    });
    // A cluster with no known ground beside it (all shadow) cannot be judged and is kept.
    if (!border.empty()) {
      auto mid = border.begin() + std::ptrdiff_t(border.size() / 2);
      std::nth_element(border.begin(), mid, border.end(),
                       [&](int a, int b) { return frame.height[a] < frame.height[b] || (frame.height[a] == frame.height[b] && a < b); });
      const double relief = double(frame.height[top]) - double(frame.height[*mid]);
      const double sigma = std::sqrt(double(frame.variance[top]) + double(frame.variance[*mid]));
      if (!(relief >= above_threshold && relief >= gate * sigma)) {
        drop[k] = true;
        continue;
      }
    }
    kept.push_back(positives[k]);
  }
  if (kept.size() == positives.size()) return;
  for (std::int32_t& l : label)
    if (l >= 0) {
      const std::int32_t k = slot_of(l);
      if (k >= 0 && drop[std::size_t(k)]) l = -1;
    }
  positives = std::move(kept);
}

void keep_deeper_than_noise(const FrameLayers& frame, double gate, const NegativeConfig& config,
                            std::vector<NegativeObstacle>& negatives, std::vector<Trench>& trenches,
                            HoleCells& cells) {
  const Grid& grid = frame.grid;
  // The largest height variance of the known cells around a point: what pose noise does to
  // heights there (eq. 4's rotation term grows with range).
  const auto variance_near = [&](const Eigen::Vector2d& xy) {
    const Eigen::Vector2i c = grid.cell_of(xy);
    double v = -1;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (grid.contains(c.x() + dx, c.y() + dy)) {
          const float cell = frame.variance[grid.index(c.x() + dx, c.y() + dy)];
          if (cell == cell) v = std::max(v, double(cell));
        }
    return v;
  };
  const auto within_noise = [&](const HoleEdge& edge, double depth) {
    const double v = variance_near(edge.center);
    return v >= 0 && depth < gate * std::sqrt(2 * v);
  };
  const auto proven_by_rays = [&](const std::vector<int>& members) {
    int proven = 0;
    for (const int i : members) proven += frame.rays_prove_hole(i, config.hole_depth);
    return proven >= config.min_cells;
  };
  // Erases the records (and their cells) that `drop(record, cells)` picks, keeping the order.
  const auto keep = [](auto& records, std::vector<std::vector<int>>& members, auto drop) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < records.size(); ++k) {
      if (drop(records[k], members[k])) continue;
      if (kept != k) {  // a vector moved onto itself is left empty
        records[kept] = std::move(records[k]);
        members[kept] = std::move(members[k]);
      }
      ++kept;
    }
    records.resize(kept);
    members.resize(kept);
  };
  // Only a depth measured from heights (a floor seen), and only where the rays do not prove the
  // hole on their own: each proof already holds wherever the pose's noise may have put its ray
  // (it carries that allowance, kernels/ray_walk.cl). Testing every depth against the heights'
  // noise dropped 9 of 20 trenches under 2 cm / 0.2° of pose noise; testing the floors of holes
  // that rays prove dropped 3 of 20 narrow ones, whose "floor" is the far wall's top a ray reaches
  // first (`relief eval --types trenches-pose-noise --scenes 20`, docs/evaluation.md).
  keep(negatives, cells.negatives, [&](const NegativeObstacle& n, const std::vector<int>& members) {
    return !n.depth_is_lower_bound && within_noise(n.edge, n.depth) && !proven_by_rays(members);
  });
  keep(trenches, cells.trenches, [&](const Trench& t, const std::vector<int>& members) {
    return t.depth && within_noise(t.edge, *t.depth) && !proven_by_rays(members);
  });
}

}  // namespace relief
