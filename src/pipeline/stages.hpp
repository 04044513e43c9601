#pragma once
// The detection stages after mapping, on the unwrapped layers of one frame.
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "map/grid.hpp"
#include "relief/config.hpp"
#include "relief/obstacles.hpp"
#include "relief/pipeline.hpp"

namespace relief {

struct FrameLayers {
  Grid grid;
  // Every height of the frame (layers, base_height, and the obstacles' heights until the pipeline
  // adds this back) is measured from world z = height_origin, the map's.
  double height_origin = 0;
  std::vector<float> height, variance, free_height, offset_x, offset_y;  // from the map
  // The map's free_crossing: where the rays went, without free_height's allowance for the pose's
  // noise. A frame may leave it empty; crossing() then reads free_height.
  std::vector<float> free_crossing;
  // The map's second moments of the offsets (Layer::moment_*); a frame may leave them empty, and
  // the box sides then read the centroids alone.
  std::vector<float> moment_xx, moment_xy, moment_yy;
  std::vector<float> ground;                                    // from ground segmentation
  std::vector<CellClass> cls;
  Eigen::Vector2d robot_xy = Eigen::Vector2d::Zero();
  double base_height = 0;  // z of the ground under the robot
  double sensor_height = 0;
  // m: a box side facing the sensor whose cell stands within this of the obstacle's top holds a
  // vertical face's top, the band in which one scan's points are fused with a cell's highest
  // (mapper.top_band_sigmas x sensor.range_sigma); negative: no side is read as a face.
  double face_band = -1;

  const float* crossing() const { return free_crossing.empty() ? free_height.data() : free_crossing.data(); }
  // Whether rays prove cell `i` a hole `depth` deep: never seen, and crossed more than `depth` below
  // the ground (free_height: the proof holds wherever the pose's noise may have put the rays).
  bool rays_prove_hole(int i, double depth) const {
    return cls[i] == CellClass::unknown && ground[i] - free_height[i] > depth;
  }

  // The sensor in the world: straight above the robot's ground by sensor_height.
  Eigen::Vector3d sensor() const { return {robot_xy.x(), robot_xy.y(), base_height + sensor_height}; }

  // Where the surface of a known cell ends towards its neighbour in direction `u` (a unit grid
  // axis): from the mean and the variance of its hits along u, the cover whose points, seen with
  // range noise, have them (the box sides' model, kernels/side_model.cl), or the face where u
  // points towards the sensor (a hole's far rim: the top of its far wall, seen from the front);
  // without the moment layers, the covered part reaches twice the centroid's offset past the far
  // side. Returns the point on that boundary (within about one noise spread inside the cell's
  // near side).
  Eigen::Vector2d surface_end(int index, const Eigen::Vector2d& u) const;

  // Puts the robot of `pose` on the loaded frame: robot_xy, base_height (from height_origin) and
  // sensor_height.
  void place_robot(const Pose& pose, double robot_sensor_height) {
    const Eigen::Vector3d sensor = pose.T_world_sensor.translation();
    robot_xy = sensor.head<2>();
    base_height = (sensor.z() - height_origin) - robot_sensor_height;
    sensor_height = robot_sensor_height;
  }
};

// Splits each cluster of `label` (every obstacle cell labelled, as cluster_cells labels with
// min_cells 1) where a low obstacle stands beside a tall one: cells within `radius` join only
// where the lower's height above the ground is at least `ratio` times the higher's
// (src/cluster/height_steps.cpp says which parts become clusters). Labels stay canonical.
// `scratch` holds its buffers from frame to frame, so that a steady pipeline allocates nothing.
struct HeightStepScratch {
  std::vector<Eigen::Vector2i> half, disc;  // the neighbour offsets, for `offsets_for`
  double offsets_for = -1;                  // the radius in cells they were made for
  std::vector<std::int32_t> part, size, own, separate_count, owner, smallest, queue, order, chained;
  std::vector<std::uint8_t> below, separate, body;
  std::vector<float> lowest, top;  // per part root: how high its lowest and highest cells stand
};
void split_at_height_steps(const FrameLayers& frame, double radius, double ratio, int min_cells,
                           std::vector<std::int32_t>& label, HeightStepScratch& scratch);

// Joins the clusters of `label` (every obstacle cell labelled with its cluster, as cluster_cells
// labels with min_cells 1) whose cells lie on one surface with unknown cells between them: cells
// that no lidar ring fell on, `spacing` rad being the largest angle between adjacent rings (0: no
// ring gaps), or that a nearer obstacle hid; `gate` is the σ of two heights that the rules allow
// (src/cluster/gaps.cpp says when). Across a ring gap only cells on one surface join, as within
// the radius (`step_ratio`, one_surface). Then drops the clusters under `min_cells` cells, as
// cluster_cells does, and returns the kept labels in increasing order; labels stay canonical.
// `links`, when given, gets the pairs of cells it joined, for a later split to keep together.
using GapLinks = std::vector<std::pair<std::int32_t, std::int32_t>>;
std::vector<std::int32_t> join_across_gaps(const FrameLayers& frame, double spacing, double gate, double step_ratio,
                                           int min_cells, std::vector<std::int32_t>& label,
                                           GapLinks* links = nullptr);

// Paper section 3.4 (positive): per cluster, hull -> minimum-area rectangle -> box.
std::vector<PositiveObstacle> fit_positive_obstacles(const FrameLayers& frame,
                                                     const std::vector<std::int32_t>& label,
                                                     const std::vector<std::int32_t>& roots);

// The box of one cluster: its cells `members`, labelled `root` in `label`; its length axis that of
// the hull's minimum-area rectangle, or `yaw` when given.
PositiveObstacle fit_box(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root,
                         const std::vector<int>& members, std::optional<double> yaw = std::nullopt);

// Refits each box that covers more cells seen as ground than min_cells along the edge of its hull
// that covers the least (a box fitted along the diagonal of two faces), then splits each cluster
// whose box still covers more than `max_ground_area` m² of them (an L-shaped wall, a kerb beside a
// parked car, a hedge along a bend) into parts with boxes of their own (src/geometry/non_convex.cpp
// says how); ground hidden behind the cluster's own cells where
// it moved in (a crossing car's road) does not count. A part whose cells no longer join, within
// `radius` or across the `links` of join_across_gaps, is as many clusters, those under min_cells
// dropped. A part's label is its smallest cell index; `roots`
// and `positives` stay one box per root, in increasing order of root.
void split_non_convex(const FrameLayers& frame, double max_ground_area, int min_cells, double radius,
                      const GapLinks& links, std::vector<std::int32_t>& label, std::vector<std::int32_t>& roots,
                      std::vector<PositiveObstacle>& positives);

// Joins each box that lies inside the footprint of a larger one, its top no more than
// above_threshold over that one's, to it: its cells take the covering root, and it leaves `roots`
// and `positives`, which stay one box per root in order (src/geometry/covered_boxes.cpp says why).
void merge_covered_boxes(double above_threshold, std::vector<std::int32_t>& label, std::vector<std::int32_t>& roots,
                         std::vector<PositiveObstacle>& positives);

// Drops the boxes whose cluster's top is less than above_threshold, or less than `gate` σ, over
// the median height of the known ground beside it (the ground model sank under flat ground, or
// pose noise), and unlabels their cells. `positives` holds one box per root, in order.
void keep_standing_out(const FrameLayers& frame, double above_threshold, double step_rise, double gate,
                       std::vector<std::int32_t>& label,
                       const std::vector<std::int32_t>& roots, std::vector<PositiveObstacle>& positives);

// Flags the extents of each box that the map cannot show (src/geometry/unseen_extent.cpp): its
// length or width where most of its cluster's cells stand no lower than the sensor, by `gate` σ of
// their heights or by sensor.vertical_resolution (rad, the largest angle between beams) times
// their distance, and no face along the axis is in view, or where a nearer obstacle hides what
// lies beyond an end along it, or the map ends there; its height where a cell reaches the highest
// beam (sensor.top_elevation), within `gate` σ. `positives` holds one box per root, in order.
void mark_unseen_extents(const FrameLayers& frame, double gate, const SensorModel& sensor,
                         const std::vector<std::int32_t>& label,
                         const std::vector<std::int32_t>& roots, std::vector<PositiveObstacle>& positives);

// The cells of each reported hole, for the planner grid: per record of the frame's negatives and
// trenches (same order), the indices of its cells.
struct HoleCells {
  std::vector<std::vector<int>> negatives, trenches;
};

// Drops the negative obstacles and trenches whose floor was seen less deep than `gate` σ of the
// heights at their edge (the rim and what is below it, each with the edge cells' variance): far
// away, where pose noise moves each lidar ring by centimetres, a floor a few centimetres below the
// ground is no hole. A depth that rays prove (a floor never seen) is kept, and so is a hole that
// rays prove at `config.min_cells` of its `cells` (FrameLayers::rays_prove_hole, by
// `config.hole_depth`): every proof already allows for the pose's noise. Drops the dropped records'
// cells from `cells` too (one list per record, as detect_holes fills it).
void keep_deeper_than_noise(const FrameLayers& frame, double gate, const NegativeConfig& config,
                            std::vector<NegativeObstacle>& negatives, std::vector<Trench>& trenches,
                            HoleCells& cells);


// Paper section 3.4 (negative and trench): discovery from absent or low cells proven by the line
// of sight, edge by eq. 9, type confirmation beyond the edge.
// With `cells`, records each one's cells there.
void detect_holes(const FrameLayers& frame, const NegativeConfig& negative, const RobotConfig& robot,
                  std::vector<NegativeObstacle>& negatives, std::vector<Trench>& trenches,
                  HoleCells* cells = nullptr);

// The planner grid (docs/json.md, "The planner grid"), nav_msgs/OccupancyGrid's values per cell:
// 100 for the cells of an obstacle or hole the robot cannot cross and config.crossable_cost for
// those it can (the higher where two overlap); else 0 for a seen cell and config.unknown_cost for
// one never seen. A box covers the cells whose centres lie in its footprint, a hole or trench its
// own cells (`holes`, most of them unseen). Run after assess_crossing.
void planner_grid(const FrameLayers& frame, const FrameResult& result, const HoleCells& holes,
                  const GridConfig& config, std::vector<std::int8_t>& cost);

// The paper's condition analysis of obstacle crossing, against the robot's geometry.
void assess_crossing(const RobotConfig& robot, FrameResult& result);

}  // namespace relief
