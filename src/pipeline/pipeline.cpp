#include "relief/pipeline.hpp"

#include <chrono>

#include "backend/backend.hpp"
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
  std::unique_ptr<Backend> backend;
  FrameLayers frame;
  DetectionLayers layers;

  explicit Impl(const Config& c) : config((validate(c), c)), backend(make_backend(c)) {}

  FrameResult detect(const Pose& pose, FrameResult result, Clock::time_point start) {
    auto t = Clock::now();
    backend->load_frame(frame);
    const Eigen::Vector3d sensor = pose.T_world_sensor.translation();
    frame.robot_xy = sensor.head<2>();
    frame.base_height = sensor.z() - config.robot.sensor_height;
    frame.sensor_height = config.robot.sensor_height;
    result.timing_ms.emplace_back("load", ms_since(t));

    t = Clock::now();
    backend->segment_ground(config.ground, {frame.robot_xy, frame.base_height, pose.T_world_sensor.linear().col(2)},
                            frame);
    result.timing_ms.emplace_back("ground", ms_since(t));

    t = Clock::now();
    const std::vector<std::int32_t> roots = backend->cluster_above(frame, config.cluster, layers.label);
    result.timing_ms.emplace_back("cluster", ms_since(t));

    t = Clock::now();
    result.positives = backend->fit_positive(frame, layers.label, roots);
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
    layers.size = frame.grid.size;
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
  const IntegrateStats stats = impl_->backend->integrate(cloud, pose);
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

const ElevationMap& Pipeline::map() const { return impl_->backend->map(); }
const DetectionLayers& Pipeline::layers() const { return impl_->layers; }
const Config& Pipeline::config() const { return impl_->config; }

}  // namespace relief
