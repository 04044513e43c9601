// Negative obstacles and trenches (paper section 3.4).
//
// Discovery: the paper clusters cells without data. Cells without data are also the lidar's blind
// zone, the shadow behind anything tall, the gaps between rings and the map's edge, none of which
// is a hole. relief therefore only counts a cell as a hole when the data proves it: it was seen
// below the ground (class `below`), or a lidar ray crossed it without a return lower than the
// ground by `hole_depth` (the map's free_height layer). The band just past the near edge, which
// rays cross too shallowly to prove anything, joins the hole by growing towards the robot over
// unknown cells for as far as the line-of-sight geometry allows.
#include <algorithm>
#include <cmath>
#include <deque>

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
EdgeFit fit_edge(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& robot) {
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

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

void detect_holes(const FrameLayers& frame, const NegativeConfig& config, const RobotConfig& robot,
                  double hole_growth_margin, std::vector<NegativeObstacle>& negatives,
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

  // 1. Cells proven to be holes.
  std::vector<std::uint8_t> proven(cells, 0), hole(cells, 0);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < int(cells); ++i) {
    if (!searched(i)) continue;
    const bool seen_below = frame.cls[i] == CellClass::below;
    const bool crossed_below = frame.cls[i] == CellClass::unknown &&
                               frame.free_height[i] < frame.ground[i] - config.hole_depth;
    proven[i] = hole[i] = seen_below || crossed_below;
  }

  // 2. Grow towards the robot over unknown cells: a ray that grazes the near edge descends
  // hole_depth only after hole_depth * d / sensor_height, so that band is unproven but empty.
  std::vector<float> grown(cells, -1.f);  // path length from a proven cell
  std::deque<int> queue;
  for (int i = 0; i < int(cells); ++i)
    if (proven[i]) {
      grown[i] = 0;
      queue.push_back(i);
    }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    const int ix = i % n, iy = i / n;
    const double d_i = distance(i);
    const double reach = (config.hole_depth + hole_growth_margin) * d_i /
                             std::max(frame.sensor_height, 0.1) + res;
    for (int k = 0; k < 4; ++k) {
      const int jx = ix + kDx[k], jy = iy + kDy[k];
      if (!grid.contains(jx, jy)) continue;
      const int j = grid.index(jx, jy);
      if (hole[j] || frame.cls[j] != CellClass::unknown || !searched(j) || distance(j) >= d_i) continue;
      if (grown[i] + res > reach) continue;
      grown[j] = grown[i] + float(res);
      hole[j] = 1;
      queue.push_back(j);
    }
  }

  // 3. Connected holes; each with enough proven cells is one obstacle.
  std::vector<std::int32_t> label;
  const std::vector<std::int32_t> roots = cluster_cells(grid, hole, 1.5 * res, 1, label);
  for (const std::int32_t root : roots) {
    std::vector<int> members;
    int proven_count = 0;
    for (int i = root; i < int(cells); ++i)
      if (label[i] == root) {
        members.push_back(i);
        proven_count += proven[i];
      }
    if (proven_count < config.min_cells) continue;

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
          edge_points.push_back(c - 0.5 * res * u);
        } else {
          edge_points.push_back(frame.surface_end(j, u));
          base_sum += frame.height[j];
          ++base_count;
        }
      }
    }
    if (edge_points.size() < 2) continue;
    const EdgeFit edge = fit_edge(edge_points, frame.robot_xy);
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

    // What was seen below (P_N), and the deepest proof where nothing was.
    double below_sum = 0, deepest_free = 1e300;
    int below_count = 0;
    for (int i : members) {
      if (frame.cls[i] == CellClass::below) {
        below_sum += frame.height[i];
        ++below_count;
      } else if (frame.free_height[i] == frame.free_height[i]) {
        deepest_free = std::min(deepest_free, double(frame.free_height[i]));
      }
    }

    // Type confirmation (wider than the wheelbase): a far side at the base height within
    // max_trench_span beyond the edge, and a hole open at both ends within the detection area
    // (the robot cannot go around it), makes a trench.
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
      const auto open_end = [&](double end) {
        for (int i : members) {
          const double t = (grid.center(i) - hole_edge.center).dot(edge.along);
          if (std::abs(t - end) > 2 * res) continue;
          const int ix = i % n, iy = i / n;
          if (distance(i) >= config.detection_radius - 2 * res || ix == 0 || iy == 0 ||
              ix == n - 1 || iy == n - 1)
            return true;
        }
        return false;
      };
      const double half = 0.5 * hole_edge.width;
      if (far_count >= config.trench_min_cells && !far_edge.empty() && open_end(-half) &&
          open_end(half)) {
        is_trench = true;
        span = median(far_edge);
      }
    }

    if (is_trench) {
      Trench trench;
      trench.edge = hole_edge;
      trench.span = span;
      if (below_count) trench.depth = hole_edge.base_height - below_sum / below_count;
      trench.cells = int(members.size());
      trenches.push_back(trench);
    } else {
      NegativeObstacle negative;
      negative.edge = hole_edge;
      if (below_count) {
        negative.depth = hole_edge.base_height - below_sum / below_count;
      } else {
        negative.depth = hole_edge.base_height - deepest_free;
        negative.depth_is_lower_bound = true;
      }
      negative.cells = int(members.size());
      negatives.push_back(negative);
    }
  }
}

}  // namespace relief
