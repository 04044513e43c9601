// Measurement update (paper eqs. 3-4) and movement update (eq. 5) of the elevation map.
//
// Order independence: a scan is first bucketed per cell by a counting sort, each cell's points are
// put in a canonical order (by value), and only then reduced. The map after a scan is therefore
// bit-identical whatever the thread count and whatever the order of the points.
#include "relief/mapper.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "map/pose_terms.hpp"
#include "relief/error.hpp"

namespace relief {

namespace {

struct CellPoint {
  float z, variance, dx, dy;
  auto key() const { return std::tie(z, variance, dx, dy); }
};

}  // namespace

PointMeasurement measure_point(const Eigen::Vector3d& p_sensor, const Pose& pose,
                               const SensorModel& sensor) {
  return PoseTerms(pose).measure(p_sensor, sensor);
}

struct Mapper::Scratch {
  std::vector<std::int32_t> cell;     // storage slot of each point, -1 when rejected
  std::vector<CellPoint> point;       // per point, then bucketed per cell
  std::vector<CellPoint> bucketed;
  std::vector<std::int32_t> start;    // counting-sort offsets, size cells + 1
  std::vector<std::int32_t> occupied; // slots touched by this scan
  std::vector<std::int32_t> trace;    // points whose rays are traced as free space

  void reserve(std::size_t points, std::size_t cells) {
    if (cell.size() < points) {
      cell.resize(points);
      point.resize(points);
      bucketed.resize(points);
      trace.reserve(points);
    }
    if (start.size() != cells + 1) {
      start.assign(cells + 1, 0);
      occupied.reserve(cells);
    }
  }
};

Mapper::Mapper(const Config& config, std::size_t reserve_points)
    : config_((validate(config), config)),
      map_(config.map.resolution, config.map.length, std::int64_t(config.map.max_cells)),
      scratch_(std::make_unique<Scratch>()) {
  scratch_->reserve(reserve_points, std::size_t(map_.size()) * map_.size());
}

Mapper::~Mapper() = default;
Mapper::Mapper(Mapper&&) noexcept = default;
Mapper& Mapper::operator=(Mapper&&) noexcept = default;

namespace detail {

void PoseHistory::check_stamp(const Pose& pose) const {
  if (has_last_ && pose.stamp < last_stamp_)
    throw Error("pose: stamp " + std::to_string(pose.stamp) + " s goes back in time (last " +
                std::to_string(last_stamp_) + " s)");
}

double PoseHistory::accept(const Pose& pose, double movement_update_period) {
  const Eigen::Vector3d position = pose.T_world_sensor.translation();
  last_stamp_ = pose.stamp;
  if (!has_last_) {
    has_last_ = true;
    last_position_ = position;
    last_movement_stamp_ = pose.stamp;
    return 0;
  }
  if (pose.stamp - last_movement_stamp_ < movement_update_period) return 0;
  // Eq. 5: variances grow by the displacement times the position covariance.
  const double growth = std::abs(position.x() - last_position_.x()) * pose.covariance(0, 0) +
                        std::abs(position.y() - last_position_.y()) * pose.covariance(1, 1);
  last_position_ = position;
  last_movement_stamp_ = pose.stamp;
  return growth;
}

}  // namespace detail

void Mapper::movement_update(const Pose& pose) {
  // Eq. 5: heights stay, variances grow.
  const double growth = history_.accept(pose, config_.mapper.movement_update_period);
  if (growth <= 0) return;
  float* variance = map_.raw(Layer::variance);
  const float cap = float(config_.mapper.max_variance);
  const std::int64_t n = std::int64_t(map_.size()) * map_.size();
#pragma omp parallel for schedule(static)
  for (std::int64_t s = 0; s < n; ++s)
    if (variance[s] == variance[s]) variance[s] = std::min(cap, variance[s] + float(growth));
}

IntegrateStats Mapper::integrate(const PointCloudView& cloud, const Pose& pose) {
  validate(pose);
  history_.check_stamp(pose);
  if (cloud.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw Error("Mapper::integrate: a scan of " + std::to_string(cloud.size()) +
                " points exceeds the 2^31 - 1 that the per-point indices address");
  IntegrateStats stats;
  stats.points_in = std::int64_t(cloud.size());
  // Recentring first: it is the last check that can refuse the pose (a position beyond the
  // addressable range), and it must refuse it before eq. 5 touches a variance. The order does
  // not change the result: the cells that leave are cleared, and eq. 5 skips unknown cells.
  stats.cells_cleared = map_.move_to(pose.T_world_sensor.translation().head<2>());
  movement_update(pose);

  Scratch& s = *scratch_;
  const int n = map_.size();
  const std::size_t cells = std::size_t(n) * n;
  s.reserve(cloud.size(), cells);
  const PoseTerms terms(pose);
  const SensorModel& sensor = config_.sensor;
  const double res = map_.resolution();
  const double min_r2 = sensor.min_range * sensor.min_range;
  const double max_r2 = sensor.max_range * sensor.max_range;
  const double base_z = pose.T_world_sensor.translation().z() - config_.robot.sensor_height;
  const double trace_below = base_z - config_.mapper.free_margin;
  const Eigen::Vector2i origin = map_.origin_index();

  // Pass 1, per point: eq. 3 and 4, and the cell it falls in.
  std::int64_t nonfinite = 0, out_of_range = 0, outside = 0;
  const std::int64_t count = std::int64_t(cloud.size());
#pragma omp parallel for schedule(static) reduction(+ : nonfinite, out_of_range, outside)
  for (std::int64_t i = 0; i < count; ++i) {
    s.cell[i] = -1;
    const Eigen::Vector3d p = cloud[std::size_t(i)].cast<double>();
    if (!p.allFinite()) {
      ++nonfinite;
      continue;
    }
    const double r2 = p.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) {
      ++out_of_range;
      continue;
    }
    const Eigen::Vector3d w = terms.rotation * p + terms.translation;
    const double gx = std::floor(w.x() / res), gy = std::floor(w.y() / res);
    const double ix = gx - origin.x(), iy = gy - origin.y();
    if (ix < 0 || iy < 0 || ix >= n || iy >= n) {
      ++outside;
      continue;
    }
    const PointMeasurement m = terms.measure(p, sensor);
    s.cell[i] = std::int32_t(map_.slot(int(ix), int(iy)));
    s.point[i] = {float(m.height), float(m.variance), float(w.x() - (gx + 0.5) * res),
                  float(w.y() - (gy + 0.5) * res)};
  }
  stats.rejected_nonfinite = nonfinite;
  stats.rejected_range = out_of_range;
  stats.rejected_outside = outside;

  // Pass 2: counting sort by cell (serial, O(points + cells)).
  std::fill(s.start.begin(), s.start.end(), 0);
  s.occupied.clear();
  s.trace.clear();
  for (std::int64_t i = 0; i < count; ++i) {
    if (s.cell[i] < 0) continue;
    if (s.start[s.cell[i] + 1]++ == 0) s.occupied.push_back(s.cell[i]);
    if (s.point[i].z < trace_below) s.trace.push_back(std::int32_t(i));
  }
  stats.points_used = count - nonfinite - out_of_range - outside;
  for (std::size_t c = 0; c < cells; ++c) s.start[c + 1] += s.start[c];
  for (std::int64_t i = 0; i < count; ++i)
    if (s.cell[i] >= 0) s.bucketed[s.start[s.cell[i]]++] = s.point[i];
  // start[c] now holds the end of bucket c; the bucket begins at the previous cell's end.
  std::sort(s.occupied.begin(), s.occupied.end());

  // Pass 3, per cell: the scan's top-surface estimate, then a gated 1-D Kalman fusion.
  float* height = map_.raw(Layer::height);
  float* variance = map_.raw(Layer::variance);
  float* offset_x = map_.raw(Layer::offset_x);
  float* offset_y = map_.raw(Layer::offset_y);
  const double gate2 = config_.mapper.mahalanobis_gate * config_.mapper.mahalanobis_gate;
  const double band = config_.mapper.top_band_sigmas;
  const double min_var = config_.mapper.min_variance, max_var = config_.mapper.max_variance;
  std::int64_t fused = 0, reset = 0, ignored = 0;
  const std::int64_t occupied = std::int64_t(s.occupied.size());
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : fused, reset, ignored)
  for (std::int64_t k = 0; k < occupied; ++k) {
    const std::int32_t c = s.occupied[k];
    CellPoint* begin = s.bucketed.data() + (c == 0 ? 0 : s.start[c - 1]);
    CellPoint* end = s.bucketed.data() + s.start[c];
    std::sort(begin, end, [](const CellPoint& a, const CellPoint& b) { return a.key() < b.key(); });
    // The top surface wins within a scan: points far below the highest one are box sides or
    // ground beside an edge, not this cell's surface.
    const double z_top = (end - 1)->z;
    double w_sum = 0, z_sum = 0, dx_sum = 0, dy_sum = 0;
    for (const CellPoint* p = begin; p != end; ++p) {
      if (p->z < z_top - band * std::sqrt(double(p->variance))) continue;
      const double w = 1.0 / std::max(double(p->variance), 1e-12);
      w_sum += w;
      z_sum += w * p->z;
      dx_sum += w * p->dx;
      dy_sum += w * p->dy;
    }
    // Fusing N Gaussian measurements at once: inverse-variance weighted mean, variance 1/Σw.
    const double h_m = z_sum / w_sum, var_m = std::max(1.0 / w_sum, min_var);
    const double dx_m = dx_sum / w_sum, dy_m = dy_sum / w_sum;
    const double h = height[c], var = variance[c];
    const auto assign = [&](double new_h, double new_var, double new_dx, double new_dy) {
      height[c] = float(new_h);
      variance[c] = float(std::clamp(new_var, min_var, max_var));
      offset_x[c] = float(new_dx);
      offset_y[c] = float(new_dy);
    };
    if (h != h) {
      assign(h_m, var_m, dx_m, dy_m);
      ++reset;
      continue;
    }
    const double d2 = (h_m - h) * (h_m - h) / (var + var_m);
    if (d2 <= gate2) {
      const double gain = var / (var + var_m);  // 1-D Kalman update
      assign(h + gain * (h_m - h), var * var_m / (var + var_m), offset_x[c] + gain * (dx_m - offset_x[c]),
             offset_y[c] + gain * (dy_m - offset_y[c]));
      ++fused;
    } else if (h_m > h) {
      // A surface above the estimate (an obstacle appeared, or the top of one came into view)
      // replaces it at once.
      assign(h_m, var_m, dx_m, dy_m);
      ++reset;
    } else {
      // A surface below a confident estimate: the side of what stands here. Ignored, counted.
      ++ignored;
    }
  }
  stats.cells_fused = fused;
  stats.cells_reset = reset;
  stats.cells_ignored_below = ignored;

  // Pass 4: rays that end below the base height prove free space above their path. Each cell a
  // ray crosses below `trace_below` keeps the lowest such crossing height (a min, so the order
  // of rays does not matter). Only rays ending below the base are traced, which on level ground
  // is a small fraction of a scan.
  float* free_height = map_.raw(Layer::free_height);
  const Eigen::Vector3d sensor_w = terms.translation;
  for (const std::int32_t i : s.trace) {
    const Eigen::Vector3d p = cloud[std::size_t(i)].cast<double>();
    const Eigen::Vector3d end_w = terms.rotation * p + terms.translation;
    // Walk the cells from the end point back to the sensor (Amanatides & Woo traversal).
    const Eigen::Vector2d a = end_w.head<2>() / res - origin.cast<double>();
    const Eigen::Vector2d d = (sensor_w.head<2>() - end_w.head<2>()) / res;
    int cx = int(std::floor(a.x())), cy = int(std::floor(a.y()));
    const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double dt_x = d.x() != 0 ? std::abs(1.0 / d.x()) : inf;
    const double dt_y = d.y() != 0 ? std::abs(1.0 / d.y()) : inf;
    double t_x = d.x() != 0 ? ((d.x() > 0 ? cx + 1 - a.x() : a.x() - cx) * dt_x) : inf;
    double t_y = d.y() != 0 ? ((d.y() > 0 ? cy + 1 - a.y() : a.y() - cy) * dt_y) : inf;
    const double z0 = end_w.z(), dz = sensor_w.z() - end_w.z();
    ++stats.rays_traced;
    for (double t_enter = std::min(t_x, t_y); t_enter < 1.0;) {
      if (t_x < t_y) {
        cx += step_x;
        t_x += dt_x;
      } else {
        cy += step_y;
        t_y += dt_y;
      }
      if (z0 + dz * t_enter >= trace_below) break;
      if (cx < 0 || cy < 0 || cx >= n || cy >= n) break;
      const double t_exit = std::min({t_x, t_y, 1.0});
      const std::size_t slot = map_.slot(cx, cy);
      const float crossing = float(z0 + dz * t_exit);  // highest point of the ray in this cell
      if (!(free_height[slot] <= crossing)) free_height[slot] = crossing;
      t_enter = t_exit;
    }
  }
  return stats;
}

}  // namespace relief
