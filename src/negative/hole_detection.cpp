// Negative obstacles and trenches (paper section 3.4).
//
// Discovery: the paper clusters cells without data. Cells without data are also the lidar's blind
// zone, the shadow behind anything tall, the gaps between rings and the map's edge, none of which
// is a hole. relief therefore only counts a cell as a hole when the data proves it: it was seen
// below the ground (class `below`), or a lidar ray crossed it without a return lower than the
// ground by `hole_depth` (the map's free_height layer).
#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Eigenvalues>

#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

constexpr int kDx[4] = {1, -1, 0, 0};
constexpr int kDy[4] = {0, 0, 1, -1};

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

// The near edge is what the robot sees first: of the boundary points, keep the nearest in each
// bearing (bins one cell wide at the nearest point's range), then fit a line and drop points more
// than 1.5 cells off it (hole sides that face the robot further back), twice.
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
  EdgeFit fit = fit_line(front, robot);
  for (int pass = 0; pass < 2 && front.size() > 2; ++pass) {
    std::vector<Eigen::Vector2d> kept;
    for (const auto& p : front)
      if (std::abs((p - fit.centroid).dot(fit.normal)) <= 1.5 * resolution) kept.push_back(p);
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

}  // namespace

void detect_holes(const FrameLayers& frame, const NegativeConfig& config, const RobotConfig& robot,
                  std::vector<NegativeObstacle>& negatives,
                  std::vector<Trench>& trenches) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const std::size_t cells = std::size_t(n) * n;
  const double res = grid.resolution;
  const auto distance = [&](int i) { return (grid.center(i) - frame.robot_xy).norm(); };
  const auto searched = [&](int i) {
    const double d = distance(i);
    return d <= config.detection_radius && d >= config.blind_radius;
  };

  // 1. Cells proven to be holes, and the weaker evidence beside them: unknown cells that a ray
  // crossed below the ground by less than hole_depth. Those form the band just past the near
  // edge, which rays grazing the edge cross too shallowly to prove much; the gaps between rings
  // in front of a hole are crossed only above the ground and stay out.
  std::vector<std::uint8_t> proven(cells, 0), hole(cells, 0);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < int(cells); ++i) {
    if (!searched(i)) continue;
    const bool unknown = frame.cls[i] == CellClass::unknown;
    const float below_ground = frame.ground[i] - frame.free_height[i];  // NaN: never crossed
    proven[i] = frame.cls[i] == CellClass::below || (unknown && below_ground > config.hole_depth);
    hole[i] = proven[i] || (unknown && below_ground > config.edge_margin);
  }

  // 2. Connected holes; each with enough proven cells is one obstacle.
  std::vector<std::int32_t> label;
  const std::vector<std::int32_t> roots = cluster_cells(grid, hole, 1.5 * res, 1, label);
  std::vector<std::vector<int>> members_of(roots.size());
  std::vector<int> proven_of(roots.size(), 0);
  {
    std::vector<std::int32_t> slot(cells, -1);
    for (std::size_t k = 0; k < roots.size(); ++k) slot[roots[k]] = std::int32_t(k);
    for (int i = 0; i < int(cells); ++i)
      if (label[i] >= 0) {
        members_of[slot[label[i]]].push_back(i);
        proven_of[slot[label[i]]] += proven[i];
      }
  }
  for (std::size_t r = 0; r < roots.size(); ++r) {
    const std::int32_t root = roots[r];
    const std::vector<int>& members = members_of[r];
    if (proven_of[r] < config.min_cells) continue;

    // Near edge: boundaries between a hole cell and the cell on its robot side, facing the robot
    // (within 45 deg), placed where the near cell's surface ends.
    std::vector<Eigen::Vector2d> edge_points;
    double base_sum = 0;
    int base_count = 0;
    for (int i : members) {
      const Eigen::Vector2d c = grid.center(i);
      const Eigen::Vector2d ray = (c - frame.robot_xy).normalized();
      for (int k = 0; k < 4; ++k) {
        const int jx = i % n - kDx[k], jy = i / n - kDy[k];  // neighbour towards -u
        if (!grid.contains(jx, jy)) continue;
        const int j = grid.index(jx, jy);
        const Eigen::Vector2d u(kDx[k], kDy[k]);  // from the near cell into the hole
        if (label[j] == root || u.dot(ray) < std::sqrt(0.5)) continue;
        if (frame.cls[j] == CellClass::unknown) {
          // The near cell was crossed too shallowly to count. The deepest ray at the hole cell's
          // near side grazed the edge: it reached the ground D * d / h before that side.
          Eigen::Vector2d side = c - 0.5 * res * u;
          if (frame.free_height[i] == frame.free_height[i]) {
            const double depth = frame.ground[i] - frame.free_height[i];
            const double above = frame.base_height + frame.sensor_height - frame.ground[i];
            const double back = depth * (side - frame.robot_xy).norm() / std::max(above, 0.1);
            side -= std::clamp(back, 0.0, 2 * res) * u;
          }
          edge_points.push_back(side);
        } else {
          edge_points.push_back(frame.surface_end(j, u));
          base_sum += frame.height[j];
          ++base_count;
        }
      }
    }
    if (edge_points.size() < 2) continue;
    const EdgeFit edge = fit_edge(edge_points, frame.robot_xy, res);
    HoleEdge hole_edge;
    hole_edge.ends = {edge.centroid + edge.lo * edge.along, edge.centroid + edge.hi * edge.along};
    hole_edge.center = 0.5 * (hole_edge.ends[0] + hole_edge.ends[1]);  // C of eq. 9
    hole_edge.normal_yaw = std::atan2(edge.normal.y(), edge.normal.x());  // θ of eq. 9, world frame
    hole_edge.width = edge.hi - edge.lo;
    const Eigen::Vector2i base_cell = grid.cell_of(hole_edge.center);
    hole_edge.base_height =
        base_count ? base_sum / base_count
                   : (grid.contains(base_cell.x(), base_cell.y())
                          ? frame.ground[grid.index(base_cell.x(), base_cell.y())]
                          : frame.base_height);

    // What was seen below (P_N) and the deepest ray proof. The floor is the lowest surface seen
    // (cells within 5 cm of the 10th percentile: higher "below" cells are the far wall's hits
    // spilling into the hole). It counts as seen only if no ray proved free space under it;
    // otherwise what was seen is wall, and the depth is the lower bound the rays prove.
    std::vector<double> below;
    double deepest_free = 1e300;
    for (int i : members) {
      if (frame.cls[i] == CellClass::below) below.push_back(frame.height[i]);
      else if (frame.free_height[i] == frame.free_height[i])
        deepest_free = std::min(deepest_free, double(frame.free_height[i]));
    }
    std::optional<double> floor;
    double lowest_seen = 1e300;
    if (!below.empty()) {
      std::sort(below.begin(), below.end());
      lowest_seen = below.front();
      const double reference = below[below.size() / 10] + 0.05;
      double sum = 0;
      int count = 0;
      for (double h : below)
        if (h <= reference) sum += h, ++count;
      if (count >= config.min_cells && sum / count <= deepest_free + config.edge_margin) floor = sum / count;
    }

    // Type confirmation (wider than the wheelbase): a far side at the base height within
    // max_trench_span beyond the edge makes a trench, unless the hole visibly ends at both of its
    // sides (a pit the robot can drive around).
    bool is_trench = false;
    double span = 0;
    if (hole_edge.width > robot.wheelbase) {
      std::vector<double> far_edge;
      int far_count = 0;
      for (int i = 0; i < int(cells); ++i) {
        if (frame.cls[i] == CellClass::unknown || label[i] == root) continue;
        const Eigen::Vector2d c = grid.center(i);
        const double s = (c - hole_edge.center).dot(edge.normal);
        const double t = (c - hole_edge.center).dot(edge.along);
        if (s <= res || s > config.max_trench_span + res || std::abs(t) > 0.5 * hole_edge.width) continue;
        if (std::abs(frame.height[i] - hole_edge.base_height) > config.th_height) continue;
        ++far_count;  // P_T
        for (int k = 0; k < 4; ++k) {
          const int jx = i % n + kDx[k], jy = i / n + kDy[k];
          if (!grid.contains(jx, jy) || label[grid.index(jx, jy)] != root) continue;
          const Eigen::Vector2d u(kDx[k], kDy[k]);  // from the far cell back into the hole
          if (u.dot(edge.normal) > -std::sqrt(0.5)) continue;
          far_edge.push_back((frame.surface_end(i, u) - hole_edge.center).dot(edge.normal));
        }
      }
      // The hole's extent along the edge, and across it up to where a trench's far side may be.
      double t_lo = 1e300, t_hi = -1e300, s_hi = res;
      for (int i : members) {
        const Eigen::Vector2d d = grid.center(i) - hole_edge.center;
        t_lo = std::min(t_lo, d.dot(edge.along));
        t_hi = std::max(t_hi, d.dot(edge.along));
        s_hi = std::max(s_hi, std::min(d.dot(edge.normal), config.max_trench_span));
      }
      // A pit visibly ends at its sides: just beyond each end of the hole, most cells are ground
      // at the base height. A trench runs on into the distance, the map's edge or unseen space.
      const auto closed_end = [&](double end, double outward) {
        int strip = 0, ground = 0;
        for (int i = 0; i < int(cells); ++i) {
          const Eigen::Vector2d d = grid.center(i) - hole_edge.center;
          const double beyond = outward * (d.dot(edge.along) - end), across = d.dot(edge.normal);
          if (beyond <= res || beyond > 4 * res || across < 0 || across > s_hi) continue;
          ++strip;
          ground += label[i] != root && frame.cls[i] != CellClass::unknown &&
                    std::abs(frame.height[i] - hole_edge.base_height) <= config.th_height;
        }
        return strip > 0 && 2 * ground >= strip;
      };
      if (far_count >= config.trench_min_cells && !far_edge.empty() &&
          !(closed_end(t_lo, -1) && closed_end(t_hi, 1))) {
        is_trench = true;
        span = median(far_edge);
      }
    }

    if (is_trench) {
      Trench trench;
      trench.edge = hole_edge;
      trench.span = span;
      if (floor) trench.depth = hole_edge.base_height - *floor;
      trench.cells = int(members.size());
      trenches.push_back(trench);
    } else {
      NegativeObstacle negative;
      negative.edge = hole_edge;
      negative.depth = hole_edge.base_height - (floor ? *floor : std::min(deepest_free, lowest_seen));
      negative.depth_is_lower_bound = !floor;
      negative.cells = int(members.size());
      negatives.push_back(negative);
    }
  }
}

}  // namespace relief
