// Negative obstacles and trenches (paper section 3.4), as four steps: discover the hole cells,
// find the near edge (eq. 9), measure the depth, confirm the type.
//
// Discovery: the paper clusters cells without data. Cells without data are also the lidar's blind
// zone, the shadow behind anything tall, the gaps between rings and the map's edge, none of which
// is a hole. relief therefore only counts a cell as a hole when the data proves it: it was seen
// below the ground (class `below`), or a lidar ray crossed it without a return lower than the
// ground by `hole_depth` (the map's free_height layer).
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <Eigen/Eigenvalues>

#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

constexpr int kDx[4] = {1, -1, 0, 0};
constexpr int kDy[4] = {0, 0, 1, -1};

// Hole cells join their eight neighbours and no farther: 1.5 cells reaches the diagonal one.
constexpr double kJoinCells = 1.5;
// A cell boundary belongs to the near edge when it faces the robot within 45°: cos 45°. More
// oblique boundaries are the hole's sides, seen along their length.
constexpr double kFacingCos = 0.70710678118654752;
// Edge points farther than this (cells) from the fitted line are hole sides further back: a
// straight edge quantised to cells lies within half a cell of its line, and the sub-cell
// surface end moves a point by up to one more cell. Two rounds of removal settle it.
constexpr double kEdgeBandCells = 1.5;
constexpr int kEdgeFitRounds = 2;
// A candidate line for the near edge is fitted to this many consecutive front points (in bearing
// order): the fewest that give a line its direction across cell quantisation.
constexpr int kCandidatePoints = 5;
// A grazing ray's crossing is moved back along the line of sight by at most two cells: beyond
// that the near cell would have been crossed deeply enough to count itself.
constexpr double kGrazeBackCells = 2;
// Floor of the sensor's height over a far cell in that projection (m), so that ground seen from
// (nearly) level never divides by zero.
constexpr double kMinSensorAbove = 0.1;
// The floor is the lowest surface seen: the "below" cells within kFloorBand of the
// kFloorPercentile-th lowest. Higher ones are the far wall's hits spilling into the hole; 5 cm is
// the floor's own spread under 2 cm range noise (2.5 σ).
constexpr double kFloorPercentile = 0.1;
constexpr double kFloorBand = 0.05;  // m
// A pit visibly ends at its side when, in a strip up to four cells beyond that end, at least half
// the cells are ground at the base height: one cell is a ring's worth of ground at range, four
// are enough to outvote a stray return.
constexpr double kEndStripCells = 4;

struct EdgeFit {
  Eigen::Vector2d centroid, along, normal;
  double lo = 0, hi = 0;
};

// The edge line through boundary points: principal axis of their scatter; its ends are the
// extreme projections (v1, v2 of eq. 9), its normal points away from the robot.
EdgeFit fit_line(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& robot) {
  EdgeFit fit;
  fit.centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) fit.centroid += p;
  fit.centroid /= double(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : points) scatter += (p - fit.centroid) * (p - fit.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  fit.along = eig.eigenvectors().col(1);
  Eigen::Vector2d to_edge = fit.centroid - robot;
  if (scatter.trace() < 1e-12) fit.along = Eigen::Vector2d(-to_edge.y(), to_edge.x()).normalized();
  fit.normal = Eigen::Vector2d(-fit.along.y(), fit.along.x());
  if (fit.normal.dot(to_edge) < 0) fit.normal = -fit.normal;
  fit.lo = 1e300;
  fit.hi = -1e300;
  for (const auto& p : points) {
    const double s = (p - fit.centroid).dot(fit.along);
    fit.lo = std::min(fit.lo, s);
    fit.hi = std::max(fit.hi, s);
  }
  return fit;
}

bool on_line(const Eigen::Vector2d& p, const EdgeFit& line, double resolution) {
  return std::abs((p - line.centroid).dot(line.normal)) <= kEdgeBandCells * resolution;
}

// The points within the band of a line.
std::vector<Eigen::Vector2d> near_line(const std::vector<Eigen::Vector2d>& points, const EdgeFit& line,
                                       double resolution) {
  std::vector<Eigen::Vector2d> kept;
  for (const auto& p : points)
    if (on_line(p, line, resolution)) kept.push_back(p);
  return kept;
}

// The near edge is what the robot sees first: of the boundary points, keep the nearest in each
// bearing (bins one cell wide at the nearest point's range). A hole seen at its corner shows two
// sides in that front, and one least-squares line through both would lie along neither (the
// longer side, though fewer of its points face the robot, would win). So the line starts from
// the side that most front points lie on: each run of kCandidatePoints consecutive front points
// proposes its line, and the one with the most points within the band is kept (the first in
// bearing order on a tie). Then the line is refitted and points off it dropped (hole sides that
// face the robot further back).
EdgeFit fit_edge(std::vector<Eigen::Vector2d> points, const Eigen::Vector2d& robot, double resolution) {
  double nearest = 1e300;
  for (const auto& p : points) nearest = std::min(nearest, (p - robot).norm());
  const double bin = resolution / std::max(nearest, resolution);
  std::vector<std::pair<long, std::size_t>> by_bearing;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector2d d = points[k] - robot;
    by_bearing.emplace_back(long(std::floor(std::atan2(d.y(), d.x()) / bin)), k);
  }
  std::sort(by_bearing.begin(), by_bearing.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return (points[a.second] - robot).squaredNorm() < (points[b.second] - robot).squaredNorm();
  });
  std::vector<Eigen::Vector2d> front;
  for (std::size_t k = 0; k < by_bearing.size(); ++k)
    if (k == 0 || by_bearing[k].first != by_bearing[k - 1].first) front.push_back(points[by_bearing[k].second]);
  if (front.size() > std::size_t(kCandidatePoints)) {
    // Counted, not collected: only the winner's points are gathered.
    std::size_t best_count = 0;
    EdgeFit best;
    std::vector<Eigen::Vector2d> run(kCandidatePoints);
    for (std::size_t k = 0; k + kCandidatePoints <= front.size(); ++k) {
      std::copy_n(front.begin() + std::ptrdiff_t(k), kCandidatePoints, run.begin());
      const EdgeFit line = fit_line(run, robot);
      const auto count = std::size_t(
          std::count_if(front.begin(), front.end(), [&](const Eigen::Vector2d& p) { return on_line(p, line, resolution); }));
      if (count > best_count) best_count = count, best = line;
    }
    if (best_count >= 2) front = near_line(front, best, resolution);
  }
  EdgeFit fit = fit_line(front, robot);
  for (int round = 0; round < kEdgeFitRounds && front.size() > 2; ++round) {
    std::vector<Eigen::Vector2d> kept = near_line(front, fit, resolution);
    if (kept.size() < 2 || kept.size() == front.size()) break;
    front.swap(kept);
    fit = fit_line(front, robot);
  }
  return fit;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

bool known(float v) { return v == v; }

// Step 1 output: which cells are holes, and their connected groups.
struct Holes {
  std::vector<std::uint8_t> proven;  // seen below the ground, or crossed hole_depth below it
  std::vector<std::int32_t> label;   // cluster root of each hole cell, -1 elsewhere
  struct Group {
    std::int32_t root = 0;
    std::vector<int> members;
    int proven = 0;
  };
  std::vector<Group> groups;
};

// 1. Discovery. Cells proven to be holes, and the weaker evidence beside them: unknown cells that
// a ray crossed below the ground by less than hole_depth. Those form the band just past the near
// edge, which rays grazing the edge cross too shallowly to prove much; the gaps between rings in
// front of a hole are crossed only above the ground and stay out. Connected holes are grouped.
Holes discover(const FrameLayers& frame, const NegativeConfig& config) {
  const Grid& grid = frame.grid;
  const std::size_t cells = std::size_t(grid.size) * grid.size;
  const auto searched = [&](int i) {
    const double d = (grid.center(i) - frame.robot_xy).norm();
    return d <= config.detection_radius && d >= config.blind_radius;
  };
  Holes holes;
  holes.proven.resize(cells);
  std::vector<std::uint8_t> hole(cells);
  const CellClass* cls = frame.cls.data();
  const float *ground = frame.ground.data(), *crossing = frame.crossing();
  std::uint8_t *proven_out = holes.proven.data(), *hole_out = hole.data();
  const double hole_depth = config.hole_depth, edge_margin = config.edge_margin;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < int(cells); ++i) {
    const bool unknown = cls[i] == CellClass::unknown;
    const bool proven = cls[i] == CellClass::below || frame.rays_prove_hole(i, hole_depth);
    // The band joins by where the rays went (free_crossing, NaN: never crossed), as measured: a
    // proof's allowance for the pose's noise would move every edge into the hole by it (0.15-0.22 m
    // under 2 cm / 0.2°, docs/evaluation.md), and no cell joins a hole that proofs do not make.
    bool candidate = proven || (unknown && ground[i] - crossing[i] > edge_margin);
    // The distance last: most cells are no candidate at all.
    if (candidate && !searched(i)) candidate = false;
    hole_out[i] = candidate;
    proven_out[i] = proven && candidate;
  }
  const std::vector<std::int32_t> members = member_cells(hole);
  const std::vector<std::int32_t> roots =
      cluster_members(grid, hole, members, kJoinCells * grid.resolution, 1, holes.label);
  holes.groups.resize(roots.size());
  for (std::size_t k = 0; k < roots.size(); ++k) holes.groups[k].root = roots[k];
  for (const std::int32_t i : members) {
    const std::int32_t root = holes.label[std::size_t(i)];
    if (root < 0) continue;
    Holes::Group& group = holes.groups[std::size_t(std::lower_bound(roots.begin(), roots.end(), root) - roots.begin())];
    group.members.push_back(i);
    group.proven += holes.proven[std::size_t(i)];
  }
  return holes;
}

// 2. Edge (eq. 9). Boundaries between a hole cell and the cell on its robot side, facing the
// robot, placed where the near cell's surface ends; the base height is the mean height of those
// near cells.
std::optional<std::pair<HoleEdge, EdgeFit>> near_edge(const FrameLayers& frame, const Holes& holes,
                                                      const Holes::Group& group) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const double res = grid.resolution;
  std::vector<Eigen::Vector2d> edge_points;
  std::vector<double> near_height;  // per edge point: its near cell's height, NaN where unknown
  for (int i : group.members) {
    const Eigen::Vector2d c = grid.center(i);
    const Eigen::Vector2d ray = (c - frame.robot_xy).normalized();
    for (int k = 0; k < 4; ++k) {
      const int jx = i % n - kDx[k], jy = i / n - kDy[k];  // neighbour towards -u
      if (!grid.contains(jx, jy)) continue;
      const int j = grid.index(jx, jy);
      const Eigen::Vector2d u(kDx[k], kDy[k]);  // from the near cell into the hole
      if (holes.label[j] == group.root || u.dot(ray) < kFacingCos) continue;
      if (frame.cls[j] == CellClass::unknown) {
        // The near cell was crossed too shallowly to count. The deepest ray at the hole cell's
        // near side grazed the edge: it reached the ground D * d / h before that side.
        // Where the ray went, as measured (free_crossing), as the band is joined.
        Eigen::Vector2d side = c - 0.5 * res * u;
        if (const float crossed = frame.crossing()[i]; known(crossed)) {
          const double depth = frame.ground[i] - crossed;
          const double above = frame.base_height + frame.sensor_height - frame.ground[i];
          const double back = depth * (side - frame.robot_xy).norm() / std::max(above, kMinSensorAbove);
          side -= std::clamp(back, 0.0, kGrazeBackCells * res) * u;
        }
        edge_points.push_back(side);
        near_height.push_back(NAN);
      } else {
        edge_points.push_back(frame.surface_end(j, u));
        near_height.push_back(frame.height[j]);
      }
    }
  }
  if (edge_points.size() < 2) return std::nullopt;
  const EdgeFit fit = fit_edge(edge_points, frame.robot_xy, res);
  HoleEdge edge;
  edge.ends = {fit.centroid + fit.lo * fit.along, fit.centroid + fit.hi * fit.along};
  edge.center = 0.5 * (edge.ends[0] + edge.ends[1]);             // C of eq. 9
  edge.normal_yaw = std::atan2(fit.normal.y(), fit.normal.x());  // θ of eq. 9, world frame
  edge.width = fit.hi - fit.lo;
  // The base height is measured on the near cells of the fitted edge only: those of the hole's
  // other sides lie elsewhere, lower on a slope that falls away (a pit seen at its corner on a
  // downhill slope had its base 5 cm low from them).
  double base_sum = 0;
  int base_count = 0;
  for (std::size_t k = 0; k < edge_points.size(); ++k) {
    const Eigen::Vector2d d = edge_points[k] - fit.centroid;
    const double s = d.dot(fit.along);
    if (std::isnan(near_height[k]) || std::abs(d.dot(fit.normal)) > kEdgeBandCells * res || s < fit.lo - res ||
        s > fit.hi + res)
      continue;
    base_sum += near_height[k];
    ++base_count;
  }
  const Eigen::Vector2i base_cell = grid.cell_of(edge.center);
  edge.base_height = base_count ? base_sum / base_count
                                : (grid.contains(base_cell.x(), base_cell.y())
                                       ? frame.ground[grid.index(base_cell.x(), base_cell.y())]
                                       : frame.base_height);
  return std::pair{edge, fit};
}

struct Depth {
  std::optional<double> floor;  // how far the floor lies below the ground, when it was seen
  double bound = -1e300;        // how far below the ground the hole is proven to reach
};

// 3. Depth. What was seen below (P_N) and the deepest ray proof, each measured down from the
// ground level over its own cell: a hole in a slope is as deep at its far side as at its edge,
// and measured from the edge's base height alone a floor that falls with a downhill slope would
// come out deeper by the fall across the hole. Two levels say where the ground is: the ground
// model's plane there, and the edge's measured base height carried along that plane's fall. The
// plane's own level can be too high where an obstacle hides the road beside a hole (a car by
// its kerb: the road in the slot would be a hole); the base height, from a few rim cells, can
// lie above the plane by their noise. The lower of the two is kept, so a depth is one that both
// support. The floor counts as seen only if no ray proved free space under it;
// otherwise what was seen is wall, and the depth is the lower bound the rays prove.
Depth depth_of(const FrameLayers& frame, const std::vector<int>& members, const HoleEdge& edge,
               const NegativeConfig& config) {
  const Grid& grid = frame.grid;
  const Eigen::Vector2i edge_cell = grid.cell_of(edge.center);
  const double edge_ground = grid.contains(edge_cell.x(), edge_cell.y())
                                 ? double(frame.ground[grid.index(edge_cell.x(), edge_cell.y())])
                                 : NAN;
  const auto level = [&](int i) {
    const double plane = frame.ground[i], fall = plane - edge_ground;
    if (!std::isfinite(fall)) return edge.base_height;
    return std::min(plane, edge.base_height + fall);
  };
  std::vector<double> below;  // depths below the ground, deepest first
  double deepest_free = -1e300;
  for (int i : members) {
    if (frame.cls[i] == CellClass::below) below.push_back(level(i) - frame.height[i]);
    else if (known(frame.free_height[i])) deepest_free = std::max(deepest_free, level(i) - frame.free_height[i]);
  }
  Depth depth;
  if (below.empty()) {
    depth.bound = deepest_free;
    return depth;
  }
  std::sort(below.begin(), below.end(), std::greater<>());
  const double reference = below[std::size_t(double(below.size()) * kFloorPercentile)] - kFloorBand;
  double sum = 0;
  int count = 0;
  for (double d : below)
    if (d >= reference) sum += d, ++count;
  if (count >= config.min_cells && sum / count >= deepest_free - config.edge_margin) depth.floor = sum / count;
  depth.bound = std::max(deepest_free, below.front());
  return depth;
}

// Calls visit(i), in index order, for every cell whose centre may lie at offsets s along
// fit.normal in [s0, s1] and t along fit.along in [t0, t1] from `origin`: the cells of the
// rectangle's bounding box and one more on each side. The caller tests each cell itself; this
// only spares it the rest of the map.
template <class Visit>
void for_cells_near(const Grid& grid, const Eigen::Vector2d& origin, const EdgeFit& fit, double s0, double s1,
                    double t0, double t1, Visit&& visit) {
  Eigen::Vector2d lo = origin, hi = origin;
  for (const double s : {s0, s1})
    for (const double t : {t0, t1}) {
      const Eigen::Vector2d corner = origin + s * fit.normal + t * fit.along;
      lo = lo.cwiseMin(corner);
      hi = hi.cwiseMax(corner);
    }
  // Local cells, clamped to the grid while still real numbers.
  const auto cell = [&](double v, int origin) {
    return int(std::clamp(std::floor(v / grid.resolution) - origin, -1.0, double(grid.size)));
  };
  const int x0 = std::max(0, cell(lo.x(), grid.origin.x()) - 1), y0 = std::max(0, cell(lo.y(), grid.origin.y()) - 1);
  const int x1 = std::min(grid.size - 1, cell(hi.x(), grid.origin.x()) + 1);
  const int y1 = std::min(grid.size - 1, cell(hi.y(), grid.origin.y()) + 1);
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) visit(grid.index(ix, iy));
}

// 4. Type confirmation, for holes wider than the wheelbase: a far side at the base height within
// max_trench_span beyond the edge (P_T, at least N cells) makes a trench, unless the hole visibly
// ends at both of its sides (a pit the robot can drive around). Returns the span of a trench: the
// median distance from the edge line to where the far cells' surface begins.
std::optional<double> trench_span(const FrameLayers& frame, const Holes& holes, const Holes::Group& group,
                                  const HoleEdge& edge, const EdgeFit& fit, const NegativeConfig& config,
                                  const RobotConfig& robot) {
  if (edge.width <= robot.wheelbase) return std::nullopt;
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const double res = grid.resolution;
  const auto is_member = [&](int i) { return holes.label[i] == group.root; };
  const auto at_base = [&](int i) { return std::abs(frame.height[i] - edge.base_height) <= config.th_height; };
  std::vector<double> far_edge;
  int far_count = 0;
  const double far_limit = config.max_trench_span + res, half_width = 0.5 * edge.width;
  for_cells_near(grid, edge.center, fit, res, far_limit, -half_width, half_width, [&](int i) {
    if (frame.cls[i] == CellClass::unknown || is_member(i)) return;
    const Eigen::Vector2d d = grid.center(i) - edge.center;
    const double s = d.dot(fit.normal), t = d.dot(fit.along);
    if (s <= res || s > far_limit || std::abs(t) > half_width) return;
    if (!at_base(i)) return;
    ++far_count;  // P_T
    for (int k = 0; k < 4; ++k) {
      const int jx = i % n + kDx[k], jy = i / n + kDy[k];
      if (!grid.contains(jx, jy) || !is_member(grid.index(jx, jy))) continue;
      const Eigen::Vector2d u(kDx[k], kDy[k]);  // from the far cell back into the hole
      if (u.dot(fit.normal) > -kFacingCos) continue;
      far_edge.push_back((frame.surface_end(i, u) - edge.center).dot(fit.normal));
    }
  });
  if (far_count < config.trench_min_cells || far_edge.empty()) return std::nullopt;
  // The hole's extent along the edge, and across it up to where a trench's far side may be.
  double t_lo = 1e300, t_hi = -1e300, s_hi = res;
  for (int i : group.members) {
    const Eigen::Vector2d d = grid.center(i) - edge.center;
    t_lo = std::min(t_lo, d.dot(fit.along));
    t_hi = std::max(t_hi, d.dot(fit.along));
    s_hi = std::max(s_hi, std::min(d.dot(fit.normal), config.max_trench_span));
  }
  // A pit visibly ends at its sides: just beyond each end of the hole, most cells are ground at
  // the base height. A trench runs on into the distance, the map's edge or unseen space.
  const auto closed_end = [&](double end, double outward) {
    int strip = 0, ground = 0;
    const double near_t = end + outward * res, far_t = end + outward * kEndStripCells * res;
    for_cells_near(grid, edge.center, fit, 0, s_hi, std::min(near_t, far_t), std::max(near_t, far_t), [&](int i) {
      const Eigen::Vector2d d = grid.center(i) - edge.center;
      const double beyond = outward * (d.dot(fit.along) - end), across = d.dot(fit.normal);
      if (beyond <= res || beyond > kEndStripCells * res || across < 0 || across > s_hi) return;
      ++strip;
      ground += !is_member(i) && frame.cls[i] != CellClass::unknown && at_base(i);
    });
    return strip > 0 && 2 * ground >= strip;
  };
  if (closed_end(t_lo, -1) && closed_end(t_hi, 1)) return std::nullopt;
  return median(far_edge);
}

}  // namespace

void detect_holes(const FrameLayers& frame, const NegativeConfig& config, const RobotConfig& robot,
                  std::vector<NegativeObstacle>& negatives, std::vector<Trench>& trenches, HoleCells* cells) {
  const Holes holes = discover(frame, config);
  for (const Holes::Group& group : holes.groups) {
    if (group.proven < config.min_cells) continue;
    const auto edge = near_edge(frame, holes, group);
    if (!edge) continue;
    const auto& [hole_edge, fit] = *edge;
    const Depth depth = depth_of(frame, group.members, hole_edge, config);
    if (const auto span = trench_span(frame, holes, group, hole_edge, fit, config, robot)) {
      Trench trench;
      trench.edge = hole_edge;
      trench.span = *span;
      if (depth.floor) trench.depth = *depth.floor;
      trench.cells = int(group.members.size());
      trenches.push_back(trench);
      if (cells) cells->trenches.push_back(group.members);
    } else {
      NegativeObstacle negative;
      negative.edge = hole_edge;
      negative.depth = depth.floor.value_or(depth.bound);
      negative.depth_is_lower_bound = !depth.floor;
      negative.cells = int(group.members.size());
      negatives.push_back(negative);
      if (cells) cells->negatives.push_back(group.members);
    }
  }
}

}  // namespace relief
