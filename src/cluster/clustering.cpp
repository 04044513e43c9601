#include "cluster/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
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

namespace {

// The indices of the entries of `v` other than `none`, in increasing order; eight at a time where
// all are `none` (most of a grid is no member).
template <class T>
std::vector<std::int32_t> cells_other_than(const std::vector<T>& v, T none) {
  std::vector<std::int32_t> cells;
  T nones[8];
  std::fill(std::begin(nones), std::end(nones), none);
  std::size_t i = 0;
  for (; i + 8 <= v.size(); i += 8) {
    if (std::memcmp(v.data() + i, nones, sizeof(nones)) == 0) continue;
    for (std::size_t k = i; k < i + 8; ++k)
      if (v[k] != none) cells.push_back(std::int32_t(k));
  }
  for (; i < v.size(); ++i)
    if (v[i] != none) cells.push_back(std::int32_t(i));
  return cells;
}

}  // namespace

std::vector<std::int32_t> member_cells(const std::vector<std::uint8_t>& member) {
  return cells_other_than<std::uint8_t>(member, 0);
}

std::vector<std::int32_t> labelled_cells(const std::vector<std::int32_t>& label) {
  return cells_other_than<std::int32_t>(label, -1);  // every other label is -1
}

std::vector<std::int32_t> label_members(std::vector<std::int32_t>& parent, const std::vector<std::int32_t>& members,
                                        std::size_t cells, int min_cells, std::vector<std::int32_t>& label) {
  // Each member's root, as its position among the members: a root is the smallest member of its
  // component, so it is a member too and comes first.
  const std::size_t m = members.size();
  std::vector<std::int32_t> root_at(m), size(m, 0);
  for (std::size_t k = 0; k < m; ++k) {
    const std::int32_t root = find_root(parent, members[k]);
    root_at[k] = std::int32_t(std::lower_bound(members.begin(), members.begin() + std::ptrdiff_t(k) + 1, root) -
                              members.begin());
    ++size[std::size_t(root_at[k])];
  }
  label.assign(cells, -1);
  std::vector<std::int32_t> kept;
  for (std::size_t k = 0; k < m; ++k) {
    if (size[std::size_t(root_at[k])] < min_cells) continue;
    label[std::size_t(members[k])] = members[std::size_t(root_at[k])];
    if (root_at[k] == std::int32_t(k)) kept.push_back(members[k]);
  }
  return kept;
}

std::vector<std::int32_t> label_components(std::vector<std::int32_t>& parent, const std::vector<std::uint8_t>& member,
                                           int min_cells, std::vector<std::int32_t>& label) {
  return label_members(parent, member_cells(member), member.size(), min_cells, label);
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

std::vector<std::int32_t> cluster_members(const Grid& grid, const std::vector<std::uint8_t>& member,
                                          const std::vector<std::int32_t>& members, double radius, int min_cells,
                                          std::vector<std::int32_t>& label) {
  const int n = grid.size;
  // Half of the offsets: the other half is seen from the other cell.
  const std::vector<Eigen::Vector2i> offsets = neighbour_offsets(grid, radius, true);

  // Union-find whose root is always the smallest index: the canonical label. Only the members'
  // entries are read: links join members only.
  std::vector<std::int32_t>& parent = label;
  parent.resize(member.size());
  for (const std::int32_t i : members) parent[std::size_t(i)] = i;
  for (const std::int32_t i : members) {
    const int ix = i % n, iy = i / n;
    for (const Eigen::Vector2i& o : offsets) {
      const int jx = ix + o.x(), jy = iy + o.y();
      if (grid.contains(jx, jy) && member[grid.index(jx, jy)]) link_cells(parent, i, grid.index(jx, jy));
    }
  }
  return label_members(parent, members, member.size(), min_cells, label);
}

std::vector<std::int32_t> cluster_cells(const Grid& grid, const std::vector<std::uint8_t>& member,
                                        double radius, int min_cells, std::vector<std::int32_t>& label) {
  return cluster_members(grid, member, member_cells(member), radius, min_cells, label);
}

}  // namespace relief
