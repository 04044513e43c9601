// Host side of the OpenCL backend: the stages (stages.hpp), one class each on this backend's
// queue, launched in the order of the OpenMP code they mirror.
#include "backend/opencl/opencl_backend.hpp"

#include <cstdlib>
#include <limits>

#include "backend/opencl/device_queue.hpp"
#include "backend/opencl/layouts.hpp"
#include "backend/opencl/stages.hpp"
#include "relief/error.hpp"

namespace relief::opencl {

namespace {

static_assert(CLASS_UNKNOWN == int(CellClass::unknown) && CLASS_GROUND == int(CellClass::ground) &&
                  CLASS_ABOVE == int(CellClass::above) && CLASS_BELOW == int(CellClass::below),
              "kernels/layouts.cl's class codes are relief::CellClass's");

std::string device_selector(const OpenClOptions& options) {
  if (options.device) return *options.device;
  if (const char* env = std::getenv("RELIEF_OPENCL_DEVICE")) return env;
  return "";
}

// The map's host mirror, made before anything touches the device: its guards (map.max_cells)
// refuse a map that cannot fit, and its size is what the programs are built for.
ElevationMap make_mirror(const Config& config) {
  validate(config);
  ElevationMap mirror(config.map.resolution, config.map.length, std::int64_t(config.map.max_cells));
  const std::size_t cells = std::size_t(mirror.size()) * std::size_t(mirror.size());
  if (cells > std::size_t(std::numeric_limits<std::int32_t>::max()))
    throw Error("backend 'opencl': map.length: " + std::to_string(cells) + " cells exceed the int32 cell index");
  return mirror;
}

}  // namespace

struct OpenClBackend::Impl {
  Config config;
  ElevationMap mirror;
  DeviceQueue queue;
  PrefixSum prefix_sum;
  FrameBuffers frame;
  MappingStage mapping;
  GroundStage ground;
  ClusterStage clusters;
  BoxStage boxes;

  Impl(const Config& c, const OpenClOptions& options)
      : config(c),
        mirror(make_mirror(c)),
        queue(device_selector(options), options.force_fp32, mirror.size(), mirror.resolution()),
        prefix_sum(queue),
        frame(queue),
        mapping(queue, prefix_sum, config, mirror),
        ground(queue),
        clusters(queue),
        boxes(queue, prefix_sum) {}

  void check_grid(const Grid& grid) const {
    if (grid.size != queue.n())
      throw Error("backend 'opencl': a frame of " + std::to_string(grid.size) + " cells per side on a map of " +
                  std::to_string(queue.n()));
  }

  void upload_frame(const FrameLayers& layers) {
    check_grid(layers.grid);
    const std::size_t cells = queue.cells();
    for (auto [in, buffer] : {std::pair{&layers.height, &frame.height}, std::pair{&layers.variance, &frame.variance},
                              std::pair{&layers.free_height, &frame.free_height},
                              std::pair{&layers.offset_x, &frame.offset_x},
                              std::pair{&layers.offset_y, &frame.offset_y},
                              std::pair{&layers.ground, &frame.ground}})
      if (in->size() == cells) queue.write(*buffer, in->data(), cells * sizeof(float));
    // A frame made without the moment layers: the box sides read them as unknown (NaN).
    for (auto [in, buffer] : {std::pair{&layers.moment_xx, &frame.moment_xx},
                              std::pair{&layers.moment_xy, &frame.moment_xy},
                              std::pair{&layers.moment_yy, &frame.moment_yy}}) {
      if (in->size() == cells)
        queue.write(*buffer, in->data(), cells * sizeof(float));
      else
        queue.fill(*buffer, std::numeric_limits<float>::quiet_NaN(), cells);
    }
    if (layers.cls.size() == cells) queue.write(frame.cls, layers.cls.data(), cells);
  }
};

OpenClBackend::OpenClBackend(const Config& config, const OpenClOptions& options)
    : impl_(std::make_unique<Impl>(config, options)) {}
OpenClBackend::~OpenClBackend() = default;

IntegrateStats OpenClBackend::integrate(const PointCloudView& cloud, const Pose& pose) {
  return impl_->mapping.integrate(cloud, pose);
}
const ElevationMap& OpenClBackend::map() { return impl_->mapping.map(); }
void OpenClBackend::load_frame(FrameLayers& frame) { impl_->mapping.load(impl_->frame, frame); }
void OpenClBackend::segment_ground(const GroundConfig& config, double gate, const GroundPrior& prior,
                                   FrameLayers& frame) {
  impl_->check_grid(frame.grid);
  impl_->ground.run(config, gate, prior, impl_->frame, frame);
}
std::vector<std::int32_t> OpenClBackend::cluster_above(const FrameLayers& frame, const ClusterConfig& config,
                                                       std::vector<std::int32_t>& label) {
  impl_->check_grid(frame.grid);
  return impl_->clusters.run(impl_->frame, config, frame.grid.resolution, label);
}
std::vector<PositiveObstacle> OpenClBackend::fit_positive(const FrameLayers& frame,
                                                          const std::vector<std::int32_t>& label,
                                                          const std::vector<std::int32_t>& roots) {
  impl_->check_grid(frame.grid);
  // The labels the host made of cluster_above's (the joins across ring gaps, the size filter).
  return impl_->boxes.run(impl_->frame, frame, label, roots);
}
const std::string& OpenClBackend::device_description() const { return impl_->queue.device().choice().description; }
const SharedDevice& OpenClBackend::device() const { return impl_->queue.device(); }
bool OpenClBackend::double_precision() const { return impl_->queue.fp64(); }
void OpenClBackend::upload_frame(const FrameLayers& frame) { impl_->upload_frame(frame); }

}  // namespace relief::opencl

namespace relief {

std::unique_ptr<Backend> make_opencl_backend(const Config& config) {
  return std::make_unique<opencl::OpenClBackend>(config);
}

}  // namespace relief
