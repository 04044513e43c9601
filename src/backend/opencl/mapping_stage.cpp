// The mapping stage on the device (kernels/mapping.cl): the twin of Mapper::integrate, with the
// per-point and per-cell arithmetic in the files both include.
#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include "backend/opencl/layouts.hpp"
#include "backend/opencl/stages.hpp"
#include "map/point_measure.hpp"
#include "map/pose_terms.hpp"
#include "map/ray_walk.hpp"
#include "relief/error.hpp"

namespace relief::opencl {

namespace {
constexpr int kWalkTile = RELIEF_WALK_TILE;  // kernels/ray_walk.cl
}  // namespace

MappingStage::MappingStage(const DeviceQueue& queue, PrefixSum& prefix_sum, const Config& config,
                           ElevationMap& mirror)
    : q_(queue), prefix_sum_(prefix_sum), config_(config), mirror_(mirror) {
  const cl_program m = queue.program("mapping");
  k_movement_ = create_kernel(m, "movement_update");
  k_clear_ = create_kernel(m, "clear_cells");
  k_measure_ = create_kernel(m, "measure_points");
  k_scatter_ = create_kernel(m, "scatter_points");
  k_fuse_ = create_kernel(m, "fuse_cells");
  k_tile_tops_ = create_kernel(m, "tile_tops");
  k_tile_top_all_ = create_kernel(m, "tile_top_all");
  k_walk_ = create_kernel(m, "walk_rays");
  k_unwrap_ = create_kernel(m, "unwrap_layers");
  const std::size_t cells = queue.cells();
  const BufferHome& home = queue.home();
  for (Buffer* b : {&height_, &variance_, &free_height_, &free_crossing_, &offset_x_, &offset_y_, &moment_xx_,
                    &moment_xy_, &moment_yy_})
    b->ensure(home, cells * sizeof(float));
  for (Buffer* b : {&bucket_count_, &bucket_start_, &seen_through_}) b->ensure(home, cells * sizeof(std::int32_t));
  counters_.ensure(home, C_COUNT * sizeof(std::int32_t));
  params_.ensure(home, P_COUNT * sizeof(double));
  walk_tiles_ = (queue.n() + kWalkTile - 1) / kWalkTile;
  tile_top_.ensure(home, (std::size_t(walk_tiles_) * walk_tiles_ + 1) * sizeof(float));
  tile_free_.ensure(home, std::size_t(walk_tiles_) * walk_tiles_ * sizeof(float));
  const std::size_t sector_bins = std::size_t(RELIEF_WALK_SECTORS) * walk::walk_range_bins(queue.n());
  sector_table_.ensure(home, sector_bins * sizeof(float));
  sector_free_.ensure(home, sector_bins * sizeof(float));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (Buffer* b : {&height_, &variance_, &free_height_, &free_crossing_, &offset_x_, &offset_y_, &moment_xx_,
                    &moment_xy_, &moment_yy_})
    q_.fill(*b, nan, cells);
  check(clFinish(q_.queue()), "clFinish (the map's first fill, where a device that allocates late fails)");
}

void MappingStage::ensure_points(std::size_t count) {
  if (count <= point_capacity_) return;
  const std::size_t capacity = std::max(count, point_capacity_ + point_capacity_ / 2);
  const BufferHome& home = q_.home();
  points_.ensure(home, capacity * 3 * sizeof(float));
  point_cell_.ensure(home, capacity * sizeof(std::int32_t));
  measured_.ensure(home, capacity * 4 * sizeof(float));
  rank_.ensure(home, capacity * sizeof(std::int32_t));
  bucketed_.ensure(home, capacity * 4 * sizeof(float));
  point_capacity_ = capacity;
}

void MappingStage::upload_points(const PointCloudView& cloud) {
  cl_int status = CL_SUCCESS;
  const std::size_t bytes = cloud.size() * 3 * sizeof(float);
  void* mapped = clEnqueueMapBuffer(q_.queue(), points_.get(), CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, bytes, 0,
                                    nullptr, nullptr, &status);
  check(status, "clEnqueueMapBuffer");
  auto* out = static_cast<float*>(mapped);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f p = cloud[i];
    std::memcpy(out + 3 * i, p.data(), 3 * sizeof(float));
  }
  check(clEnqueueUnmapMemObject(q_.queue(), points_.get(), mapped, 0, nullptr, nullptr), "clEnqueueUnmapMemObject");
}

void MappingStage::movement_update(const Pose& pose) {
  // Eq. 5, as Mapper::movement_update.
  const double growth = history_.accept(pose, config_.mapper.movement_update_period);
  if (growth <= 0) return;
  const float g = float(growth), cap = float(config_.mapper.max_variance);
  const int count = int(q_.cells());
  set_args(k_movement_.get(), variance_.get(), g, cap, count);
  q_.launch(k_movement_.get(), q_.cells(), q_.wg());
}

void MappingStage::clear(int gx0, int gy0, int width, int rows, int skip_lo, int skip_hi) {
  const std::size_t count = std::size_t(width) * std::size_t(rows);
  set_args(k_clear_.get(), height_.get(), variance_.get(), free_height_.get(), free_crossing_.get(),
           offset_x_.get(), offset_y_.get(), moment_xx_.get(), moment_xy_.get(), moment_yy_.get(), gx0, gy0, width,
           rows, skip_lo, skip_hi, counters_.get());
  q_.launch(k_clear_.get(), count, q_.wg());
}

// The device half of ElevationMap::move_to: clears the strips that leave the window.
void MappingStage::recentre(const Eigen::Vector2i& old_origin, const Eigen::Vector2i& new_origin) {
  const int n = q_.n();
  const Eigen::Vector2i shift = new_origin - old_origin;
  if (shift.isZero()) return;
  if (std::abs(shift.x()) >= n || std::abs(shift.y()) >= n) {
    clear(old_origin.x(), old_origin.y(), n, n, 0, 0);
    return;
  }
  int skip_lo = 0, skip_hi = 0;
  if (shift.x() != 0) {
    const int gx0 = shift.x() > 0 ? old_origin.x() : old_origin.x() + n + shift.x();
    clear(gx0, old_origin.y(), std::abs(shift.x()), n, 0, 0);
    skip_lo = gx0;
    skip_hi = gx0 + std::abs(shift.x());
  }
  if (shift.y() != 0) {
    const int gy0 = shift.y() > 0 ? old_origin.y() : old_origin.y() + n + shift.y();
    clear(old_origin.x(), gy0, n, std::abs(shift.y()), skip_lo, skip_hi);
  }
}

IntegrateStats MappingStage::integrate(const PointCloudView& cloud, const Pose& pose) {
  validate(pose);
  history_.check_stamp(pose);
  IntegrateStats stats;
  stats.points_in = std::int64_t(cloud.size());
  // Recentring first, as Mapper::integrate: it can still refuse the pose, before eq. 5 runs.
  const Eigen::Vector2i old_origin = mirror_.origin_index();
  mirror_.move_to(pose.T_world_sensor.translation().head<2>());  // validates the position
  const Eigen::Vector2i origin = mirror_.origin_index();
  q_.fill(counters_, std::int32_t(0), C_COUNT);
  recentre(old_origin, origin);
  const double height_origin = mirror_.height_origin_near(pose.T_world_sensor.translation().z());
  if (height_origin != mirror_.height_origin()) move_height_origin(height_origin);
  movement_update(pose);

  const std::size_t count = cloud.size(), cells = q_.cells();
  std::array<double, P_COUNT> p{};  // sent without a wait: it lives until the counters are read
  const WritesInFlight in_flight(q_);
  if (count > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw Error("backend 'opencl': a scan of " + std::to_string(count) + " points exceeds the int32 point index");
  if (count > 0) {
    ensure_points(count);
    upload_points(cloud);
    const PoseTerms terms(pose, mirror_.height_origin());  // every z below is from the height origin
    const SensorModel& sensor = config_.sensor;
    const double base_z = terms.translation.z() - config_.robot.sensor_height;
    measure::write_measure_terms(terms, sensor, p.data());
    p[P_MIN_R2] = sensor.min_range * sensor.min_range;
    p[P_MAX_R2] = sensor.max_range * sensor.max_range;
    p[P_TRACE_BELOW] = base_z - config_.mapper.free_margin;
    p[P_GATE2] = config_.mapper.mahalanobis_gate * config_.mapper.mahalanobis_gate;
    p[P_BAND] = config_.mapper.top_band_sigmas;
    p[P_MIN_VAR] = config_.mapper.min_variance;
    p[P_MAX_VAR] = config_.mapper.max_variance;
    const std::vector<double>& body = config_.robot.body;
    for (std::size_t k = 0; k < body.size(); ++k) p[P_BODY + k] = body[k];
    p[P_HAS_BODY] = body.empty() ? 0 : 1;
    p[P_CLEAR_MARGIN] = config_.mapper.clear_margin;
    p[P_GATE] = config_.mapper.mahalanobis_gate;
    p[P_TRACE_GRADE] = config_.mapper.free_grade;
    q_.write_reals_async(params_, p.data(), p.size());
    q_.fill(bucket_count_, std::int32_t(0), cells);
    q_.fill(seen_through_, std::int32_t(0), cells);

    const int icount = int(count), icells = int(cells), ox = origin.x(), oy = origin.y();
    const int tiles = walk_tiles_;
    const std::size_t wg = q_.wg();
    set_args(k_measure_.get(), points_.get(), icount, params_.get(), ox, oy, point_cell_.get(), measured_.get(),
             rank_.get(), bucket_count_.get(), counters_.get());
    q_.launch(k_measure_.get(), count, wg);
    // The walk reads the map as it was before this scan, so it runs before the fusion.
    set_args(k_tile_tops_.get(), height_.get(), free_height_.get(), params_.get(), ox, oy, tiles, tile_top_.get(),
             tile_free_.get());
    q_.launch(k_tile_tops_.get(), std::size_t(tiles) * tiles, wg);
    set_args(k_tile_top_all_.get(), tile_top_.get(), tile_free_.get(), tiles, params_.get(), ox, oy, height_.get(),
             free_height_.get(), sector_table_.get(), sector_free_.get());
    q_.launch(k_tile_top_all_.get(), 1, 1);
    set_args(k_walk_.get(), points_.get(), point_cell_.get(), icount, params_.get(), ox, oy, tiles,
             tile_top_.get(), tile_free_.get(), sector_table_.get(), sector_free_.get(), height_.get(),
             variance_.get(), offset_x_.get(), offset_y_.get(), free_height_.get(), free_crossing_.get(),
             seen_through_.get(), counters_.get());
    q_.launch(k_walk_.get(), count, wg);
    prefix_sum_.run(bucket_count_, bucket_start_, icells);
    set_args(k_scatter_.get(), point_cell_.get(), measured_.get(), rank_.get(), bucket_start_.get(), bucketed_.get(),
             icount);
    q_.launch(k_scatter_.get(), count, wg);
    set_args(k_fuse_.get(), bucket_count_.get(), bucket_start_.get(), bucketed_.get(), params_.get(), height_.get(),
             variance_.get(), offset_x_.get(), offset_y_.get(), moment_xx_.get(), moment_xy_.get(), moment_yy_.get(),
             seen_through_.get(), counters_.get(), icells, ox, oy);
    q_.launch(k_fuse_.get(), cells, wg);
  }
  std::array<std::int32_t, C_COUNT> c{};
  q_.read(counters_, c.data(), sizeof(c));
  stats.rejected_nonfinite = c[C_NONFINITE];
  stats.rejected_body = c[C_BODY];
  stats.rejected_range = c[C_RANGE];
  stats.rejected_outside = c[C_OUTSIDE];
  stats.points_used = stats.points_in - c[C_NONFINITE] - c[C_BODY] - c[C_RANGE] - c[C_OUTSIDE];
  stats.cells_fused = c[C_FUSED];
  stats.cells_reset = c[C_RESET];
  stats.cells_ignored_below = c[C_IGNORED];
  stats.cells_seen_through = c[C_SEEN_THROUGH];
  stats.rays_traced = c[C_TRACED];
  stats.cells_cleared = c[C_CLEARED];
  return stats;
}

// The mirror re-expresses the heights with the CPU's own code (ElevationMap::set_height_origin)
// and sends them back; at most once per kOriginStep of vertical travel, so the round trip is rare.
void MappingStage::move_height_origin(double origin) {
  map();
  mirror_.set_height_origin(origin);
  q_.write(height_, mirror_.raw(Layer::height), q_.cells() * sizeof(float));
  q_.write(free_height_, mirror_.raw(Layer::free_height), q_.cells() * sizeof(float));
  q_.write(free_crossing_, mirror_.raw(Layer::free_crossing), q_.cells() * sizeof(float));
}

const ElevationMap& MappingStage::map() {
  for (auto [layer, buffer] : {std::pair{Layer::height, &height_}, std::pair{Layer::variance, &variance_},
                               std::pair{Layer::free_height, &free_height_},
                               std::pair{Layer::free_crossing, &free_crossing_},
                               std::pair{Layer::offset_x, &offset_x_}, std::pair{Layer::offset_y, &offset_y_},
                               std::pair{Layer::moment_xx, &moment_xx_},
                               std::pair{Layer::moment_xy, &moment_xy_}, std::pair{Layer::moment_yy, &moment_yy_}})
    q_.read(*buffer, mirror_.raw(layer), q_.cells() * sizeof(float), false);
  q_.finish();
  return mirror_;
}

void MappingStage::load(FrameBuffers& buffers, FrameLayers& frame) {
  const std::size_t cells = q_.cells();
  frame.grid = {q_.n(), mirror_.resolution(), mirror_.origin_index()};
  frame.height_origin = mirror_.height_origin();
  const int ox = frame.grid.origin.x(), oy = frame.grid.origin.y();
  set_args(k_unwrap_.get(), height_.get(), variance_.get(), free_height_.get(), free_crossing_.get(),
           offset_x_.get(), offset_y_.get(), moment_xx_.get(), moment_xy_.get(), moment_yy_.get(), ox, oy,
           buffers.height.get(), buffers.variance.get(), buffers.free_height.get(), buffers.free_crossing.get(),
           buffers.offset_x.get(), buffers.offset_y.get(), buffers.moment_xx.get(), buffers.moment_xy.get(),
           buffers.moment_yy.get());
  q_.launch(k_unwrap_.get(), cells, q_.wg());
  for (auto [out, buffer] : {std::pair{&frame.height, &buffers.height}, std::pair{&frame.variance, &buffers.variance},
                             std::pair{&frame.free_height, &buffers.free_height},
                             std::pair{&frame.free_crossing, &buffers.free_crossing},
                             std::pair{&frame.offset_x, &buffers.offset_x},
                             std::pair{&frame.offset_y, &buffers.offset_y},
                             std::pair{&frame.moment_xx, &buffers.moment_xx},
                             std::pair{&frame.moment_xy, &buffers.moment_xy},
                             std::pair{&frame.moment_yy, &buffers.moment_yy}}) {
    out->resize(cells);
    q_.read(*buffer, out->data(), cells * sizeof(float), false);
  }
  q_.finish();
}

}  // namespace relief::opencl
