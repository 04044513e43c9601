#pragma once
// The OpenCL backend: mapping, ground fitting, clustering and box fitting as kernels
// (kernels/*.cl) on any OpenCL 1.2 device, with the OpenMP backend's answers. The map and every
// intermediate layer live on the device across stages and frames; only what the shared CPU
// code needs comes back. docs/opencl.md describes the design.
#include <memory>
#include <optional>
#include <string>

#include "backend/backend.hpp"
#include "backend/opencl/cl_runtime.hpp"

namespace relief::opencl {

struct OpenClOptions {
  // Device selector (see select_device); nullopt reads the environment variable
  // RELIEF_OPENCL_DEVICE, and an unset variable picks the first GPU, else the first device.
  std::optional<std::string> device;
  // Builds the kernels in single precision even where the device has cl_khr_fp64 (the path a
  // device without doubles takes), to test it.
  bool force_fp32 = false;
};

class OpenClBackend final : public Backend {
 public:
  // Throws relief::Error for an invalid configuration (naming the key), when no device matches,
  // or when a kernel does not build (with the build log).
  explicit OpenClBackend(const Config& config, const OpenClOptions& options = {});
  ~OpenClBackend() override;

  std::string name() const override { return "opencl"; }
  IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose) override;
  const ElevationMap& map() override;
  void load_frame(FrameLayers& frame) override;
  void segment_ground(const GroundConfig& config, double gate, const GroundPrior& prior, FrameLayers& frame) override;
  std::vector<std::int32_t> cluster_above(const FrameLayers& frame, const ClusterConfig& config,
                                          std::vector<std::int32_t>& label) override;
  std::vector<PositiveObstacle> fit_positive(const FrameLayers& frame, const std::vector<std::int32_t>& label,
                                             const std::vector<std::int32_t>& roots) override;

  // "0:0 Portable Computing Language / pthread-... (CPU)"
  const std::string& device_description() const;
  // The device, its context and programs: the same object for every backend of the process on
  // that device.
  const SharedDevice& device() const;
  // Whether the kernels run in double precision where the CPU code does (cl_khr_fp64).
  bool double_precision() const;

  // The stages read the device's copy of the frame (what load_frame, segment_ground and
  // cluster_above left there; fit_positive sends the labels it is given). For tests on made-up
  // layers: replaces that copy with `frame`'s layers (height, free_height, offsets; ground and
  // cls when they are filled). The frame's grid must have the map's size.
  void upload_frame(const FrameLayers& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relief::opencl
