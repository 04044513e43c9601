// Ring gaps: the unknown cells between two returns of one surface that no lidar ring fell on
// (docs/algorithms.md, "Clustering"). On the host, after either backend's clustering, for both.
//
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
//    obstacle behind another shows beside it.
// A ray that crossed a gap cell below the lower of a's and b's surfaces (its free_height, beyond
// `gate` σ of them) proves the straight surface is not there: no join. Rays that passed above it
// prove nothing against it (they do cross such gaps: free space is traced up to
// mapper.free_grade over the ground). A known cell that is no obstacle (ground seen between two
// obstacles) ends the search.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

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

  // The member cells that member cell i reaches across ring gaps, nearest first. The walk runs out
  // from i's returns along the bearing from the sensor (Amanatides and Woo's grid walk); member
  // cells without a gap before them move the near end of the next gap along.
  void partners(int i, std::vector<int>& out) const {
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
        out.push_back(j);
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
  std::vector<Eigen::Vector2d> reference;  // unit, per root
  std::vector<double> lo, hi;              // rad about the reference

  Bearings(const RingGapWalk& walk, const std::vector<std::int32_t>& label)
      : reference(label.size()), lo(label.size(), 0), hi(label.size(), 0) {
    const Eigen::Vector2d& sensor = walk.sensor_local();
    for (std::size_t i = 0; i < label.size(); ++i)
      if (label[i] == std::int32_t(i)) reference[i] = (walk.returns(int(i)) - sensor).normalized();
    for (std::size_t i = 0; i < label.size(); ++i) {
      if (label[i] < 0) continue;
      const double angle = about(reference[std::size_t(label[i])], walk.returns(int(i)) - sensor);
      lo[std::size_t(label[i])] = std::min(lo[std::size_t(label[i])], angle);
      hi[std::size_t(label[i])] = std::max(hi[std::size_t(label[i])], angle);
    }
  }
  static double about(const Eigen::Vector2d& reference, const Eigen::Vector2d& v) {
    return std::atan2(reference.x() * v.y() - reference.y() * v.x(), reference.dot(v));
  }
  // Whether cluster b lies within the bearings of cluster a, `slack` rad allowed on either side.
  bool within(std::int32_t a, std::int32_t b, double slack) const {
    const double offset = about(reference[std::size_t(a)], reference[std::size_t(b)]);
    return lo[std::size_t(b)] + offset >= lo[std::size_t(a)] - slack &&
           hi[std::size_t(b)] + offset <= hi[std::size_t(a)] + slack;
  }
};

}  // namespace

std::vector<std::int32_t> join_ring_gaps(const FrameLayers& frame, double spacing, double gate,
                                         int min_cells, std::vector<std::int32_t>& label) {
  const std::size_t cells = label.size();
  std::vector<std::uint8_t> member(cells);
  std::vector<std::int32_t> parent(cells);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < cells; ++i)
    if ((member[i] = label[i] >= 0))
      parent[i] = label[i];  // the clusters' roots are their own parents
  if (spacing > 0) {
    const RingGapWalk walk(frame, spacing, gate, label);
    const Bearings bearings(walk, label);
    std::vector<int> reached;
    for (std::size_t i = 0; i < cells; ++i) {
      if (!member[i]) continue;
      walk.partners(int(i), reached);
      // One cell at i's distance: how far a face's outermost returns may lie inside its ends.
      const double slack = frame.grid.resolution / walk.distance(int(i));
      for (const int j : reached)
        if (label[j] != label[i] && bearings.within(label[i], label[j], slack))
          link_cells(parent, std::int32_t(i), j);
    }
  }
  return label_components(parent, member, min_cells, label);
}

}  // namespace relief
