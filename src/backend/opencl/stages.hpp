#pragma once
// The OpenCL backend's stages, one class each, every one owning its kernels and buffers on the
// backend's DeviceQueue (docs/opencl.md, "What runs where"). OpenClBackend strings them together.
#include <cstdint>
#include <vector>

#include "backend/opencl/device_queue.hpp"
#include "ground/ground_segmentation.hpp"
#include "pipeline/stages.hpp"
#include "relief/config.hpp"
#include "relief/elevation_map.hpp"
#include "relief/mapper.hpp"

namespace relief::opencl {

// Section 3.1: the movement update (eq. 5), recentring, the measurement update (eqs. 3-4, the
// ray walk and the gated fusion) on the map in circular-buffer order, which stays on the device;
// and the unwrapped frame the detection stages start from.
class MappingStage {
 public:
  // `mirror` is the map's host copy, made first (its size is the programs'); the stage keeps it.
  MappingStage(const DeviceQueue& queue, PrefixSum& prefix_sum, const Config& config, ElevationMap& mirror);
  IntegrateStats integrate(const PointCloudView& cloud, const Pose& pose);
  // The host mirror with the device's layers copied into it.
  const ElevationMap& map();
  // Unwraps the map into `buffers` and reads the layers the host stages need into `frame`.
  void load(FrameBuffers& buffers, FrameLayers& frame);

 private:
  void ensure_points(std::size_t count);
  void upload_points(const PointCloudView& cloud);
  void movement_update(const Pose& pose);
  void clear(int gx0, int gy0, int width, int rows, int skip_lo, int skip_hi);
  void recentre(const Eigen::Vector2i& old_origin, const Eigen::Vector2i& new_origin);
  void move_height_origin(double origin);

  const DeviceQueue& q_;
  PrefixSum& prefix_sum_;
  const Config& config_;
  KernelHandle k_movement_, k_clear_, k_measure_, k_scatter_, k_fuse_, k_tile_tops_, k_tile_top_all_, k_walk_,
      k_unwrap_;
  // The map (circular buffer, storage-slot order) and its host mirror, which keeps the origin
  // and receives the layers when map() is asked for.
  Buffer height_, variance_, free_height_, free_crossing_, offset_x_, offset_y_, moment_xx_, moment_xy_,
      moment_yy_;
  ElevationMap& mirror_;
  detail::PoseHistory history_;
  // Per scan; they grow with the largest scan.
  Buffer points_, point_cell_, measured_, rank_, bucketed_;
  std::size_t point_capacity_ = 0;
  // The ray walk's summaries and per-cell marks.
  Buffer tile_top_, tile_free_, sector_table_, sector_free_, seen_through_;
  int walk_tiles_ = 0;  // walk tiles per side
  Buffer bucket_count_, bucket_start_, counters_, params_;
};

// Section 3.2: GPF per ground tile, ring by ring outward from the robot, then the blend of the
// tile planes and the classes.
class GroundStage {
 public:
  explicit GroundStage(const DeviceQueue& queue);
  void run(const GroundConfig& config, double gate, const GroundPrior& prior, FrameBuffers& buffers,
           FrameLayers& frame);

 private:
  const DeviceQueue& q_;
  KernelHandle k_tiles_, k_blend_;
  Buffer params_, ints_, tile_plane_, tile_flags_, residual_, lowest_;
};

// Section 3.3: connected components of the obstacle cells.
class ClusterStage {
 public:
  explicit ClusterStage(const DeviceQueue& queue);
  // Labels every obstacle cell with its cluster's root (-1 elsewhere) into `label`; returns the
  // roots of the clusters of at least config.min_cells cells, sorted.
  std::vector<std::int32_t> run(const FrameBuffers& buffers, const ClusterConfig& config, double resolution,
                                std::vector<std::int32_t>& label);

 private:
  void set_offsets(double radius, double resolution);

  const DeviceQueue& q_;
  KernelHandle k_init_, k_merge_, k_resolve_, k_label_;
  Buffer parent_, root_, size_, label_, offsets_;
  double offsets_radius_ = -1;
  int offset_count_ = 0;
};

// Section 3.4: per cluster, the convex hull, the minimum-area rectangle and the box with its
// sides placed (kernels/side_model.cl).
class BoxStage {
 public:
  BoxStage(const DeviceQueue& queue, PrefixSum& prefix_sum);
  // The boxes of the clusters `roots` of `label` (the host's labels, after the joins across ring
  // gaps).
  std::vector<PositiveObstacle> run(const FrameBuffers& buffers, const FrameLayers& frame,
                                    const std::vector<std::int32_t>& label, const std::vector<std::int32_t>& roots);

 private:
  const DeviceQueue& q_;
  PrefixSum& prefix_sum_;
  KernelHandle k_slots_, k_count_, k_scatter_, k_hull_, k_estimates_, k_finish_;
  Buffer label_, box_roots_, member_count_, member_start_, slot_of_, member_rank_, members_, member_cluster_,
      scratch_, cluster_, frame_reals_, out_;
};

}  // namespace relief::opencl
