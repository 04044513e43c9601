// The OpenMP backend: the reference implementation of every data-parallel stage.
#include "backend/backend.hpp"
#include "cluster/clustering.hpp"

namespace relief {

namespace {

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(const Config& config) : mapper_(config) {}
  std::string name() const override { return "cpu"; }
  IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose) override {
    return mapper_.integrate(cloud, pose);
  }
  const ElevationMap& map() override { return mapper_.map(); }
  void load_frame(FrameLayers& frame) override {
    const ElevationMap& map = mapper_.map();
    const std::size_t cells = std::size_t(map.size()) * map.size();
    frame.grid = {map.size(), map.resolution(), map.origin_index()};
    frame.height_origin = map.height_origin();
    for (auto [layer, out] : {std::pair{Layer::height, &frame.height}, std::pair{Layer::variance, &frame.variance},
                              std::pair{Layer::free_height, &frame.free_height},
                              std::pair{Layer::free_crossing, &frame.free_crossing},
                              std::pair{Layer::offset_x, &frame.offset_x}, std::pair{Layer::offset_y, &frame.offset_y},
                              std::pair{Layer::moment_xx, &frame.moment_xx}, std::pair{Layer::moment_xy, &frame.moment_xy},
                              std::pair{Layer::moment_yy, &frame.moment_yy}}) {
      out->resize(cells);
      map.copy_layer(layer, out->data());
    }
  }
  void segment_ground(const GroundConfig& config, double gate, const GroundPrior& prior, FrameLayers& frame) override {
    const std::size_t cells = frame.height.size();
    frame.ground.resize(cells);
    frame.cls.resize(cells);
    relief::segment_ground(config, frame.grid, frame.height.data(), frame.variance.data(), gate, prior,
                           frame.ground.data(), frame.cls.data());
  }
  std::vector<std::int32_t> cluster_above(const FrameLayers& frame, const ClusterConfig& config,
                                          std::vector<std::int32_t>& label) override {
    above_.resize(frame.cls.size());
    for (std::size_t i = 0; i < above_.size(); ++i) above_[i] = frame.cls[i] == CellClass::above;
    return cluster_cells(frame.grid, above_, config.radius, config.min_cells, label);
  }
  std::vector<PositiveObstacle> fit_positive(const FrameLayers& frame, const std::vector<std::int32_t>& label,
                                             const std::vector<std::int32_t>& roots) override {
    return fit_positive_obstacles(frame, label, roots);
  }

 private:
  Mapper mapper_;
  std::vector<std::uint8_t> above_;
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(const Config& config) { return std::make_unique<CpuBackend>(config); }

}  // namespace relief
