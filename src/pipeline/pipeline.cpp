#include "relief/pipeline.hpp"

#include <chrono>

#include "ground/ground_segmentation.hpp"
#include "cluster/clustering.hpp"
#include "pipeline/stages.hpp"
#include "relief/error.hpp"

namespace relief {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
}  // namespace

struct Pipeline::Impl {
  Config config;
  Mapper mapper;
  FrameLayers frame;
  DetectionLayers layers;
  std::vector<std::uint8_t> above;

  explicit Impl(const Config& c) : config(c), mapper(c) {
    if (c.backend == "opencl")
      throw Error("backend 'opencl': this build of relief has no OpenCL backend");
  }

  FrameResult detect(const Pose& pose, FrameResult result, Clock::time_point start) {
    const ElevationMap& map = mapper.map();
    const int n = map.size();
    const std::size_t cells = std::size_t(n) * n;
    auto t = Clock::now();
    frame.grid = {n, map.resolution(), map.origin_index()};
    for (auto* v : {&frame.height, &frame.free_height, &frame.offset_x, &frame.offset_y, &frame.ground})
      v->resize(cells);
    frame.cls.resize(cells);
    map.copy_layer(Layer::height, frame.height.data());
    map.copy_layer(Layer::free_height, frame.free_height.data());
    map.copy_layer(Layer::offset_x, frame.offset_x.data());
    map.copy_layer(Layer::offset_y, frame.offset_y.data());
    const Eigen::Vector3d sensor = pose.T_world_sensor.translation();
    frame.robot_xy = sensor.head<2>();
    frame.base_height = sensor.z() - config.robot.sensor_height;
    frame.sensor_height = config.robot.sensor_height;

    segment_ground(config.ground, frame.grid, frame.height.data(),
                   {frame.robot_xy, frame.base_height, pose.T_world_sensor.linear().col(2)},
                   frame.ground.data(), frame.cls.data());
    result.timing_ms.emplace_back("ground", ms_since(t));

    t = Clock::now();
    above.resize(cells);
    for (std::size_t i = 0; i < cells; ++i) above[i] = frame.cls[i] == CellClass::above;
    const std::vector<std::int32_t> roots =
        cluster_cells(frame.grid, above, config.cluster.radius, config.cluster.min_cells, layers.label);
    result.timing_ms.emplace_back("cluster", ms_since(t));

    t = Clock::now();
    result.positives = fit_positive_obstacles(frame, layers.label, roots);
    result.timing_ms.emplace_back("positive", ms_since(t));

    t = Clock::now();
    detect_holes(frame, config.negative, config.robot, result.negatives,
                 result.trenches);
    result.timing_ms.emplace_back("negative", ms_since(t));

    t = Clock::now();
    assess_crossing(config.robot, result);
    result.timing_ms.emplace_back("crossing", ms_since(t));
    result.timing_ms.emplace_back("total", ms_since(start));
    result.counters.emplace_back("clusters", std::int64_t(roots.size()));
    result.counters.emplace_back("known_cells", map.known_cells());

    layers.size = n;
    layers.origin_index = frame.grid.origin;
    layers.ground = frame.ground;
    layers.cls = frame.cls;
    return result;
  }
};

Pipeline::Pipeline(const Config& config) : impl_(std::make_unique<Impl>(config)) {}
Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;

FrameResult Pipeline::process(const PointCloudView& cloud, const Pose& pose) {
  const auto start = Clock::now();
  FrameResult result;
  const IntegrateStats stats = impl_->mapper.integrate(cloud, pose);
  result.timing_ms.emplace_back("mapping", ms_since(start));
  result.counters = {{"points_in", stats.points_in},
                     {"points_used", stats.points_used},
                     {"rejected_nonfinite", stats.rejected_nonfinite},
                     {"rejected_range", stats.rejected_range},
                     {"rejected_outside", stats.rejected_outside},
                     {"cells_fused", stats.cells_fused},
                     {"cells_reset", stats.cells_reset},
                     {"cells_ignored_below", stats.cells_ignored_below},
                     {"rays_traced", stats.rays_traced},
                     {"cells_cleared", stats.cells_cleared}};
  return impl_->detect(pose, std::move(result), start);
}

FrameResult Pipeline::detect(const Pose& pose) {
  validate(pose);
  return impl_->detect(pose, FrameResult{}, Clock::now());
}

const ElevationMap& Pipeline::map() const { return impl_->mapper.map(); }
const DetectionLayers& Pipeline::layers() const { return impl_->layers; }
const Config& Pipeline::config() const { return impl_->config; }

}  // namespace relief
