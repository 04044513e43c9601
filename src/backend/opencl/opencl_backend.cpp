// Host side of the OpenCL backend: owns the device buffers and launches the kernels of
// kernels/*.cl in the order of the OpenMP code they mirror.
#include "backend/opencl/opencl_backend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <sstream>

#include "backend/opencl/kernel_sources.hpp"
#include "backend/opencl/layouts.hpp"
#include "cluster/clustering.hpp"
#include "map/ray_walk.hpp"
#include "geometry/convex_hull.hpp"
#include "map/point_measure.hpp"
#include "map/pose_terms.hpp"
#include "relief/error.hpp"

namespace relief::opencl {

namespace {

constexpr std::size_t kWorkGroup = 64;       // plain per-point / per-cell kernels
constexpr std::size_t kScanWorkGroup = 256;  // prefix sum
constexpr std::size_t kGroundWorkGroup = 64; // one work-group per ground tile
constexpr int kWalkTile = RELIEF_WALK_TILE;    // kernels/ray_walk.cl

static_assert(CLASS_UNKNOWN == int(CellClass::unknown) && CLASS_GROUND == int(CellClass::ground) &&
                  CLASS_ABOVE == int(CellClass::above) && CLASS_BELOW == int(CellClass::below),
              "kernels/layouts.cl's class codes are relief::CellClass's");

// Where buffers are made. On a device that shares the host's memory (a CPU device such as PoCL's,
// an integrated GPU) they are asked for with CL_MEM_ALLOC_HOST_PTR, which makes the runtime
// allocate them at once and report a failure; without it PoCL allocates on first use and aborts
// the process on an assertion when memory has run out (issue 14, "Faults"). A discrete GPU
// reports its failure from the first command that touches the buffer, which the constructor
// waits for (allocate_map).
struct BufferHome {
  cl_context context = nullptr;
  cl_mem_flags flags = CL_MEM_READ_WRITE;
  const std::string* device = nullptr;  // DeviceChoice::description, for the error
};

// A device buffer that only ever grows; its contents do not survive growth.
class Buffer {
 public:
  void ensure(const BufferHome& home, std::size_t bytes) {
    if (bytes <= bytes_ && mem_) return;
    const std::size_t size = std::max<std::size_t>({bytes, bytes_ + bytes_ / 2, 64});
    cl_int status = CL_SUCCESS;
    MemHandle mem(clCreateBuffer(home.context, home.flags, size, nullptr, &status));
    if (status != CL_SUCCESS)
      throw Error("OpenCL: allocating a buffer of " + std::to_string(size) + " bytes on " + *home.device +
                  " failed: " + status_name(status) + " (" + std::to_string(status) + ")");
    mem_ = std::move(mem);
    bytes_ = size;
  }
  cl_mem get() const { return mem_.get(); }
  std::size_t bytes() const { return bytes_; }

 private:
  MemHandle mem_;
  std::size_t bytes_ = 0;
};

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

std::size_t pow2_at_most(std::size_t limit, std::size_t wanted) {
  std::size_t s = 1;
  while (s * 2 <= std::min(limit, wanted)) s *= 2;
  return s;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  std::string text = s.str();
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

struct OpenClBackend::Impl {
  Config config;
  SharedDevice* device = nullptr;  // the context and the programs, shared (cl_runtime.hpp)
  QueueHandle queue;
  bool fp64 = false;
  int n = 0;
  std::size_t cells = 0;

  KernelHandle k_movement, k_clear, k_measure, k_scan_blocks, k_scan_sums, k_scan_add, k_scatter, k_fuse,
      k_tile_tops, k_tile_top_all, k_walk, k_unwrap;
  KernelHandle k_ground_tiles, k_ground_blend;
  KernelHandle k_cluster_init, k_cluster_merge, k_cluster_resolve, k_cluster_label;
  KernelHandle k_box_slots, k_box_count, k_box_scatter, k_box_hull, k_box_sides;

  // The map (circular buffer, storage-slot order) and its host mirror, which keeps the origin
  // and receives the layers when map() is asked for.
  Buffer height, variance, free_height, offset_x, offset_y, moment_xx, moment_xy, moment_yy;
  ElevationMap mirror;
  detail::PoseHistory history;

  // Per scan; they grow with the largest scan.
  Buffer points, point_cell, measured, rank, bucketed;
  // The ray walk's summaries and per-cell marks.
  Buffer tile_top, tile_free, sector_table, sector_free, seen_through;
  int tile_tops_count = 0;        // walk tiles per side
  std::size_t point_capacity = 0;
  Buffer bucket_count, bucket_start, block_sums, counters, params;

  // The frame (unwrapped) and the detection layers.
  Buffer f_height, f_variance, f_free, f_offset_x, f_offset_y, f_moment_xx, f_moment_xy, f_moment_yy, f_ground, f_cls;
  Eigen::Vector2i frame_origin{0, 0};
  Buffer ground_params, ground_ints, tile_plane, tile_flags, residual, lowest;
  Buffer parent, root, size, label, roots, roots_count, offsets;
  double offsets_radius = -1;
  int offset_count = 0;
  Buffer box_roots, member_count, member_start, slot_of, member_rank, members, box_scratch, box_axis, box_trig, box_out;

  Impl(const Config& c, const OpenClOptions& options)
      : config((validate(c), c)),
        mirror(c.map.resolution, c.map.length, std::int64_t(c.map.max_cells)) {
    std::string selector;
    if (options.device) {
      selector = *options.device;
    } else if (const char* env = std::getenv("RELIEF_OPENCL_DEVICE")) {
      selector = env;
    }
    device = &shared_device(selector);
    cl_int status = CL_SUCCESS;
    queue = QueueHandle(clCreateCommandQueue(ctx(), device->choice().device, 0, &status));
    check(status, "clCreateCommandQueue");
    fp64 = !options.force_fp32 && device->has_fp64();
    home = {ctx(), cl_mem_flags(device->host_unified() ? CL_MEM_READ_WRITE | CL_MEM_ALLOC_HOST_PTR : CL_MEM_READ_WRITE),
            &device->choice().description};

    n = mirror.size();
    cells = std::size_t(n) * std::size_t(n);
    if (cells > std::size_t(std::numeric_limits<std::int32_t>::max()))
      throw Error("backend 'opencl': map.length: " + std::to_string(cells) + " cells exceed the int32 cell index");
    build_programs();
    allocate_map();
  }

  cl_context ctx() const { return device->context(); }
  BufferHome home;

  void build_programs() {
    std::size_t max_group = 0;
    const cl_device_id id = device->choice().device;
    check(clGetDeviceInfo(id, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof(max_group), &max_group, nullptr),
          "clGetDeviceInfo");
    wg = pow2_at_most(max_group, kWorkGroup);
    scan_wg = pow2_at_most(max_group, kScanWorkGroup);
    // A CPU device runs a work-group on one thread, so the barriers of a wide tile work-group
    // only cost it; one work-item per tile is fastest there (measured on PoCL, docs/opencl.md).
    cl_device_type type = 0;
    check(clGetDeviceInfo(id, CL_DEVICE_TYPE, sizeof(type), &type, nullptr), "clGetDeviceInfo");
    ground_wg = (type & CL_DEVICE_TYPE_CPU) ? 1 : pow2_at_most(max_group, kGroundWorkGroup);
    std::string options = "-cl-std=CL1.2 -DRELIEF_N=" + std::to_string(n) +
                          " -DRELIEF_RES=" + number(mirror.resolution()) + " -DRELIEF_WG=" + std::to_string(wg) +
                          " -DRELIEF_SCAN_WG=" + std::to_string(scan_wg) +
                          " -DRELIEF_GROUND_WG=" + std::to_string(ground_wg);
    options += fp64 ? " -DRELIEF_FP64" : " -cl-single-precision-constant";
    const std::string common = std::string(kernel_source("common")) + "\n" + std::string(kernel_source("layouts"));
    const auto source = [&](std::initializer_list<const char*> names) {
      std::string text = common;
      for (const char* name : names) {
        const std::string_view part = kernel_source(name);
        if (part.empty()) throw Error(std::string("OpenCL: kernel source '") + name + "' is not embedded");
        text += "\n";
        text += part;
      }
      return text;
    };
    const cl_program m = device->program("mapping", source({"scan", "ray_walk", "cell_fusion", "point_measure", "mapping"}), options);
    const cl_program g = device->program("ground", source({"ground_seed", "ground"}), options);
    const cl_program c = device->program("cluster", source({"cluster"}), options);
    const cl_program b = device->program("boxes", source({"side_model", "boxes"}), options);
    k_movement = create_kernel(m, "movement_update");
    k_clear = create_kernel(m, "clear_cells");
    k_measure = create_kernel(m, "measure_points");
    k_scan_blocks = create_kernel(m, "scan_blocks");
    k_scan_sums = create_kernel(m, "scan_block_sums");
    k_scan_add = create_kernel(m, "scan_add");
    k_scatter = create_kernel(m, "scatter_points");
    k_fuse = create_kernel(m, "fuse_cells");
    k_tile_tops = create_kernel(m, "tile_tops");
    k_tile_top_all = create_kernel(m, "tile_top_all");
    k_walk = create_kernel(m, "walk_rays");
    k_unwrap = create_kernel(m, "unwrap_layers");
    k_ground_tiles = create_kernel(g, "ground_tiles");
    k_ground_blend = create_kernel(g, "ground_blend");
    k_cluster_init = create_kernel(c, "cluster_init");
    k_cluster_merge = create_kernel(c, "cluster_merge");
    k_cluster_resolve = create_kernel(c, "cluster_resolve");
    k_cluster_label = create_kernel(c, "cluster_label");
    k_box_slots = create_kernel(b, "box_slots");
    k_box_count = create_kernel(b, "box_count");
    k_box_scatter = create_kernel(b, "box_scatter");
    k_box_hull = create_kernel(b, "box_hull");
    k_box_sides = create_kernel(b, "box_sides");
  }

  std::size_t wg = kWorkGroup, scan_wg = kScanWorkGroup, ground_wg = kGroundWorkGroup;

  void allocate_map() {
    const std::size_t bytes = cells * sizeof(float);
    for (Buffer* b : {&height, &variance, &free_height, &offset_x, &offset_y, &moment_xx, &moment_xy, &moment_yy,
                      &f_height, &f_variance, &f_free, &f_offset_x, &f_offset_y, &f_moment_xx, &f_moment_xy,
                      &f_moment_yy, &f_ground})
      b->ensure(home, bytes);
    f_cls.ensure(home, cells);
    for (Buffer* b : {&bucket_count, &bucket_start, &parent, &root, &size, &label, &roots, &slot_of, &member_rank,
                      &members})
      b->ensure(home, cells * sizeof(std::int32_t));
    block_sums.ensure(home, (cells + scan_wg - 1) / scan_wg * sizeof(std::int32_t));
    counters.ensure(home, C_COUNT * sizeof(std::int32_t));
    roots_count.ensure(home, sizeof(std::int32_t));
    params.ensure(home, P_COUNT * sizeof(double));
    tile_tops_count = (n + kWalkTile - 1) / kWalkTile;
    tile_top.ensure(home, (std::size_t(tile_tops_count) * tile_tops_count + 1) * sizeof(float));
    tile_free.ensure(home, std::size_t(tile_tops_count) * tile_tops_count * sizeof(float));
    seen_through.ensure(home, cells * sizeof(std::int32_t));
    sector_table.ensure(home, std::size_t(RELIEF_WALK_SECTORS) * walk::walk_range_bins(n) * sizeof(float));
    sector_free.ensure(home, std::size_t(RELIEF_WALK_SECTORS) * walk::walk_range_bins(n) * sizeof(float));
    ground_params.ensure(home, G_COUNT * sizeof(double));
    ground_ints.ensure(home, I_COUNT * sizeof(std::int32_t));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (Buffer* b : {&height, &variance, &free_height, &offset_x, &offset_y, &moment_xx, &moment_xy, &moment_yy})
      fill(*b, nan, cells);
    check(clFinish(queue.get()), "clFinish (the map's first fill, where a device that allocates late fails)");
  }

  template <class T>
  void fill(const Buffer& b, T value, std::size_t count) {
    if (count == 0) return;
    check(clEnqueueFillBuffer(queue.get(), b.get(), &value, sizeof(T), 0, count * sizeof(T), 0, nullptr, nullptr),
          "clEnqueueFillBuffer");
  }
  void write(const Buffer& b, const void* data, std::size_t bytes) {
    if (bytes == 0) return;
    check(clEnqueueWriteBuffer(queue.get(), b.get(), CL_TRUE, 0, bytes, data, 0, nullptr, nullptr),
          "clEnqueueWriteBuffer");
  }
  void read(const Buffer& b, void* data, std::size_t bytes, bool blocking = true) {
    if (bytes == 0) return;
    check(clEnqueueReadBuffer(queue.get(), b.get(), blocking ? CL_TRUE : CL_FALSE, 0, bytes, data, 0, nullptr,
                              nullptr),
          "clEnqueueReadBuffer");
  }
  // Reals in the device's precision.
  void write_reals(const Buffer& b, const double* values, std::size_t count) {
    if (fp64) return write(b, values, count * sizeof(double));
    std::vector<float> f(values, values + count);
    write(b, f.data(), count * sizeof(float));
  }
  std::vector<double> read_reals(const Buffer& b, std::size_t count) {
    std::vector<double> out(count);
    if (fp64) {
      read(b, out.data(), count * sizeof(double));
    } else {
      std::vector<float> f(count);
      read(b, f.data(), count * sizeof(float));
      std::copy(f.begin(), f.end(), out.begin());
    }
    return out;
  }
  void launch(cl_kernel kernel, std::size_t global, std::size_t local) {
    if (global == 0) return;
    const std::size_t g = round_up(global, local);
    check(clEnqueueNDRangeKernel(queue.get(), kernel, 1, nullptr, &g, &local, 0, nullptr, nullptr),
          "clEnqueueNDRangeKernel");
  }
  void finish() { check(clFinish(queue.get()), "clFinish"); }

  // ---- mapping ------------------------------------------------------------------------------

  void ensure_points(std::size_t count) {
    if (count <= point_capacity) return;
    const std::size_t capacity = std::max(count, point_capacity + point_capacity / 2);
    points.ensure(home, capacity * 3 * sizeof(float));
    point_cell.ensure(home, capacity * sizeof(std::int32_t));
    measured.ensure(home, capacity * 4 * sizeof(float));
    rank.ensure(home, capacity * sizeof(std::int32_t));
    bucketed.ensure(home, capacity * 4 * sizeof(float));
    point_capacity = capacity;
  }

  void upload_points(const PointCloudView& cloud) {
    cl_int status = CL_SUCCESS;
    const std::size_t bytes = cloud.size() * 3 * sizeof(float);
    void* mapped = clEnqueueMapBuffer(queue.get(), points.get(), CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, bytes,
                                      0, nullptr, nullptr, &status);
    check(status, "clEnqueueMapBuffer");
    auto* out = static_cast<float*>(mapped);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3f p = cloud[i];
      std::memcpy(out + 3 * i, p.data(), 3 * sizeof(float));
    }
    check(clEnqueueUnmapMemObject(queue.get(), points.get(), mapped, 0, nullptr, nullptr), "clEnqueueUnmapMemObject");
  }

  void movement_update(const Pose& pose) {
    // Eq. 5, as Mapper::movement_update.
    const double growth = history.accept(pose, config.mapper.movement_update_period);
    if (growth <= 0) return;
    const float g = float(growth), cap = float(config.mapper.max_variance);
    const int count = int(cells);
    set_args(k_movement.get(), variance.get(), g, cap, count);
    launch(k_movement.get(), cells, wg);
  }

  void clear(int gx0, int gy0, int width, int rows, int skip_lo, int skip_hi) {
    const std::size_t count = std::size_t(width) * std::size_t(rows);
    set_args(k_clear.get(), height.get(), variance.get(), free_height.get(), offset_x.get(), offset_y.get(),
             moment_xx.get(), moment_xy.get(), moment_yy.get(), gx0, gy0, width, rows, skip_lo, skip_hi, counters.get());
    launch(k_clear.get(), count, wg);
  }

  // The device half of ElevationMap::move_to: clears the strips that leave the window.
  void recentre(const Eigen::Vector2i& old_origin, const Eigen::Vector2i& new_origin) {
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

  IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose) {
    validate(pose);
    history.check_stamp(pose);
    IntegrateStats stats;
    stats.points_in = std::int64_t(cloud.size());
    // Recentring first, as Mapper::integrate: it can still refuse the pose, before eq. 5 runs.
    const Eigen::Vector2i old_origin = mirror.origin_index();
    mirror.move_to(pose.T_world_sensor.translation().head<2>());  // validates the position
    const Eigen::Vector2i origin = mirror.origin_index();
    fill(counters, std::int32_t(0), C_COUNT);
    recentre(old_origin, origin);
    const double height_origin = mirror.height_origin_near(pose.T_world_sensor.translation().z());
    if (height_origin != mirror.height_origin()) move_height_origin(height_origin);
    movement_update(pose);

    const std::size_t count = cloud.size();
    if (count > std::size_t(std::numeric_limits<std::int32_t>::max()))
      throw Error("backend 'opencl': a scan of " + std::to_string(count) + " points exceeds the int32 point index");
    if (count > 0) {
      ensure_points(count);
      upload_points(cloud);
      const PoseTerms terms(pose, mirror.height_origin());  // every z below is from the height origin
      const SensorModel& sensor = config.sensor;
      const double base_z = terms.translation.z() - config.robot.sensor_height;
      std::array<double, P_COUNT> p{};
      measure::write_measure_terms(terms, sensor, p.data());
      p[P_MIN_R2] = sensor.min_range * sensor.min_range;
      p[P_MAX_R2] = sensor.max_range * sensor.max_range;
      p[P_TRACE_BELOW] = base_z - config.mapper.free_margin;
      p[P_GATE2] = config.mapper.mahalanobis_gate * config.mapper.mahalanobis_gate;
      p[P_BAND] = config.mapper.top_band_sigmas;
      p[P_MIN_VAR] = config.mapper.min_variance;
      p[P_MAX_VAR] = config.mapper.max_variance;
      const std::vector<double>& body = config.robot.body;
      for (std::size_t k = 0; k < body.size(); ++k) p[P_BODY + k] = body[k];
      p[P_HAS_BODY] = body.empty() ? 0 : 1;
      p[P_CLEAR_MARGIN] = config.mapper.clear_margin;
      p[P_GATE] = config.mapper.mahalanobis_gate;
      p[P_TRACE_GRADE] = config.mapper.free_grade;
      write_reals(params, p.data(), p.size());
      fill(bucket_count, std::int32_t(0), cells);
      fill(seen_through, std::int32_t(0), cells);

      const int icount = int(count), icells = int(cells), ox = origin.x(), oy = origin.y();
      const int tiles = tile_tops_count;
      set_args(k_measure.get(), points.get(), icount, params.get(), ox, oy, point_cell.get(), measured.get(),
               rank.get(), bucket_count.get(), counters.get());
      launch(k_measure.get(), count, wg);
      // The walk reads the map as it was before this scan, so it runs before the fusion.
      set_args(k_tile_tops.get(), height.get(), free_height.get(), params.get(), ox, oy, tiles, tile_top.get(),
               tile_free.get());
      launch(k_tile_tops.get(), std::size_t(tiles) * tiles, wg);
      set_args(k_tile_top_all.get(), tile_top.get(), tile_free.get(), tiles, params.get(), ox, oy, sector_table.get(),
               sector_free.get());
      launch(k_tile_top_all.get(), 1, 1);
      set_args(k_walk.get(), points.get(), point_cell.get(), measured.get(), icount, params.get(), ox, oy, tiles,
               tile_top.get(), tile_free.get(), sector_table.get(), sector_free.get(), height.get(),
               variance.get(), offset_x.get(), offset_y.get(), free_height.get(), seen_through.get(),
               counters.get());
      launch(k_walk.get(), count, wg);
      prefix_sum(bucket_count, bucket_start, icells);
      set_args(k_scatter.get(), point_cell.get(), measured.get(), rank.get(), bucket_start.get(), bucketed.get(),
               icount);
      launch(k_scatter.get(), count, wg);
      set_args(k_fuse.get(), bucket_count.get(), bucket_start.get(), bucketed.get(), params.get(), height.get(),
               variance.get(), offset_x.get(), offset_y.get(), moment_xx.get(), moment_xy.get(), moment_yy.get(),
               seen_through.get(), counters.get(), icells);
      launch(k_fuse.get(), cells, wg);
    }
    std::array<std::int32_t, C_COUNT> c{};
    read(counters, c.data(), sizeof(c));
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
  void move_height_origin(double origin) {
    map();
    mirror.set_height_origin(origin);
    write(height, mirror.raw(Layer::height), cells * sizeof(float));
    write(free_height, mirror.raw(Layer::free_height), cells * sizeof(float));
  }

  // out = exclusive prefix sum of in (count ints).
  void prefix_sum(const Buffer& in, const Buffer& out, int count) {
    const int blocks = int((std::size_t(count) + scan_wg - 1) / scan_wg);
    set_args(k_scan_blocks.get(), in.get(), out.get(), block_sums.get(), count);
    launch(k_scan_blocks.get(), std::size_t(count), scan_wg);
    set_args(k_scan_sums.get(), block_sums.get(), blocks);
    launch(k_scan_sums.get(), scan_wg, scan_wg);
    set_args(k_scan_add.get(), out.get(), block_sums.get(), count);
    launch(k_scan_add.get(), std::size_t(count), wg);
  }

  const ElevationMap& map() {
    for (auto [layer, buffer] : {std::pair{Layer::height, &height}, std::pair{Layer::variance, &variance},
                                 std::pair{Layer::free_height, &free_height}, std::pair{Layer::offset_x, &offset_x},
                                 std::pair{Layer::offset_y, &offset_y}, std::pair{Layer::moment_xx, &moment_xx},
                                 std::pair{Layer::moment_xy, &moment_xy}, std::pair{Layer::moment_yy, &moment_yy}})
      read(*buffer, mirror.raw(layer), cells * sizeof(float), false);
    finish();
    return mirror;
  }

  // ---- frame --------------------------------------------------------------------------------

  void load_frame(FrameLayers& frame) {
    frame.grid = {n, mirror.resolution(), mirror.origin_index()};
    frame.height_origin = mirror.height_origin();
    frame_origin = mirror.origin_index();
    const int ox = frame_origin.x(), oy = frame_origin.y();
    set_args(k_unwrap.get(), height.get(), variance.get(), free_height.get(), offset_x.get(), offset_y.get(),
             moment_xx.get(), moment_xy.get(), moment_yy.get(), ox, oy, f_height.get(), f_variance.get(), f_free.get(),
             f_offset_x.get(), f_offset_y.get(), f_moment_xx.get(), f_moment_xy.get(), f_moment_yy.get());
    launch(k_unwrap.get(), cells, wg);
    for (auto [out, buffer] : {std::pair{&frame.height, &f_height}, std::pair{&frame.variance, &f_variance},
                               std::pair{&frame.free_height, &f_free},
                               std::pair{&frame.offset_x, &f_offset_x}, std::pair{&frame.offset_y, &f_offset_y},
                               std::pair{&frame.moment_xx, &f_moment_xx}, std::pair{&frame.moment_xy, &f_moment_xy},
                               std::pair{&frame.moment_yy, &f_moment_yy}}) {
      out->resize(cells);
      read(*buffer, out->data(), cells * sizeof(float), false);
    }
    finish();
  }

  void check_grid(const Grid& grid) const {
    if (grid.size != n)
      throw Error("backend 'opencl': a frame of " + std::to_string(grid.size) + " cells per side on a map of " +
                  std::to_string(n));
  }

  void upload_frame(const FrameLayers& frame) {
    check_grid(frame.grid);
    frame_origin = frame.grid.origin;
    for (auto [in, buffer] : {std::pair{&frame.height, &f_height}, std::pair{&frame.variance, &f_variance},
                              std::pair{&frame.free_height, &f_free},
                              std::pair{&frame.offset_x, &f_offset_x}, std::pair{&frame.offset_y, &f_offset_y},
                              std::pair{&frame.ground, &f_ground}})
      if (in->size() == cells) write(*buffer, in->data(), cells * sizeof(float));
    // A frame made without the moment layers: the box sides read them as unknown (NaN).
    for (auto [in, buffer] : {std::pair{&frame.moment_xx, &f_moment_xx}, std::pair{&frame.moment_xy, &f_moment_xy},
                              std::pair{&frame.moment_yy, &f_moment_yy}}) {
      if (in->size() == cells)
        write(*buffer, in->data(), cells * sizeof(float));
      else
        fill(*buffer, std::numeric_limits<float>::quiet_NaN(), cells);
    }
    if (frame.cls.size() == cells) write(f_cls, frame.cls.data(), cells);
  }

  // ---- ground -------------------------------------------------------------------------------

  void segment_ground(const GroundConfig& gc, const GroundPrior& prior, FrameLayers& frame) {
    const Grid& grid = frame.grid;
    check_grid(grid);
    const int t = std::max(3, int(std::lround(gc.tile_size / grid.resolution)));
    const int nt = (n + t - 1) / t;
    const Eigen::Vector2i robot_cell = grid.cell_of(prior.robot_xy);
    const int rtx = std::clamp(robot_cell.x() / t, 0, nt - 1);
    const int rty = std::clamp(robot_cell.y() / t, 0, nt - 1);
    const int rings = std::max({rtx, rty, nt - 1 - rtx, nt - 1 - rty});
    const Eigen::Vector3d up = prior.up.z() > 0.1 ? prior.up : Eigen::Vector3d::UnitZ();
    const double side = t * grid.resolution;

    const std::size_t tiles = std::size_t(nt) * std::size_t(nt);
    const std::size_t real_size = fp64 ? sizeof(double) : sizeof(float);
    tile_plane.ensure(home, 3 * tiles * real_size);
    tile_flags.ensure(home, 2 * tiles * sizeof(std::int32_t));
    residual.ensure(home, tiles * std::size_t(t) * std::size_t(t) * real_size);
    lowest.ensure(home, tiles * std::size_t(t) * std::size_t(t) * real_size);

    std::array<double, G_COUNT> g{};
    g[G_TH_SEEDS] = gc.th_seeds;
    g[G_TH_DIST] = gc.th_dist;
    g[G_SEED_BAND] = gc.seed_band;
    g[G_MAX_GRADE] = gc.max_grade;
    g[G_ROBOT_X] = prior.robot_xy.x();
    g[G_ROBOT_Y] = prior.robot_xy.y();
    g[G_PRIOR] = gc.min_support * side * side / 12.0;
    g[G_ROBOT_A] = -up.x() / up.z();
    g[G_ROBOT_B] = -up.y() / up.z();
    g[G_ROBOT_C] = prior.base_height;
    g[G_ABOVE] = gc.above_threshold;
    g[G_BELOW] = gc.below_threshold;
    write_reals(ground_params, g.data(), g.size());
    std::array<std::int32_t, I_COUNT> ints{};
    ints[I_T] = t;
    ints[I_NT] = nt;
    ints[I_RTX] = rtx;
    ints[I_RTY] = rty;
    ints[I_N_ITER] = gc.n_iter;
    ints[I_N_LPR] = gc.n_lpr;
    ints[I_MIN_SUPPORT] = gc.min_support;
    ints[I_OX] = grid.origin.x();
    ints[I_OY] = grid.origin.y();
    write(ground_ints, ints.data(), sizeof(ints));

    for (int k = 0; k <= rings; ++k) {
      set_args(k_ground_tiles.get(), f_height.get(), ground_params.get(), ground_ints.get(), k, tile_plane.get(),
               tile_flags.get(), residual.get(), lowest.get());
      launch(k_ground_tiles.get(), std::size_t(k == 0 ? 1 : 8 * k) * ground_wg, ground_wg);
    }
    set_args(k_ground_blend.get(), f_height.get(), ground_params.get(), ground_ints.get(), tile_plane.get(),
             f_ground.get(), f_cls.get());
    launch(k_ground_blend.get(), cells, wg);
    frame.ground.resize(cells);
    frame.cls.resize(cells);
    read(f_ground, frame.ground.data(), cells * sizeof(float), false);
    read(f_cls, frame.cls.data(), cells, false);
    finish();
  }

  // ---- clustering ---------------------------------------------------------------------------

  void set_offsets(double radius, double resolution) {
    if (radius == offsets_radius) return;
    // The half disc of cluster_cells.
    Grid grid;
    grid.resolution = resolution;
    std::vector<cl_int2> list;
    for (const Eigen::Vector2i& o : neighbour_offsets(grid, radius, true)) list.push_back({{o.x(), o.y()}});
    offsets.ensure(home, std::max<std::size_t>(1, list.size()) * sizeof(cl_int2));
    write(offsets, list.data(), list.size() * sizeof(cl_int2));
    offset_count = int(list.size());
    offsets_radius = radius;
  }

  std::vector<std::int32_t> cluster_above(const FrameLayers& frame, const ClusterConfig& cc,
                                          std::vector<std::int32_t>& out_label) {
    check_grid(frame.grid);
    set_offsets(cc.radius, frame.grid.resolution);
    set_args(k_cluster_init.get(), f_cls.get(), parent.get(), size.get());
    launch(k_cluster_init.get(), cells, wg);
    set_args(k_cluster_merge.get(), f_cls.get(), parent.get(), offsets.get(), offset_count);
    launch(k_cluster_merge.get(), cells, wg);
    set_args(k_cluster_resolve.get(), f_cls.get(), parent.get(), root.get(), size.get());
    launch(k_cluster_resolve.get(), cells, wg);
    const int min_cells = cc.min_cells;
    fill(roots_count, std::int32_t(0), 1);
    set_args(k_cluster_label.get(), root.get(), size.get(), min_cells, label.get(), roots.get(), roots_count.get());
    launch(k_cluster_label.get(), cells, wg);
    out_label.resize(cells);
    read(label, out_label.data(), cells * sizeof(std::int32_t), false);
    std::int32_t count = 0;
    read(roots_count, &count, sizeof(count));
    std::vector<std::int32_t> kept(std::size_t(std::max(0, count)));
    read(roots, kept.data(), kept.size() * sizeof(std::int32_t));
    std::sort(kept.begin(), kept.end());
    return kept;
  }

  // ---- positive obstacles -------------------------------------------------------------------

  std::vector<PositiveObstacle> fit_positive(const FrameLayers& frame, const std::vector<std::int32_t>& cluster_roots) {
    check_grid(frame.grid);
    const std::size_t clusters = cluster_roots.size();
    if (clusters == 0) return {};
    const std::size_t real_size = fp64 ? sizeof(double) : sizeof(float);
    for (Buffer* b : {&box_roots, &member_count, &member_start}) b->ensure(home, clusters * sizeof(std::int32_t));
    box_scratch.ensure(home, BOX_SCRATCH * cells * real_size);
    box_out.ensure(home, BOX_REALS * clusters * real_size);
    box_axis.ensure(home, BOX_AXIS_REALS * clusters * real_size);
    box_trig.ensure(home, (BOX_TRIG_REALS * clusters + BOX_FRAME_REALS) * real_size);
    write(box_roots, cluster_roots.data(), clusters * sizeof(std::int32_t));
    fill(member_count, std::int32_t(0), clusters);
    const int k = int(clusters), ox = frame.grid.origin.x(), oy = frame.grid.origin.y();
    set_args(k_box_slots.get(), box_roots.get(), k, slot_of.get());
    launch(k_box_slots.get(), clusters, wg);
    set_args(k_box_count.get(), label.get(), slot_of.get(), member_count.get(), member_rank.get());
    launch(k_box_count.get(), cells, wg);
    prefix_sum(member_count, member_start, k);
    set_args(k_box_scatter.get(), label.get(), slot_of.get(), member_rank.get(), member_start.get(), members.get());
    launch(k_box_scatter.get(), cells, wg);
    set_args(k_box_hull.get(), k, member_count.get(), member_start.get(), members.get(), f_offset_x.get(),
             f_offset_y.get(), ox, oy, box_scratch.get(), box_axis.get());
    // One work-item per cluster, each its own work-group: clusters differ wildly in size, and a
    // CPU device runs one work-group per thread.
    launch(k_box_hull.get(), clusters, 1);
    // The rectangles' yaws and their cosines and sines with the CPU's libm (see boxes.cl).
    const std::vector<double> axis = read_reals(box_axis, BOX_AXIS_REALS * clusters);
    std::vector<double> trig(BOX_TRIG_REALS * clusters + BOX_FRAME_REALS);
    for (std::size_t c = 0; c < clusters; ++c) {
      const double* a = axis.data() + BOX_AXIS_REALS * c;
      const double yaw = a[0] != 0 ? normalize_axis_yaw(std::atan2(a[2], a[1]) + (a[3] != 0 ? std::numbers::pi / 2 : 0.0)) : 0.0;
      double* cluster_trig = trig.data() + BOX_TRIG_REALS * c;
      cluster_trig[0] = yaw;
      cluster_trig[1] = std::cos(yaw);
      cluster_trig[2] = std::sin(yaw);
    }
    // Then what box_sides reads of the frame: where the sensor is, the face band.
    const Eigen::Vector3d sensor = frame.sensor();
    double* frame_reals = trig.data() + BOX_TRIG_REALS * clusters;
    frame_reals[0] = sensor.x();
    frame_reals[1] = sensor.y();
    frame_reals[2] = frame.face_band;
    write_reals(box_trig, trig.data(), trig.size());
    set_args(k_box_sides.get(), k, box_roots.get(), member_count.get(), member_start.get(), members.get(),
             label.get(), f_height.get(), f_ground.get(), f_moment_xx.get(), f_moment_xy.get(), f_moment_yy.get(), ox,
             oy, box_scratch.get(), box_trig.get(), box_out.get());
    launch(k_box_sides.get(), clusters, 1);
    const std::vector<double> out = read_reals(box_out, BOX_REALS * clusters);
    std::vector<PositiveObstacle> boxes(clusters);
    for (std::size_t c = 0; c < clusters; ++c) {
      const double* o = out.data() + BOX_REALS * c;
      PositiveObstacle& box = boxes[c];
      box.center = {o[0], o[1], o[2]};
      box.length = o[3];
      box.width = o[4];
      box.height = o[5];
      box.yaw = o[6];
      for (int j = 0; j < 4; ++j) box.footprint[std::size_t(j)] = {o[7 + 2 * j], o[8 + 2 * j]};
      box.ground_height = o[15];
      box.cells = int(o[16]);
    }
    return boxes;
  }
};

OpenClBackend::OpenClBackend(const Config& config, const OpenClOptions& options)
    : impl_(std::make_unique<Impl>(config, options)) {}
OpenClBackend::~OpenClBackend() = default;

IntegrateStats OpenClBackend::integrate(const PointCloudView& cloud, const Pose& pose) {
  return impl_->integrate(cloud, pose);
}
const ElevationMap& OpenClBackend::map() { return impl_->map(); }
void OpenClBackend::load_frame(FrameLayers& frame) { impl_->load_frame(frame); }
void OpenClBackend::segment_ground(const GroundConfig& config, const GroundPrior& prior, FrameLayers& frame) {
  impl_->segment_ground(config, prior, frame);
}
std::vector<std::int32_t> OpenClBackend::cluster_above(const FrameLayers& frame, const ClusterConfig& config,
                                                       std::vector<std::int32_t>& label) {
  return impl_->cluster_above(frame, config, label);
}
std::vector<PositiveObstacle> OpenClBackend::fit_positive(const FrameLayers& frame,
                                                          const std::vector<std::int32_t>& label,
                                                          const std::vector<std::int32_t>& roots) {
  // The labels the host made of cluster_above's (the joins across ring gaps, the size filter).
  upload_labels(label);
  return impl_->fit_positive(frame, roots);
}
const std::string& OpenClBackend::device_description() const { return impl_->device->choice().description; }
const SharedDevice& OpenClBackend::device() const { return *impl_->device; }
bool OpenClBackend::double_precision() const { return impl_->fp64; }
void OpenClBackend::upload_frame(const FrameLayers& frame) { impl_->upload_frame(frame); }
void OpenClBackend::upload_labels(const std::vector<std::int32_t>& label) {
  impl_->write(impl_->label, label.data(), std::min(label.size(), impl_->cells) * sizeof(std::int32_t));
}

}  // namespace relief::opencl

namespace relief {

std::unique_ptr<Backend> make_opencl_backend(const Config& config) {
  return std::make_unique<opencl::OpenClBackend>(config);
}

}  // namespace relief
