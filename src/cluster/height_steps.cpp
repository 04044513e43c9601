// Height steps: two obstacles that stand within cluster.radius of each other, one low and one
// tall (a pole 0.2 m beside a kerb, a car parked 0.3 m from it), are one cluster of the paper's
// Euclidean clustering (section 3.3), and one box of a 17 m kerb 2 m tall is what a planner then
// gets: the kerb it could cross becomes a wall. On the host, after either backend's clustering,
// before the joins across ring gaps, for both.
//
// Within one object, the tops of cells a radius apart differ by a slope: a rock's flank, a car's
// windscreen, a box's edge. Between two objects they differ by a step, and the lower top is then a
// small share of the higher: a 0.13 m kerb beside a 2.7 m pole stands at 5 % of it, beside a
// 1.5 m car at 9 %. So two cells link only where the lower stands at least `ratio` times as high
// above its ground as the higher (cluster.step_ratio), and each cluster falls into the parts that
// these links join (a part that the links chained across a step grown again, below). A part is
// an obstacle of its own when it
//  - stands higher than every part it touches (a pole, a car beside its kerb), whatever its size:
//    two cells of a pole that the map's edge cuts are no fringe of the kerb below them (street
//    seed 16: the kerb was reported 2.10 m tall); a part smaller than min_cells is dropped with
//    the small clusters after the joins across gaps, or
//  - has min_cells cells that touch no other part at all (the kerb, running on past the pole).
// The rest are fringes of a taller part, not objects: the noise spill in front of a box's face
// whose few returns all came from low on it, the low rim of a rock around its flanks. They go
// to the part they are nearest, in steps of cluster.radius. A cluster with fewer than two parts
// of its own stays whole.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"

namespace relief {

void split_at_height_steps(const FrameLayers& frame, double radius, double ratio, int min_cells,
                           std::vector<std::int32_t>& label, HeightStepScratch& scratch) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const std::size_t cells = label.size();
  if (!(ratio > 0) || cells != std::size_t(n) * n) return;
  const auto stand = [&](int i) { return double(frame.height[i]) - double(frame.ground[i]); };
  const auto same_surface = [&](int i, int j) { return one_surface(frame.height, frame.ground, i, j, ratio); };

  if (scratch.offsets_for != radius / grid.resolution) {
    scratch.half = neighbour_offsets(grid, radius, true);
    scratch.disc = neighbour_offsets(grid, radius, false);
    scratch.offsets_for = radius / grid.resolution;
  }
  const std::vector<Eigen::Vector2i>& half = scratch.half;
  const std::vector<Eigen::Vector2i>& disc = scratch.disc;
  // Calls fn(j) for each cell j of i's cluster at one of `offsets` from cell i = (ix, iy).
  const auto each_neighbour = [&](int ix, int iy, const std::vector<Eigen::Vector2i>& offsets, auto&& fn) {
    const int i = grid.index(ix, iy);
    for (const Eigen::Vector2i& o : offsets) {
      const int jx = ix + o.x(), jy = iy + o.y();
      if (!grid.contains(jx, jy)) continue;
      const int j = grid.index(jx, jy);
      if (label[j] == label[i]) fn(j);
    }
  };
  // The labelled cells, in increasing order: every pass below runs over them. The scratch arrays
  // are grid-sized, and only the members' entries are set and read (a root, a part or an owner
  // is always a member of the same cluster).
  const std::vector<std::int32_t> members = labelled_cells(label);
  std::vector<std::int32_t>& part = scratch.part;
  part.resize(cells);
  for (const std::int32_t i : members) part[std::size_t(i)] = i;
  bool any_step = false;
  for (const std::int32_t i : members)
    each_neighbour(i % n, i / n, half, [&](int j) {
      if (same_surface(i, j))
        link_cells(part, i, j);
      else
        any_step = true;
    });
  if (!any_step) return;  // the usual frame: no cluster holds a step

  // Links chain across a step, through cells of every height between: a pole's fringe cell 0.40 m
  // up links to a 0.13 m kerb and to the pole's 1.0 m, and made the kerb 2.07 m tall (street seed
  // 7). A part whose lowest cell stands less than `ratio` times as high as its highest is grown
  // again, from its top down. Each of its cells, in decreasing order of how high it stands, joins
  // the parts of the higher cells within the radius that it links to, where it stands at least
  // `ratio` times as high as their top. A cell that joins none, but links to a cell of the body of
  // a part whose top is too high for it, is that part's fringe: in it, but no cell joins the part
  // through it (the pole's 0.40 m cell, a car's rocker panel 0.26 m up 0.2 m from the kerb: the
  // kerb beside them stays apart). Only parts that chained are grown again: grown so everywhere,
  // the low fringe of every car would take its part apart.
  std::vector<float>& lowest = scratch.lowest;
  std::vector<float>& top = scratch.top;
  std::vector<std::int32_t>& chained = scratch.chained;  // per cell: its part's root if grown again, else -1
  std::vector<std::uint8_t>& body = scratch.body;        // per cell grown again: not a fringe
  lowest.resize(cells);
  top.resize(cells);
  chained.resize(cells);
  body.resize(cells);
  for (const std::int32_t c : members) {
    part[c] = find_root(part, c);
    lowest[c] = INFINITY, top[c] = -INFINITY;
  }
  for (const std::int32_t c : members) {
    lowest[part[c]] = std::min(lowest[part[c]], float(stand(c)));
    top[part[c]] = std::max(top[part[c]], float(stand(c)));
  }
  std::vector<std::int32_t>& order = scratch.order;
  order.clear();
  for (const std::int32_t c : members) {
    chained[c] = double(lowest[part[c]]) < ratio * double(top[part[c]]) ? part[c] : -1;
    if (chained[c] >= 0) order.push_back(c);
  }
  // Decreasing height, ties by index: the cells placed before i are those before it here.
  const auto before = [&](std::int32_t a, std::int32_t b) {
    return stand(a) > stand(b) || (stand(a) == stand(b) && a < b);
  };
  std::sort(order.begin(), order.end(), before);
  for (const std::int32_t c : order) part[c] = c, top[c] = float(stand(c));
  for (const std::int32_t i : order) {
    bool joined = false;
    int refused = -1;  // the highest body cell whose part i could not join
    each_neighbour(i % n, i / n, disc, [&](int j) {
      if (chained[j] != chained[i] || !before(j, i) || !same_surface(i, j)) return;
      const std::int32_t a = find_root(part, i), b = find_root(part, j);
      if (a == b) {
        joined = true;
      } else if (stand(i) >= ratio * double(top[b])) {
        const float highest = std::max(top[a], top[b]);
        link_cells(part, a, b);
        top[find_root(part, a)] = highest;
        joined = true;
      } else if (body[j] && (refused < 0 || before(j, refused))) {
        refused = j;
      }
    });
    body[i] = joined || refused < 0;
    if (!body[i]) {
      const float highest = std::max(top[find_root(part, i)], top[find_root(part, refused)]);
      link_cells(part, i, refused);
      top[find_root(part, i)] = highest;
    }
  }

  // Per part (at its root): cells, cells that touch no other part, and whether it stands lower
  // than a part it touches. A touch is a cell of another part within the radius.
  std::vector<std::int32_t>& size = scratch.size;
  std::vector<std::int32_t>& own = scratch.own;
  std::vector<std::uint8_t>& below = scratch.below;
  std::vector<std::uint8_t>& separate = scratch.separate;
  std::vector<std::int32_t>& separate_count = scratch.separate_count;
  std::vector<std::int32_t>& owner = scratch.owner;
  std::vector<std::int32_t>& smallest = scratch.smallest;
  for (auto* v : {&size, &own, &separate_count, &owner, &smallest}) v->resize(cells);
  below.resize(cells);
  separate.resize(cells);
  for (const std::int32_t c : members) {
    size[c] = own[c] = separate_count[c] = 0;
    below[c] = separate[c] = 0;
    owner[c] = smallest[c] = -1;
    part[c] = find_root(part, c);
  }
  for (const std::int32_t i : members) {
    ++size[part[i]];
    bool touches = false;
    each_neighbour(i % n, i / n, disc, [&](int j) {
      if (part[j] == part[i]) return;
      touches = true;
      if (stand(i) < stand(j)) below[part[i]] = 1;
    });
    own[part[i]] += !touches;
  }

  // Parts of their own, counted per cluster (at the cluster's label).
  for (const std::int32_t c : members)
    if (part[c] == c && (!below[c] || own[c] >= min_cells)) {
      separate[c] = 1;
      ++separate_count[label[c]];
    }

  // Every cell of a cluster that splits goes to a part of its own: the cells of those parts first,
  // then outwards over the cluster's links in increasing cell order (a breadth-first search).
  std::vector<std::int32_t>& queue = scratch.queue;
  queue.clear();
  for (const std::int32_t c : members)
    if (separate_count[label[c]] >= 2 && separate[part[c]]) {
      owner[c] = part[c];
      queue.push_back(c);
    }
  if (queue.empty()) return;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    each_neighbour(i % n, i / n, disc, [&](int j) {
      if (owner[j] >= 0) return;
      owner[j] = owner[i];
      queue.push_back(j);
    });
  }
  // Canonical labels again: each new cluster's smallest cell.
  for (const std::int32_t c : members)
    if (owner[c] >= 0) {
      if (smallest[owner[c]] < 0) smallest[owner[c]] = c;
      label[c] = smallest[owner[c]];
    }
}

}  // namespace relief
