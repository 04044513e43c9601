#include "cluster/clustering.hpp"

#include <cmath>
#include <numeric>

namespace relief {

std::int32_t find_root(std::vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

void link_cells(std::vector<std::int32_t>& parent, std::int32_t i, std::int32_t j) {
  const std::int32_t a = find_root(parent, i), b = find_root(parent, j);
  if (a < b) parent[b] = a;
  else if (b < a) parent[a] = b;
}

std::vector<std::int32_t> label_components(std::vector<std::int32_t>& parent, const std::vector<std::uint8_t>& member,
                                           int min_cells, std::vector<std::int32_t>& label) {
  const std::size_t cells = member.size();
  std::vector<std::int32_t> root(cells, -1), size(cells, 0);
  for (std::size_t i = 0; i < cells; ++i)
    if (member[i]) ++size[root[i] = find_root(parent, std::int32_t(i))];
  label.resize(cells);
  std::vector<std::int32_t> kept;
  for (std::size_t i = 0; i < cells; ++i) {
    label[i] = member[i] && size[root[i]] >= min_cells ? root[i] : -1;
    if (label[i] == std::int32_t(i)) kept.push_back(std::int32_t(i));
  }
  return kept;
}

std::vector<Eigen::Vector2i> neighbour_offsets(const Grid& grid, double radius, bool half) {
  const double r_cells = radius / grid.resolution + 1e-9;
  const int reach = int(std::floor(r_cells));
  std::vector<Eigen::Vector2i> offsets;
  for (int dy = half ? 0 : -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx)
      if ((dx || dy) && (!half || dy > 0 || dx > 0) && dx * dx + dy * dy <= r_cells * r_cells)
        offsets.emplace_back(dx, dy);
  return offsets;
}

std::vector<std::int32_t> cluster_cells(const Grid& grid, const std::vector<std::uint8_t>& member,
                                        double radius, int min_cells, std::vector<std::int32_t>& label) {
  const int n = grid.size;
  const std::size_t cells = std::size_t(n) * n;
  // Half of the offsets: the other half is seen from the other cell.
  const std::vector<Eigen::Vector2i> offsets = neighbour_offsets(grid, radius, true);

  // Union-find whose root is always the smallest index: the canonical label.
  std::vector<std::int32_t>& parent = label;
  parent.resize(cells);
  std::iota(parent.begin(), parent.end(), 0);
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const int i = grid.index(ix, iy);
      if (!member[i]) continue;
      for (const Eigen::Vector2i& o : offsets) {
        const int jx = ix + o.x(), jy = iy + o.y();
        if (grid.contains(jx, jy) && member[grid.index(jx, jy)]) link_cells(parent, i, grid.index(jx, jy));
      }
    }
  return label_components(parent, member, min_cells, label);
}

}  // namespace relief
