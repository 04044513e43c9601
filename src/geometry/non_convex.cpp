// Non-convex obstacles: one minimum-area rectangle around an L-shaped wall, a hedge along a bend
// or a kerb that a parked car stands beside (their cells join within cluster.radius) covers open
// ground the map has seen, and a planner would keep off ground it could drive on. So a box may
// cover at most cluster.max_ground_area m² of cells classed as ground; a cluster whose box covers
// more is first refitted along another edge of its hull (refit_off_the_ground), then cut in two,
// and each part is boxed and checked again. Any box over more seen ground than min_cells cells is
// refitted so, split or not: two faces of a box seen from their corner, fitted along their
// diagonal, cover a triangle of the ground in front of them, far less than the split's bound.
//
// The cut runs across one axis of the box or of an edge of its hull, between two of its cells'
// centres as projected on that axis, where the two parts' bounding rectangles add up to the least
// area, each part's the smallest aligned with one of those axes: the corner of an L, the slot
// between a car and its kerb, the middle of a hedge along a bend. A cut
// that leaves a part of fewer than min_cells cells, whose parts' boxes do not cover less ground
// together, or whose parts' boxes are larger together than the whole's, is not made. The refit
// comes first, so a box fitted askew on a partial view is refitted rather than cut up.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <tuple>

#include "cluster/clustering.hpp"
#include "geometry/box_cover.hpp"
#include "geometry/convex_hull.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

// Whether the ground of cell (ix, iy) lies in the shadow of the cluster `root` from the sensor:
// the line of sight from the sensor to its surface passes below the top of one of the cluster's
// cells on the way, a cell that a ray once crossed without a return in the lower half of its
// height above that ground (free_height). That cell stands where there was nothing before: the
// road a car drove onto, seen before it came and hidden behind its near side since, may be under
// it, so it proves no gap in it. Ground hidden behind a wall or a hedge that no ray crossed low
// down was seen from elsewhere past it, and is open ground. The line is followed from the cell
// towards the sensor while it is within a cell of the rectangle [lo, hi] (the box's), in steps
// of a quarter cell.
bool in_own_shadow(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root, int ix,
                   int iy, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const Grid& grid = frame.grid;
  const Eigen::Vector3d sensor = frame.sensor();
  const Eigen::Vector2d from = grid.center(ix, iy), to = sensor.head<2>();
  const float surface = frame.height[grid.index(ix, iy)];
  const double z0 = std::isfinite(surface) ? surface : frame.ground[grid.index(ix, iy)];
  const double length = (to - from).norm(), step = 0.25 * grid.resolution;
  if (!(length > grid.resolution) || !std::isfinite(z0)) return false;
  const Eigen::Vector2d u = (to - from) / length;
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(grid.resolution);
  const int own = grid.index(ix, iy);
  const auto within = [&](const Eigen::Vector2d& p) {
    return !(p.array() < (lo - margin).array()).any() && !(p.array() > (hi + margin).array()).any();
  };
  bool shadowed = false;
  for (double s = step; s < length && !shadowed; s += step) {
    const Eigen::Vector2d p = from + s * u;
    if (!within(p)) break;
    const Eigen::Vector2i c = grid.cell_of(p);
    if (!grid.contains(c.x(), c.y())) break;
    const int i = grid.index(c.x(), c.y());
    if (i == own || label[i] != root) continue;
    shadowed = frame.height[i] > z0 + (sensor.z() - z0) * s / length &&
               frame.free_height[i] < z0 + 0.5 * (frame.height[i] - z0);
  }
  return shadowed;
}

// m² of the cells classed as ground whose centres lie inside the box's footprint, except those in
// the shadow of the cluster `root`'s own cells that moved in (in_own_shadow): only ground the
// sensor could see now, or that is hidden by what stood there all along, counts against a box.
double ground_covered(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root,
                      const PositiveObstacle& box) {
  const Grid& grid = frame.grid;
  Eigen::Vector2d lo = box.footprint[0], hi = box.footprint[0];
  for (const Eigen::Vector2d& corner : box.footprint) {
    lo = lo.cwiseMin(corner);
    hi = hi.cwiseMax(corner);
  }
  const Eigen::Vector2i first = grid.cell_of(lo), last = grid.cell_of(hi);
  int count = 0;
  for (int iy = std::max(first.y(), 0); iy <= std::min(last.y(), grid.size - 1); ++iy)
    for (int ix = std::max(first.x(), 0); ix <= std::min(last.x(), grid.size - 1); ++ix)
      count += frame.cls[grid.index(ix, iy)] == CellClass::ground && covers(box, grid.center(ix, iy)) &&
               !in_own_shadow(frame, label, root, ix, iy, lo, hi);
  return count * grid.resolution * grid.resolution;
}

// The rectangles along each edge of the hull of the members' surface centroids.
struct EdgeRectangle {
  double yaw, area, perimeter;
};

std::vector<EdgeRectangle> hull_edge_rectangles(const FrameLayers& frame, const std::vector<int>& members) {
  const Grid& grid = frame.grid;
  std::vector<Eigen::Vector2d> centroids;
  for (const int i : members) {
    const Eigen::Vector2d o(frame.offset_x[i], frame.offset_y[i]);
    centroids.push_back(grid.center(i) + (o.allFinite() ? o : Eigen::Vector2d::Zero()));
  }
  const std::vector<Eigen::Vector2d> hull = convex_hull(centroids);
  std::vector<EdgeRectangle> out;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const Eigen::Vector2d edge = hull[(k + 1) % hull.size()] - hull[k];
    if (edge.squaredNorm() == 0) continue;
    const Eigen::Vector2d e = edge.normalized(), nrm(-e.y(), e.x());
    double lo_e = 1e300, hi_e = -1e300, lo_n = 1e300, hi_n = -1e300;
    for (const Eigen::Vector2d& p : hull) {
      lo_e = std::min(lo_e, p.dot(e)), hi_e = std::max(hi_e, p.dot(e));
      lo_n = std::min(lo_n, p.dot(nrm)), hi_n = std::max(hi_n, p.dot(nrm));
    }
    out.push_back({std::atan2(e.y(), e.x()), (hi_e - lo_e) * (hi_n - lo_n), 2 * (hi_e - lo_e + hi_n - lo_n)});
  }
  return out;
}

// The box of `members` refitted along the hull edge whose rectangle covers the least ground,
// among the edges whose rectangles are within a cell of each side of the smallest. Two faces of
// one box seen from its corner have as small a rectangle along the diagonal as along the faces;
// the faces are the box's sides, and the diagonal one covers the ground in front of them.
std::pair<PositiveObstacle, double> refit_off_the_ground(const FrameLayers& frame,
                                                         const std::vector<std::int32_t>& label,
                                                         const std::vector<int>& members, PositiveObstacle box,
                                                         double ground) {
  const Grid& grid = frame.grid;
  const std::vector<EdgeRectangle> candidates = hull_edge_rectangles(frame, members);
  double least = std::numeric_limits<double>::infinity();
  for (const EdgeRectangle& c : candidates) least = std::min(least, c.area);
  // A refit must keep the cells the box held: sides placed by the median of the open cells along
  // them can cut across a shape that the orientation does not fit. Held means within a cell of the
  // box: the side placement itself leaves out the sparse cells of a face's noise tail, up to a cell
  // outside the side, in every orientation, which proves no misfit (a car's side hit along 4.8 m,
  // fitted 5 degrees askew, held three cells at its ends that the box along the side left a few
  // centimetres out, and the askew box stayed, poking 0.2 m over the road in front of the side).
  const auto held = [&](const PositiveObstacle& b) {
    int count = 0;
    for (const int i : members) count += covers(b, grid.center(i), grid.resolution);
    return count;
  };
  const int cells_held = held(box);
  for (const EdgeRectangle& c : candidates) {
    if (!(c.area <= least + grid.resolution * c.perimeter)) continue;
    const PositiveObstacle refit = fit_box(frame, label, members.front(), members, c.yaw);
    const double covered = ground_covered(frame, label, label[members.front()], refit);
    if (covered < ground && held(refit) >= cells_held) {
      box = refit;
      ground = covered;
    }
  }
  return {box, ground};
}

struct Cut {
  std::vector<int> near, far;  // the members on either side, each in increasing cell order
};

// The cut of `members` across one of the axes `yaws` or its normal whose two parts have the least
// sum of areas, each part's area that of its smallest bounding rectangle aligned with one of
// `yaws`: the two halves of a hedge along a bend each lie along a hull edge of their own, not
// along the whole's box. None when every cut leaves a part under min_cells.
std::optional<Cut> best_cut(const Grid& grid, const std::vector<int>& members, const std::vector<double>& yaws,
                            int min_cells) {
  const double res = grid.resolution;
  const std::size_t count = members.size(), least = std::size_t(std::max(min_cells, 1));
  if (count < 2 * least) return std::nullopt;
  // The members' centres projected on each rectangle frame's two axes, once: [frame][member].
  const std::size_t frames = yaws.size();
  std::vector<double> along(frames * count), across(frames * count);
  for (std::size_t f = 0; f < frames; ++f) {
    const Eigen::Vector2d e(std::cos(yaws[f]), std::sin(yaws[f])), n(-e.y(), e.x());
    for (std::size_t q = 0; q < count; ++q) {
      const Eigen::Vector2d c = grid.center(members[q]);
      along[f * count + q] = c.dot(e);
      across[f * count + q] = c.dot(n);
    }
  }
  // The least bounding area over the frames of each prefix order[0..j] (or suffix order[j..]);
  // order holds positions in members.
  const auto sweep = [&](const std::vector<int>& order, bool from_end, std::vector<double>& best) {
    best.assign(count, std::numeric_limits<double>::infinity());
    for (std::size_t f = 0; f < frames; ++f) {
      const double* pe = along.data() + f * count;
      const double* pn = across.data() + f * count;
      double lo_e = 1e300, hi_e = -1e300, lo_n = 1e300, hi_n = -1e300;
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t j = from_end ? count - 1 - k : k;
        const int q = order[j];
        lo_e = std::min(lo_e, pe[q]), hi_e = std::max(hi_e, pe[q]);
        lo_n = std::min(lo_n, pn[q]), hi_n = std::max(hi_n, pn[q]);
        best[j] = std::min(best[j], (hi_e - lo_e + res) * (hi_n - lo_n + res));
      }
    }
  };
  double best_area = std::numeric_limits<double>::infinity();
  std::vector<int> best_order;
  std::size_t best_at = 0;
  std::vector<int> order(count);
  std::vector<double> prefix, suffix, key(count);
  for (const double yaw : yaws)
    for (const double axis_yaw : {yaw, yaw + 0.5 * std::numbers::pi}) {
      const Eigen::Vector2d axis(std::cos(axis_yaw), std::sin(axis_yaw));
      for (std::size_t q = 0; q < count; ++q) key[q] = grid.center(members[q]).dot(axis);
      std::iota(order.begin(), order.end(), 0);
      std::sort(order.begin(), order.end(), [&](int p, int q) {
        return key[p] < key[q] || (key[p] == key[q] && members[p] < members[q]);
      });
      sweep(order, false, prefix);
      sweep(order, true, suffix);
      for (std::size_t j = least; j + least <= count; ++j) {
        if (!(key[order[j]] > key[order[j - 1]])) continue;
        const double area = prefix[j - 1] + suffix[j];
        if (area < best_area) {
          best_area = area;
          best_order = order;
          best_at = j;
        }
      }
    }
  if (best_order.empty()) return std::nullopt;
  Cut cut;
  for (std::size_t j = 0; j < count; ++j)
    (j < best_at ? cut.near : cut.far).push_back(members[best_order[j]]);
  std::sort(cut.near.begin(), cut.near.end());
  std::sort(cut.far.begin(), cut.far.end());
  return cut;
}

struct Part {
  std::vector<int> members;  // increasing cell order; members.front() is the label
  PositiveObstacle box;
  double ground = 0;         // m² of ground its box covers
};

// The groups of `members` (increasing cell order) whose cells join as the clustering joined them:
// within `radius` of each other's centres, or across one of the gap `links`. Each in increasing
// cell order, in the order of their first cells.
std::vector<std::vector<int>> joined_groups(const Grid& grid, const std::vector<int>& members, double radius,
                                            const GapLinks& links) {
  // The clustering's union-find, over the members' positions in `members`.
  std::vector<std::int32_t> parent(members.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto position = [&](int cell) {
    const auto it = std::lower_bound(members.begin(), members.end(), cell);
    return it == members.end() || *it != cell ? -1 : std::int32_t(it - members.begin());
  };
  const std::vector<Eigen::Vector2i> offsets = neighbour_offsets(grid, radius, true);
  for (std::size_t q = 0; q < members.size(); ++q) {
    const int cx = members[q] % grid.size, cy = members[q] / grid.size;
    for (const Eigen::Vector2i& o : offsets) {
      if (!grid.contains(cx + o.x(), cy + o.y())) continue;
      const std::int32_t p = position(grid.index(cx + o.x(), cy + o.y()));
      if (p >= 0) link_cells(parent, std::int32_t(q), p);
    }
  }
  for (const auto& [a, b] : links) {
    const std::int32_t p = position(a), q = position(b);
    if (p >= 0 && q >= 0) link_cells(parent, p, q);
  }
  std::vector<std::vector<int>> groups;
  std::vector<int> slot(members.size(), -1);
  for (std::size_t q = 0; q < members.size(); ++q) {
    const std::int32_t r = find_root(parent, std::int32_t(q));
    if (slot[r] < 0) slot[r] = int(groups.size()), groups.emplace_back();
    groups[slot[r]].push_back(members[q]);
  }
  return groups;
}

}  // namespace

void split_non_convex(const FrameLayers& frame, double max_ground_area, int min_cells, double radius,
                      const GapLinks& links, std::vector<std::int32_t>& label, std::vector<std::int32_t>& roots,
                      std::vector<PositiveObstacle>& positives) {
  if (positives.size() != roots.size()) return;  // one box per cluster, in the order of roots
  const int cells = frame.grid.size * frame.grid.size;
  // Only the clusters whose box covers seen ground are gathered: each is refitted, and those that
  // still cover too much are cut. Usually few are. Ground counts once it is more than the smallest
  // obstacle (min_cells cells): a cell or two at a box's edge are the side's quantisation, and
  // refits chosen by them flip between near-equal rectangles (a box 10 km from the origin moved
  // 0.1 m from where it was at the origin).
  const double evidence = min_cells * frame.grid.resolution * frame.grid.resolution;
  std::vector<double> ground(roots.size());
  std::vector<std::pair<std::int32_t, std::size_t>> on_ground;  // (root, k), sorted by root
  for (std::size_t k = 0; k < roots.size(); ++k)
    if ((ground[k] = ground_covered(frame, label, roots[k], positives[k])) > evidence) on_ground.emplace_back(roots[k], k);
  if (on_ground.empty()) return;
  std::sort(on_ground.begin(), on_ground.end());
  std::vector<std::vector<int>> members(roots.size());
  for (int i = 0; i < cells; ++i) {
    if (label[i] < 0) continue;
    const auto it = std::lower_bound(on_ground.begin(), on_ground.end(), std::pair{label[i], std::size_t(0)});
    if (it != on_ground.end() && it->first == label[i]) members[it->second].push_back(i);
  }
  // A box that covers ground the map has seen is fitted askew or to a partial view (two faces seen
  // from their corner, a rectangle along their diagonal over the ground in front of them): it is
  // refitted along the hull edge whose rectangle covers the least ground.
  std::vector<std::size_t> wide;
  for (const auto& [root, k] : on_ground) {
    std::tie(positives[k], ground[k]) = refit_off_the_ground(frame, label, members[k], positives[k], ground[k]);
    if (ground[k] > max_ground_area) wide.push_back(k);
  }
  if (wide.empty()) return;

  std::vector<std::pair<std::int32_t, PositiveObstacle>> boxes;  // (root, box) of every cluster or part
  std::vector<bool> is_wide(roots.size(), false);
  for (const std::size_t k : wide) is_wide[k] = true;
  for (std::size_t k = 0; k < roots.size(); ++k)
    if (!is_wide[k]) boxes.emplace_back(roots[k], positives[k]);
  for (const std::size_t k : wide) {
    std::vector<Part> open = {{std::move(members[k]), positives[k], ground[k]}};
    bool refitted = true;  // the whole cluster was, above; the parts of its cuts are not yet
    while (!open.empty()) {
      Part part = std::move(open.back());
      open.pop_back();
      if (!refitted && part.ground > evidence)
        std::tie(part.box, part.ground) = refit_off_the_ground(frame, label, part.members, part.box, part.ground);
      refitted = false;
      std::optional<Cut> cut;
      if (part.ground > max_ground_area) {
        // Across the box's axes, or those of any edge of its hull: a kerb and a car beside it
        // part along the kerb, which a rectangle fitted to both need not be aligned with.
        std::vector<double> yaws = {part.box.yaw};
        for (const EdgeRectangle& r : hull_edge_rectangles(frame, part.members)) yaws.push_back(r.yaw);
        cut = best_cut(frame.grid, part.members, yaws, min_cells);
      }
      if (cut) {
        Part near{std::move(cut->near), {}, 0}, far{std::move(cut->far), {}, 0};
        for (Part* p : {&near, &far}) {
          for (const int i : p->members) label[i] = p->members.front();
          p->box = fit_box(frame, label, p->members.front(), p->members);
          p->ground = ground_covered(frame, label, p->members.front(), p->box);
        }
        const auto area = [](const PositiveObstacle& b) { return b.length * b.width; };
        if (near.ground + far.ground < part.ground && area(near.box) + area(far.box) <= area(part.box)) {
          // A part whose cells joined only through the other's is as many obstacles (two poles
          // that stood before a hedge), each under min_cells dropped as the clustering drops it.
          for (Part* p : {&near, &far}) {
            std::vector<std::vector<int>> groups = joined_groups(frame.grid, p->members, radius, links);
            if (groups.size() == 1) {
              open.push_back(std::move(*p));
              continue;
            }
            for (std::vector<int>& g : groups) {
              if (int(g.size()) < min_cells) {
                for (const int i : g) label[i] = -1;
                continue;
              }
              Part q{std::move(g), {}, 0};
              for (const int i : q.members) label[i] = q.members.front();
              q.box = fit_box(frame, label, q.members.front(), q.members);
              q.ground = ground_covered(frame, label, q.members.front(), q.box);
              open.push_back(std::move(q));
            }
          }
          continue;
        }
        for (const int i : part.members) label[i] = part.members.front();  // the cut did not help
      }
      boxes.emplace_back(part.members.front(), part.box);
    }
  }
  std::sort(boxes.begin(), boxes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  roots.clear();
  positives.clear();
  for (auto& [root, box] : boxes) {
    roots.push_back(root);
    positives.push_back(box);
  }
}

}  // namespace relief
