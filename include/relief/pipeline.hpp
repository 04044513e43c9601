#pragma once
// One frame end to end: mapping, ground, clustering, positive obstacles, negative obstacles and
// trenches, crossing assessment.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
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
  std::vector<float> ground;          // m, ground height (model) under every cell
  std::vector<CellClass> cls;
  std::vector<std::int32_t> label;    // cluster label of obstacle cells (-1: none)
};

struct FrameResult {
  std::vector<PositiveObstacle> positives;
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  std::vector<std::pair<std::string, double>> timing_ms;     // per stage, then "total"
  std::vector<std::pair<std::string, std::int64_t>> counters;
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
  // more than 1e5 m above or below the world origin, or a cloud over config.input.max_points.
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
