// Joins across the unknown cells between two returns of one surface (docs/algorithms.md,
// "Clustering"): ring gaps, where no lidar ring fell, and shadows, where a nearer obstacle hid the
// surface (ShadowJoins below). On the host, after either backend's clustering, for both.
//
// Ring gaps.
// A spinning lidar fires its rings at fixed elevations, at most `spacing` rad apart. On a vertical
// face seen near horizontal they land r·Δθ apart in height, on a box's top or a roof far more
// (ρ²·Δθ / (sensor height − top) along the ground), and the cells between are unknown: no fixed
// distance joins them at every range without joining separate obstacles near the sensor. In
// angle, seen from the sensor, one rule holds everywhere. Take two obstacle cells a (near) and b
// (farther out on the same bearing) with only unknown cells between them, and suppose one
// straight surface runs from a's return to b's. Its depression angle seen from the sensor changes
// monotonically from a to b, so a ring whose angle lies within the span of the unknown cells
// would have crossed the surface there (above it at one end of the gap, below at the other) and
// returned from it. The cells are unknown, and a's cluster and b's are one obstacle when
//  - b lies above the line of sight that grazes a: the ray to b passed over the gap, so the gap
//    is no shadow of a, where no ray reaches and anything may stand;
//  - the span of the unknown cells, on the straight surface from a to b, is no wider than
//    `spacing`: wider, and a ring would have fallen into it;
// and, where the geometry cannot tell one surface from a second obstacle in a's shadow that the
// ring over a fell onto, when
//  - b is no lower than a, within `gate` σ of their heights (eq. 4): the ring over a descends,
//    and the top of a box, a car or a wall does not fall away between two rings; and
//  - b's cluster lies within the bearings of the cluster the walk started from, to a cell: every
//    point of a convex object's top lies behind one of its faces seen from the sensor, while an
//    obstacle behind another shows beside it; and
//  - a and b stand on one surface as cells within cluster.radius must (cluster.step_ratio): a
//    pole 0.3 m behind a kerb, seen past the kerb's top, is no part of the kerb.
// A ray that crossed a gap cell below the lower of a's and b's surfaces (its free_height, beyond
// `gate` σ of them) proves the straight surface is not there: no join. Rays that passed above it
// prove nothing against it (they do cross such gaps: free space is traced up to
// mapper.free_grade over the ground). A known cell that is no obstacle (ground seen between two
// obstacles) ends the search.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

class RingGapWalk {
 public:
  RingGapWalk(const FrameLayers& frame, double spacing, double gate,
              const std::vector<std::int32_t>& label)
      : frame_(frame), label_(label), spacing_(spacing), gate_(gate), sensor_(frame.sensor()) {
    const Grid& grid = frame.grid;
    sensor_local_ = sensor_.head<2>() / grid.resolution - grid.origin.cast<double>();
  }

  // The sensor in local cell units (world / resolution - origin).
  const Eigen::Vector2d& sensor_local() const { return sensor_local_; }
  const Eigen::Vector3d& sensor() const { return sensor_; }
  // Where a known cell's returns lie, in local cell units: its centre
  // moved by the mean offset of its top-surface points, kept inside the cell.
  Eigen::Vector2d returns(int i) const {
    const int n = frame_.grid.size;
    const Eigen::Vector2d o(frame_.offset_x[i], frame_.offset_y[i]);
    Eigen::Vector2d p(i % n + 0.5, i / n + 0.5);
    if (o.allFinite()) p += (o / frame_.grid.resolution).cwiseMax(-0.5).cwiseMin(0.5);
    return p;
  }
  // Horizontal distance (m) from the sensor to the returns of cell i.
  double distance(int i) const {
    return (returns(i) - sensor_local_).norm() * frame_.grid.resolution;
  }
  // Depression of the ray from the sensor to horizontal distance d (m) at height z.
  double depression(double d, double z) const { return std::atan2(sensor_.z() - z, d); }

  // The member cells of other clusters that member cell i reaches across ring gaps, nearest first,
  // each one that `joins(j)` accepts. The walk runs out from i's returns along the bearing from
  // the sensor (Amanatides and Woo's grid walk); member cells without a gap before them move the
  // near end of the next gap along. It ends at a cluster that it does not join: what lies beyond
  // is behind that cluster, not behind i's, and a gap from that cluster's cells is no gap of i's
  // surface (a box's top seen past a lower box in front of it is no piece of the lower box).
  template <class Joins>
  void partners(int i, Joins joins, std::vector<int>& out) const {
    out.clear();
    const Grid& grid = frame_.grid;
    const Eigen::Vector2d a = returns(i), u = (a - sensor_local_).normalized();
    if (!u.allFinite()) return;
    int cx = i % grid.size, cy = i / grid.size;
    const int step_x = u.x() > 0 ? 1 : -1, step_y = u.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double dtx = u.x() != 0 ? 1 / std::abs(u.x()) : inf,
                 dty = u.y() != 0 ? 1 / std::abs(u.y()) : inf;
    // Distance from a, in cells, at which the walk enters the next cell across x or across y.
    double tx = u.x() != 0 ? (u.x() > 0 ? cx + 1 - a.x() : a.x() - cx) * dtx : inf;
    double ty = u.y() != 0 ? (u.y() > 0 ? cy + 1 - a.y() : a.y() - cy) * dty : inf;
    const double da = (a - sensor_local_).norm();
    int near = i;
    double gap_start = -1;
    double gap_free = std::numeric_limits<double>::infinity();  // lowest ray over the gap's cells
    for (int steps = 0; steps < 2 * grid.size; ++steps) {
      double t;
      if (tx < ty) {
        cx += step_x, t = tx, tx += dtx;
      } else {
        cy += step_y, t = ty, ty += dty;
      }
      if (!grid.contains(cx, cy)) return;
      const int j = grid.index(cx, cy);
      if (std::isnan(frame_.height[j])) {
        if (gap_start < 0) gap_start = t;
        if (!std::isnan(frame_.free_height[j])) gap_free = std::min(gap_free, double(frame_.free_height[j]));
        continue;
      }
      if (label_[j] < 0) return;  // ground, or a hole, seen between them
      if (gap_start >= 0) {
        const double r = grid.resolution;
        if (!spans(near, j, (da + gap_start) * r, (da + t) * r, gap_free)) return;
        if (label_[j] != label_[i]) {
          if (!joins(j)) return;
          out.push_back(j);
        }
        gap_start = -1;
        gap_free = std::numeric_limits<double>::infinity();
      }
      near = j;
    }
  }

 private:
  // Whether the unknown cells between a and b, from horizontal distance g0 to g1 (m from the
  // sensor, along the bearing), are a ring gap of one surface from a's returns to b's; `free`
  // is the lowest height at which a ray crossed one of them.
  bool spans(int a, int b, double g0, double g1, double free) const {
    const double da = distance(a), db = distance(b);
    const double ha = frame_.height[a], hb = frame_.height[b];
    if (!(depression(db, hb) < depression(da, ha)) || !(da < db))
      return false;  // b hidden by a, or not beyond
    const double noise = gate_ * std::sqrt(double(frame_.variance[a]) + frame_.variance[b]);
    if (hb < ha - noise) return false;  // b lower
    if (free < std::min(ha, hb) - noise) return false;  // a ray passed under the surface
    g0 = std::max(g0, da);
    g1 = std::min(g1, db);
    if (!(g0 < g1)) return true;  // nothing unknown left between the two returns
    const double slope = (hb - ha) / (db - da);
    return depression(g0, ha + slope * (g0 - da)) - depression(g1, ha + slope * (g1 - da)) <=
           spacing_;
  }

  const FrameLayers& frame_;
  const std::vector<std::int32_t>& label_;
  double spacing_, gate_;
  Eigen::Vector3d sensor_;
  Eigen::Vector2d sensor_local_;
};

// The bearings that each cluster covers, seen from the sensor: per root, the signed angles of its
// members' returns about the bearing of the root's own returns.
struct Bearings {
  struct Span {
    Eigen::Vector2d reference;  // unit
    double lo = 0, hi = 0;      // rad about the reference
    int lo_cell, hi_cell;       // the first members at those bearings
  };
  std::vector<std::int32_t> roots;  // the labels that are roots, in increasing order
  std::vector<Span> spans;          // one per root, in the same order

  // `members`: the labelled cells of `label`, in increasing order.
  Bearings(const RingGapWalk& walk, const std::vector<std::int32_t>& label, const std::vector<std::int32_t>& members) {
    const Eigen::Vector2d& sensor = walk.sensor_local();
    for (const std::int32_t i : members)
      if (label[std::size_t(i)] == i) {
        roots.push_back(i);
        spans.push_back({(walk.returns(i) - sensor).normalized(), 0, 0, i, i});
      }
    for (const std::int32_t i : members) {
      Span& r = spans[slot(label[std::size_t(i)])];
      const double angle = about(r.reference, walk.returns(i) - sensor);
      if (angle < r.lo) r.lo = angle, r.lo_cell = i;
      if (angle > r.hi) r.hi = angle, r.hi_cell = i;
    }
  }
  std::size_t slot(std::int32_t root) const {
    return std::size_t(std::lower_bound(roots.begin(), roots.end(), root) - roots.begin());
  }
  const Span& of(std::int32_t root) const { return spans[slot(root)]; }
  static double about(const Eigen::Vector2d& reference, const Eigen::Vector2d& v) {
    return std::atan2(reference.x() * v.y() - reference.y() * v.x(), reference.dot(v));
  }
  // Whether cluster b lies within the bearings of cluster a, `slack` rad allowed on either side.
  bool within(std::int32_t a, std::int32_t b, double slack) const {
    const Span &sa = of(a), &sb = of(b);
    const double offset = about(sa.reference, sb.reference);
    return sb.lo + offset >= sa.lo - slack && sb.hi + offset <= sa.hi + slack;
  }
};

// Shadows. A surface that a nearer obstacle hides in part (a wall behind a pole, a box's face
// behind a nearer box) shows as two clusters side by side in bearing, with unknown cells between
// them. Two clusters a and b are one obstacle when, seen from the sensor,
//  - their bearings do not overlap (the gap lies across the line of sight, not along it, which
//    is the ring gaps' case);
//  - every cell on the straight line from a's end towards b to b's end towards a, but theirs, is
//    unknown, and rays did not cross it and its neighbours below the surface that the line would
//    carry (a's end's height to b's, less `gate` σ of the two: the line between two ends may cut
//    a corner of the surface that joins them);
//  - at each of those cells the line of sight from the sensor to that surface passes a known cell
//    that stands above it by more than `gate` σ (nothing could have been seen there), nearer the
//    sensor than every cell of a and b: both lie wholly behind what hides the gap (a car parked
//    beside the one ahead is no piece behind it, and the next car of its row stays apart);
//  - their tops differ by no more than the lidar's ring step at that distance (a piece's highest
//    return lies up to one ring below its top) and `gate` σ of the two: a second object behind
//    the nearer one may stand at any height.
// What it cannot tell: two objects of one height side by side behind a nearer one, with nothing
// but the shadow between them, are one box.
class ShadowJoins {
 public:
  // `members`: the labelled cells, in increasing order.
  ShadowJoins(const FrameLayers& frame, const RingGapWalk& walk, double spacing, double gate,
              const std::vector<std::int32_t>& members, std::vector<std::int32_t>& parent, GapLinks& links)
      : frame_(frame), walk_(walk), spacing_(spacing), gate_(gate), parent_(parent), links_(links),
        component_(components(members, parent, parent.size())), bearings_(walk, component_, members) {
    // One record per component, in increasing order of root (the bearings' order).
    for (const std::int32_t i : members)
      if (component_[std::size_t(i)] == i) parts_.push_back({i, i, std::numeric_limits<double>::infinity()});
    for (const std::int32_t i : members) {
      Part& p = parts_[bearings_.slot(component_[std::size_t(i)])];
      if (frame_.height[std::size_t(i)] > frame_.height[std::size_t(p.top_cell)]) p.top_cell = i;
      p.nearest = std::min(p.nearest, walk_.distance(i));
    }
  }

  // Links every pair of components that one hidden surface joins.
  void link_all() {
    const Bearings& bb = bearings_;
    for (std::size_t a = 0; a < parts_.size(); ++a)
      for (std::size_t b = a + 1; b < parts_.size(); ++b) {
        const Part &pa = parts_[a], &pb = parts_[b];
        const Bearings::Span &sa = bb.of(pa.root), &sb = bb.of(pb.root);
        if (!sa.reference.allFinite() || !sb.reference.allFinite()) continue;
        const double offset = Bearings::about(sa.reference, sb.reference);
        int end_a, end_b;
        if (sb.lo + offset > sa.hi && sb.lo + offset - sa.hi < kMaxGap) {
          end_a = sa.hi_cell, end_b = sb.lo_cell;  // b beside a, counter-clockwise
        } else if (sb.hi + offset < sa.lo && sa.lo - (sb.hi + offset) < kMaxGap) {
          end_a = sa.lo_cell, end_b = sb.hi_cell;
        } else {
          continue;  // overlapping bearings, or b beyond a quarter turn
        }
        if (!similar_tops(pa.top_cell, pb.top_cell)) continue;
        if (hidden_between(end_a, end_b, std::min(pa.nearest, pb.nearest))) {
          link_cells(parent_, std::int32_t(end_a), end_b);
          links_.emplace_back(end_a, end_b);
        }
      }
  }

 private:
  struct Part {
    int root, top_cell;
    double nearest;  // m from the sensor, of the component's nearest returns
  };
  // The root of each member's component in `parent` (the ring gaps joined), -1 elsewhere: labels
  // as Bearings reads them.
  static std::vector<std::int32_t> components(const std::vector<std::int32_t>& members,
                                              std::vector<std::int32_t>& parent, std::size_t cells) {
    std::vector<std::int32_t> root(cells, -1);
    for (const std::int32_t i : members) root[std::size_t(i)] = find_root(parent, i);
    return root;
  }
  // The widest gap between two bearings that is looked at: angles about a's reference lie in
  // (-π, π], and a wider gap of a surface behind one obstacle would need that obstacle within
  // reach of the sensor.
  static constexpr double kMaxGap = 1.5707963267948966;

  double noise(int a, int b) const {
    return gate_ * std::sqrt(double(frame_.variance[std::size_t(a)]) + frame_.variance[std::size_t(b)]);
  }
  bool similar_tops(int a, int b) const {
    const double d = std::max(walk_.distance(a), walk_.distance(b));
    return std::abs(double(frame_.height[std::size_t(a)]) - frame_.height[std::size_t(b)]) <=
           d * spacing_ + noise(a, b);
  }

  // Whether every cell on the line from a's returns to b's, but a's and b's, is unknown, could hold
  // the surface from a's height to b's, and that surface there is out of sight.
  bool hidden_between(int a, int b, double nearest) const {
    const Eigen::Vector2d pa = walk_.returns(a), pb = walk_.returns(b);
    const double ha = frame_.height[std::size_t(a)], hb = frame_.height[std::size_t(b)];
    const double below = noise(a, b);
    const std::int32_t ca = component_[std::size_t(a)], cb = component_[std::size_t(b)];
    gap_.clear();
    bool ok = true;
    const bool whole = for_cells(pa, pb, [&](int cx, int cy, double t) {
      const int j = frame_.grid.index(cx, cy);
      if (component_[std::size_t(j)] == ca || component_[std::size_t(j)] == cb) return true;
      const double z = ha + (hb - ha) * t;
      ok = std::isnan(frame_.height[std::size_t(j)]) && !crossed_around(cx, cy, z - below, ca, cb);
      if (ok) gap_.push_back({j, z});
      return ok;
    });
    if (!ok || !whole || gap_.empty()) return false;
    for (const auto& [j, z] : gap_)
      if (!out_of_sight(j, z, nearest, a, b)) return false;
    return true;
  }

  // Whether rays crossed cell (cx, cy) below height z and no neighbour of it could hold a surface
  // that high either (each is known and none of components ca's and cb's, or was crossed below z
  // too): the straight line between two ends need not follow the surface that joins them, which
  // may pass a cell aside (a box's corner that the line cuts).
  bool crossed_around(int cx, int cy, double z, std::int32_t ca, std::int32_t cb) const {
    const Grid& grid = frame_.grid;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!grid.contains(cx + dx, cy + dy)) continue;
        const std::size_t k = std::size_t(grid.index(cx + dx, cy + dy));
        if (component_[k] >= 0 && (component_[k] == ca || component_[k] == cb)) return false;
        if (std::isnan(frame_.height[k]) && !(frame_.free_height[k] < z)) return false;
      }
    return true;
  }

  // Whether the point of height z over cell j's centre is hidden from the sensor by a known cell
  // nearer than `nearest` (m from the sensor) that stands above the line of sight to it by more
  // than the gate in σ of its own height and of the ends a and b, which carry the surface.
  bool out_of_sight(int j, double z, double nearest, int a, int b) const {
    const Grid& grid = frame_.grid;
    const Eigen::Vector2d target = grid.center(j) / grid.resolution - grid.origin.cast<double>();
    const Eigen::Vector3d& sensor = walk_.sensor();
    const double top = std::min(z, sensor.z());
    const double ends = double(frame_.variance[std::size_t(a)]) + frame_.variance[std::size_t(b)];
    bool hidden = false;
    for_cells(target, walk_.sensor_local(), [&](int cx, int cy, double t) {
      const std::size_t k = std::size_t(grid.index(cx, cy));
      const double h = frame_.height[k];
      if (std::isnan(h) || int(k) == j || walk_.distance(int(k)) >= nearest) return true;
      const double line = top + (sensor.z() - top) * t;  // the line of sight's height here
      hidden = h - line > gate_ * std::sqrt(frame_.variance[k] + ends);
      return !hidden;
    });
    return hidden;
  }

  // Visits the cells that the segment from p to q (local cell units) crosses, p's first, with the
  // fraction of the way at which it enters each, until `visit` returns false or q's cell is done.
  // Returns whether q's cell was visited (a cell outside the grid ends the walk short of it).
  template <class Visit>
  bool for_cells(const Eigen::Vector2d& p, const Eigen::Vector2d& q, Visit visit) const {
    const Grid& grid = frame_.grid;
    const Eigen::Vector2d d = q - p;
    int cx = int(std::floor(p.x())), cy = int(std::floor(p.y()));
    const int qx = int(std::floor(q.x())), qy = int(std::floor(q.y()));
    const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double dtx = d.x() != 0 ? 1 / std::abs(d.x()) : inf, dty = d.y() != 0 ? 1 / std::abs(d.y()) : inf;
    double tx = d.x() != 0 ? (d.x() > 0 ? cx + 1 - p.x() : p.x() - cx) * dtx : inf;
    double ty = d.y() != 0 ? (d.y() > 0 ? cy + 1 - p.y() : p.y() - cy) * dty : inf;
    double t = 0;
    for (int steps = 0; steps < 4 * grid.size; ++steps) {
      if (!grid.contains(cx, cy) || !visit(cx, cy, t)) return false;
      if (cx == qx && cy == qy) return true;
      if (tx < ty) {
        cx += step_x, t = tx, tx += dtx;
      } else {
        cy += step_y, t = ty, ty += dty;
      }
      if (t > 1) return false;
    }
    return false;
  }

  const FrameLayers& frame_;
  const RingGapWalk& walk_;
  double spacing_, gate_;
  std::vector<std::int32_t>& parent_;
  GapLinks& links_;
  std::vector<std::int32_t> component_;  // root of each member cell's component, -1 elsewhere
  Bearings bearings_;                    // of the components
  std::vector<Part> parts_;
  mutable std::vector<std::pair<int, double>> gap_;
};

}  // namespace

std::vector<std::int32_t> join_across_gaps(const FrameLayers& frame, double spacing, double gate, double step_ratio,
                                           int min_cells, std::vector<std::int32_t>& label, GapLinks* links) {
  GapLinks none;
  GapLinks& joined = links ? *links : none;
  joined.clear();
  const std::size_t cells = label.size();
  // Only the members' entries of `parent` are read: the clusters' roots are their own parents.
  const std::vector<std::int32_t> members = labelled_cells(label);
  std::vector<std::int32_t> parent(cells);
  for (const std::int32_t i : members) parent[std::size_t(i)] = label[std::size_t(i)];
  const RingGapWalk walk(frame, spacing, gate, label);
  if (spacing > 0) {
    const Bearings bearings(walk, label, members);
    std::vector<int> reached;
    for (const std::int32_t i : members) {
      // One cell at i's distance: how far a face's outermost returns may lie inside its ends.
      const double slack = frame.grid.resolution / walk.distance(i);
      walk.partners(i, [&](int j) {
        return bearings.within(label[std::size_t(i)], label[std::size_t(j)], slack) &&
               one_surface(frame.height, frame.ground, i, j, step_ratio);
      }, reached);
      for (const int j : reached) {
        link_cells(parent, i, j);
        joined.emplace_back(i, j);
      }
    }
  }
  // Across shadows, between the clusters that the ring gaps made.
  ShadowJoins(frame, walk, spacing, gate, members, parent, joined).link_all();
  return label_members(parent, members, cells, min_cells, label);
}

}  // namespace relief
