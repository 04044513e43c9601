#pragma once
// One frame end to end: mapping, ground, clustering, positive obstacles, negative obstacles and
// trenches, crossing assessment.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "relief/config.hpp"
#include "relief/elevation_map.hpp"
#include "relief/mapper.hpp"
#include "relief/obstacles.hpp"

namespace relief {

enum class CellClass : std::uint8_t { unknown = 0, ground = 1, above = 2, below = 3 };

// Per-cell outputs of the detection stages, unwrapped row-major (index iy * size + ix) over the
// map at the time of the frame.
struct DetectionLayers {
  int size = 0;
  Eigen::Vector2i origin_index{0, 0};
  double height_origin = 0;           // m, world z that `ground` is measured from (the map's)
  std::vector<float> ground;          // m, ground height (model) under every cell
  std::vector<CellClass> cls;
  std::vector<std::int32_t> label;    // cluster label of obstacle cells (-1: none)
  // The planner grid, nav_msgs/OccupancyGrid's values (docs/json.md, "The planner grid"): 100
  // on the obstacles and holes the robot cannot cross, config.grid.crossable_cost on those it
  // can, 0 on the rest of what was seen, config.grid.unknown_cost (-1) where nothing was.
  std::vector<std::int8_t> cost;
};

// Wall time of each stage of one frame, in milliseconds. for_each visits them in pipeline order
// under their JSON names (docs/json.md), `total` last.
struct StageTimings {
  double mapping = 0;   // movement + measurement update (0 when the pose was refused)
  double load = 0;      // the map copied into the frame's unwrapped layers
  double ground = 0;
  double cluster = 0;
  double positive = 0;
  double negative = 0;  // holes and trenches
  double crossing = 0;  // the crossing rules and the planner grid
  double total = 0;     // the whole process() or detect() call

  template <typename F>
  void for_each(F&& visit) const {
    visit("mapping", mapping), visit("load", load), visit("ground", ground), visit("cluster", cluster);
    visit("positive", positive), visit("negative", negative), visit("crossing", crossing), visit("total", total);
  }
};

// What one frame counted: the mapper's IntegrateStats (a refused pose integrates nothing, so
// only points_in is set), then the pipeline's own counts. for_each visits every field under its
// JSON name (docs/json.md), in that order.
struct FrameCounters : IntegrateStats {
  std::int64_t poses_refused = 0;  // 1: the pose moved faster than config.pose allows
  std::int64_t map_resets = 0;     // 1: pose.relocalize_after refusals in a row cleared the map
  std::int64_t clusters = 0;       // clusters of obstacle cells before boxes were split or filtered

  template <typename F>
  void for_each(F&& visit) const {
    visit("points_in", points_in), visit("points_used", points_used);
    visit("rejected_nonfinite", rejected_nonfinite), visit("rejected_body", rejected_body);
    visit("rejected_range", rejected_range), visit("rejected_outside", rejected_outside);
    visit("cells_fused", cells_fused), visit("cells_reset", cells_reset);
    visit("cells_ignored_below", cells_ignored_below), visit("cells_seen_through", cells_seen_through);
    visit("rays_traced", rays_traced), visit("cells_cleared", cells_cleared);
    visit("poses_refused", poses_refused), visit("map_resets", map_resets), visit("clusters", clusters);
  }
  // Every field's value, in for_each's order.
  std::vector<std::int64_t> values() const {
    std::vector<std::int64_t> out;
    for_each([&](const char*, std::int64_t value) { out.push_back(value); });
    return out;
  }
  // The public headers are C++17, which has no defaulted comparisons.
  bool operator==(const FrameCounters& other) const { return values() == other.values(); }
  bool operator!=(const FrameCounters& other) const { return !(*this == other); }
};

struct FrameResult {
  std::vector<PositiveObstacle> positives;
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  StageTimings timing_ms;
  FrameCounters counters;
  // What went wrong in this frame without stopping it, one sentence each (a refused pose).
  std::vector<std::string> warnings;
};

// One Pipeline serves one thread at a time: a call to process() or detect() while another thread
// is inside either throws relief::Error instead of racing. A moved-from Pipeline throws
// relief::Error from every member but assignment and destruction. Running out of memory throws
// relief::Error naming the map and cloud sizes, not std::bad_alloc.
class Pipeline {
 public:
  // Throws relief::Error for an invalid configuration (naming the key) or an unavailable backend.
  // Allocates and touches what every frame reuses (it runs the detection stages once on the
  // empty map, so layers() describe that map until the first frame), and starts config.threads
  // OpenMP threads: the first frame costs what a later one does.
  explicit Pipeline(const Config& config);
  ~Pipeline();
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;

  // Integrates one scan and detects obstacles in the updated map. A pose that moved faster than
  // config.pose allows since the last accepted one (a localisation glitch) is refused: the scan
  // is not integrated, the map is not touched, the obstacles are those of the map as it was,
  // seen from the last accepted pose, and the result carries a warning and poses_refused = 1.
  // After pose.relocalize_after refusals in a row the map is cleared and the pose accepted
  // (map_resets = 1). Throws relief::Error for an invalid pose, a stamp that goes back, a pose
  // more than 1e9 m above or below the world origin, or a cloud over config.input.max_points.
  FrameResult process(const PointCloudView& cloud, const Pose& pose);
  // Runs only the detection stages on the current map, as seen from `pose`.
  FrameResult detect(const Pose& pose);

  const ElevationMap& map() const;
  const DetectionLayers& layers() const;
  const Config& config() const;

 private:
  struct Impl;
  Impl& impl(const char* caller) const;  // throws when moved from
  std::unique_ptr<Impl> impl_;
};

}  // namespace relief
