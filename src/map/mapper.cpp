// Measurement update (paper eqs. 3-4) and movement update (eq. 5) of the elevation map.
//
// Order independence: a scan is first bucketed per cell by a counting sort, each cell's points are
// put in a canonical order (by value), and only then reduced. The map after a scan is therefore
// bit-identical whatever the thread count and whatever the order of the points.
#include "relief/mapper.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "map/cell_fusion.hpp"
#include "map/point_measure.hpp"
#include "map/pose_terms.hpp"
#include "map/ray_walk.hpp"
#include "parallel/thread_scope.hpp"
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
  measure::real P[measure::P_COUNT] = {};
  measure::write_measure_terms(PoseTerms(pose), sensor, P);
  const double x = p_sensor.x(), y = p_sensor.y(), z = p_sensor.z();
  double wx, wy, wz;
  measure::measure_world(P, x, y, z, &wx, &wy, &wz);
  return {wz, measure::measure_variance(P, x, y, z, measure::measure_range2(x, y, z))};
}

struct Mapper::Scratch {
  std::vector<std::int32_t> cell;     // storage slot of each point, -1 when rejected
  std::vector<CellPoint> point;       // per point, then bucketed per cell
  std::vector<CellPoint> bucketed;
  std::vector<std::int32_t> start;    // counting-sort offsets, size cells + 1
  std::vector<std::int32_t> occupied; // slots touched by this scan
  std::vector<std::int32_t> seen_through;  // per slot: a ray passed clearly below its surface
  std::vector<float> tile_top;        // highest known surface per walk tile (ray_walk.cl)
  std::vector<float> tile_free;       // highest free-space proof per walk tile (ray_walk.cl)
  std::vector<float> sector_table;    // highest surface per azimuth sector and range (ray_walk.cl)
  std::vector<float> sector_free;     // highest free-space proof per azimuth sector and range bin

  void reserve(std::size_t points, std::size_t cells) {
    if (cell.size() < points) {
      cell.resize(points);
      point.resize(points);
      bucketed.resize(points);
    }
    if (start.size() != cells + 1) {
      start.assign(cells + 1, 0);
      occupied.reserve(cells);
      seen_through.assign(cells, 0);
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
  if (has_last_ && pose.stamp < last_stamp_) {
    // %.15g: every digit a stamp in seconds carries, and -1e300 as "-1e+300", not 300 digits.
    char text[128];
    std::snprintf(text, sizeof(text), "pose: stamp %.15g s goes back in time (last %.15g s)", pose.stamp, last_stamp_);
    throw Error(text);
  }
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
  const ThreadScope threads(config_.threads);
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
  map_.set_height_origin(map_.height_origin_near(pose.T_world_sensor.translation().z()));
  movement_update(pose);

  Scratch& s = *scratch_;
  const int n = map_.size();
  const std::size_t cells = std::size_t(n) * n;
  s.reserve(cloud.size(), cells);
  const PoseTerms terms(pose, map_.height_origin());  // every z below is from the height origin
  const SensorModel& sensor = config_.sensor;
  measure::real params[measure::P_COUNT] = {};  // the pose's terms of eq. 4, as the kernels get them
  measure::write_measure_terms(terms, sensor, params);
  const double res = map_.resolution();
  const double min_r2 = sensor.min_range * sensor.min_range;
  const double max_r2 = sensor.max_range * sensor.max_range;
  const double base_z = terms.translation.z() - config_.robot.sensor_height;
  const double trace_below = base_z - config_.mapper.free_margin;
  const Eigen::Vector2i origin = map_.origin_index();

  const bool has_body = !config_.robot.body.empty();
  const Eigen::AlignedBox3d body =
      has_body ? Eigen::AlignedBox3d(Eigen::Vector3d(config_.robot.body[0], config_.robot.body[1], config_.robot.body[2]),
                                     Eigen::Vector3d(config_.robot.body[3], config_.robot.body[4], config_.robot.body[5]))
               : Eigen::AlignedBox3d();

  // Pass 1, per point: eq. 3 and 4, and the cell it falls in. A return outside the map gets
  // cell kOutside: it adds no height, but its ray still crosses the map (pass 3).
  constexpr std::int32_t kRejected = -1, kOutside = -2;
  std::int64_t nonfinite = 0, in_body = 0, out_of_range = 0, outside = 0;
  const std::int64_t count = std::int64_t(cloud.size());
#pragma omp parallel for schedule(static) reduction(+ : nonfinite, in_body, out_of_range, outside)
  for (std::int64_t i = 0; i < count; ++i) {
    s.cell[i] = kRejected;
    const Eigen::Vector3d p = cloud[std::size_t(i)].cast<double>();
    if (!p.allFinite()) {
      ++nonfinite;
      continue;
    }
    if (has_body && body.contains(p)) {
      ++in_body;
      continue;
    }
    // Eq. 3 and 4 (kernels/point_measure.cl).
    const double r2 = measure::measure_range2(p.x(), p.y(), p.z());
    if (r2 < min_r2 || r2 > max_r2) {
      ++out_of_range;
      continue;
    }
    double wx, wy, wz;
    measure::measure_world(params, p.x(), p.y(), p.z(), &wx, &wy, &wz);
    const double gx = std::floor(wx / res), gy = std::floor(wy / res);
    const double ix = gx - origin.x(), iy = gy - origin.y();
    // The sensor's part of eq. 4; the pose's is the scan's, added once per cell (pass 4).
    const double variance = measure::measure_sensor_variance(params, p.x(), p.y(), p.z(), r2);
    s.point[i] = {float(wz), float(variance), float(wx - (gx + 0.5) * res), float(wy - (gy + 0.5) * res)};
    if (ix < 0 || iy < 0 || ix >= n || iy >= n) {
      ++outside;
      s.cell[i] = kOutside;
      continue;
    }
    s.cell[i] = std::int32_t(map_.slot(int(ix), int(iy)));
  }
  stats.rejected_nonfinite = nonfinite;
  stats.rejected_body = in_body;
  stats.rejected_range = out_of_range;
  stats.rejected_outside = outside;
  stats.points_used = count - nonfinite - in_body - out_of_range - outside;

  // Pass 2: counting sort by cell (serial, O(points + cells)).
  std::fill(s.start.begin(), s.start.end(), 0);
  s.occupied.clear();
  for (std::int64_t i = 0; i < count; ++i)
    if (s.cell[i] >= 0) ++s.start[s.cell[i] + 1];
  // The prefix sum walks every cell in slot order anyway: the occupied ones come out sorted.
  for (std::size_t c = 0; c < cells; ++c) {
    if (s.start[c + 1] != 0) s.occupied.push_back(std::int32_t(c));
    s.start[c + 1] += s.start[c];
  }
  for (std::int64_t i = 0; i < count; ++i)
    if (s.cell[i] >= 0) s.bucketed[s.start[s.cell[i]]++] = s.point[i];
  // start[c] now holds the end of bucket c; the bucket begins at the previous cell's end.

  // Pass 3, per ray, on the map as it was before this scan: free space below the base, and
  // the surfaces the ray saw through (kernels/ray_walk.cl).
  float* height = map_.raw(Layer::height);
  float* variance = map_.raw(Layer::variance);
  float* offset_x = map_.raw(Layer::offset_x);
  float* offset_y = map_.raw(Layer::offset_y);
  float* moment_xx = map_.raw(Layer::moment_xx);
  float* moment_xy = map_.raw(Layer::moment_xy);
  float* moment_yy = map_.raw(Layer::moment_yy);
  float* free_height = map_.raw(Layer::free_height);
  float* free_crossing = map_.raw(Layer::free_crossing);
  walk::WalkParams walk_params;
  walk_params.n = n;
  walk_params.ox = origin.x();
  walk_params.oy = origin.y();
  walk_params.tiles = (n + RELIEF_WALK_TILE - 1) / RELIEF_WALK_TILE;
  walk_params.resolution = res;
  walk_params.trace_below = trace_below;
  walk_params.trace_grade = config_.mapper.free_grade;
  walk_params.clear_margin = config_.mapper.clear_margin;
  walk_params.gate = config_.mapper.mahalanobis_gate;
  walk_params.sensor_x = terms.translation.x() / res - origin.x();
  walk_params.sensor_y = terms.translation.y() / res - origin.y();
  walk_params.sensor_variance = terms.sigma_z2;
  const Eigen::Matrix2d& tilt = terms.sigma_roll_pitch;
  walk_params.tilt_variance = walk::walk_tilt_variance(tilt(0, 0), tilt(0, 1), tilt(1, 1));
  const int tiles = walk_params.tiles;
  s.tile_top.resize(std::size_t(tiles) * tiles + 1);
  s.tile_free.resize(std::size_t(tiles) * tiles);
#pragma omp parallel for schedule(static)
  for (int t = 0; t < tiles * tiles; ++t)
    walk::walk_tile_summary(t % tiles, t / tiles, walk_params, height, free_height, &s.tile_top[t],
                            &s.tile_free[t]);
  s.tile_top.back() = *std::max_element(s.tile_top.begin(), s.tile_top.end() - 1);
  s.sector_table.resize(std::size_t(RELIEF_WALK_SECTORS) * walk::walk_range_bins(n));
  s.sector_free.resize(s.sector_table.size());
  walk::walk_sector_table(n, tiles, walk_params.sensor_x, walk_params.sensor_y, s.tile_top.data(),
                          s.sector_table.data());
  walk::walk_sector_free(walk_params, s.tile_free.data(), height, free_height, s.sector_free.data());
  std::fill(s.seen_through.begin(), s.seen_through.end(), 0);
  const Eigen::Vector3d sensor_w = terms.translation;
  std::int64_t walked = 0;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : walked)
  for (std::int64_t i = 0; i < count; ++i) {
    if (s.cell[i] == kRejected) continue;
    const Eigen::Vector3d p = cloud[std::size_t(i)].cast<double>();
    double wx, wy, wz;
    measure::measure_world(params, p.x(), p.y(), p.z(), &wx, &wy, &wz);
    const double r2 = measure::measure_range2(p.x(), p.y(), p.z());
    const double eq4 = measure::measure_variance(params, p.x(), p.y(), p.z(), r2);  // the whole of eq. 4
    const walk::WalkRay ray = walk::make_walk_ray(wx, wy, wz, sensor_w.x(), sensor_w.y(), sensor_w.z(), std::sqrt(r2),
                                                  eq4, sensor.range_sigma, walk_params);
    walk::walk_ray(ray, walk_params, s.tile_top.data(), s.tile_free.data(), s.sector_table.data(), s.sector_free.data(),
                   height, variance, offset_x, offset_y, free_height, free_crossing, s.seen_through.data());
    ++walked;
  }
  stats.rays_traced = walked;

  // Pass 4, per cell: the scan's top-surface estimate, then a gated 1-D Kalman fusion.
  const double gate2 = config_.mapper.mahalanobis_gate * config_.mapper.mahalanobis_gate;
  const double band = config_.mapper.top_band_sigmas;
  const double min_var = config_.mapper.min_variance, max_var = config_.mapper.max_variance;
  std::int64_t fused = 0, reset = 0, ignored = 0, seen_through = 0;
  const std::int64_t occupied = std::int64_t(s.occupied.size());
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : fused, reset, ignored, seen_through)
  for (std::int64_t k = 0; k < occupied; ++k) {
    const std::int32_t c = s.occupied[k];
    CellPoint* begin = s.bucketed.data() + (c == 0 ? 0 : s.start[c - 1]);
    CellPoint* end = s.bucketed.data() + s.start[c];
    std::sort(begin, end, [](const CellPoint& a, const CellPoint& b) { return a.key() < b.key(); });
    // The scan's measurement of the cell, then its fusion (kernels/cell_fusion.cl).
    const double z_top = (end - 1)->z;
    fusion::CellSums sums = fusion::cell_sums_none();
    for (const CellPoint* p = begin; p != end; ++p)
      fusion::cell_sums_add(&sums, p->z, p->variance, p->dx, p->dy, z_top, band);
    // The scan's pose variance where its measurement lies (kernels/point_measure.cl).
    const double pose_var = measure::measure_cell_pose_variance(params, c, n, origin.x(), origin.y(), res,
                                                                sums.dx / sums.w, sums.dy / sums.w, sums.z / sums.w);
    const fusion::CellState measured = fusion::cell_measurement(sums, min_var, pose_var);
    const fusion::CellState old = {height[c],    variance[c],  offset_x[c], offset_y[c],
                                   moment_xx[c], moment_xy[c], moment_yy[c]};
    fusion::CellState next;
    switch (fusion::fuse_cell(old, measured, s.seen_through[c], gate2, &next)) {
      case fusion::FUSE_RESET: ++reset; break;
      case fusion::FUSE_FUSED: ++fused; break;
      case fusion::FUSE_SEEN_THROUGH: ++seen_through; break;
      default: ++ignored; continue;
    }
    height[c] = float(next.height);
    variance[c] = float(std::clamp(next.variance, min_var, max_var));
    offset_x[c] = float(next.dx);
    offset_y[c] = float(next.dy);
    moment_xx[c] = float(next.xx);
    moment_xy[c] = float(next.xy);
    moment_yy[c] = float(next.yy);
  }
  // Cells seen through that this scan did not hit: nothing is known to be there any more.
  const std::int64_t all_cells = std::int64_t(cells);
#pragma omp parallel for schedule(static) reduction(+ : seen_through)
  for (std::int64_t c = 0; c < all_cells; ++c) {
    if (!s.seen_through[c] || s.start[c] != (c == 0 ? 0 : s.start[c - 1])) continue;
    height[c] = variance[c] = offset_x[c] = offset_y[c] = moment_xx[c] = moment_xy[c] = moment_yy[c] =
        std::numeric_limits<float>::quiet_NaN();
    ++seen_through;
  }
  stats.cells_fused = fused;
  stats.cells_reset = reset;
  stats.cells_ignored_below = ignored;
  stats.cells_seen_through = seen_through;
  return stats;
}

}  // namespace relief
