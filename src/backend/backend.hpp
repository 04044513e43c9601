#pragma once
// The one seam between the pipeline and the data-parallel stages: mapping, ground fitting,
// clustering and per-cluster box fitting. `cpu` (OpenMP) and `opencl` implement it with the same
// answers; the negative/trench logic and crossing assessment are shared code after it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ground/ground_segmentation.hpp"
#include "pipeline/stages.hpp"
#include "relief/config.hpp"
#include "relief/mapper.hpp"

namespace relief {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  // Movement update, recentring and measurement update of one scan (Mapper::integrate's contract).
  virtual IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose) = 0;
  // The map as the host sees it (an OpenCL backend reads it back on this call).
  virtual const ElevationMap& map() = 0;
  // Fills frame.grid, frame.height_origin and the map layers of `frame` (height, free_height,
  // offset_x, offset_y).
  virtual void load_frame(FrameLayers& frame) = 0;
  // segment_ground on the loaded frame (`gate`: mapper.mahalanobis_gate): fills frame.ground and
  // frame.cls.
  virtual void segment_ground(const GroundConfig& config, double gate, const GroundPrior& prior,
                              FrameLayers& frame) = 0;
  // cluster_cells over the cells of class `above`.
  virtual std::vector<std::int32_t> cluster_above(const FrameLayers& frame, const ClusterConfig& config,
                                                  std::vector<std::int32_t>& label) = 0;
  virtual std::vector<PositiveObstacle> fit_positive(const FrameLayers& frame, const std::vector<std::int32_t>& label,
                                                     const std::vector<std::int32_t>& roots) = 0;
};

std::unique_ptr<Backend> make_cpu_backend(const Config& config);
// Throws relief::Error when no OpenCL device matches (config.backend "opencl"); never falls back.
std::unique_ptr<Backend> make_opencl_backend(const Config& config);
// config.backend: "cpu", "opencl", or "auto" (OpenCL where a device exists, else the CPU with one
// notice on stderr). The environment variable RELIEF_BACKEND, when set, replaces "auto".
std::unique_ptr<Backend> make_backend(const Config& config);

}  // namespace relief
