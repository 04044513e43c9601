#include "relief/pipeline.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <new>
#include <optional>

#include "backend/backend.hpp"
#include "parallel/thread_scope.hpp"
#include "pipeline/stages.hpp"
#include "relief/error.hpp"

namespace relief {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string format(const char* pattern, double a, double b, double c) {
  char text[256];
  std::snprintf(text, sizeof(text), pattern, a, b, c);
  return text;
}

// Why `pose` cannot follow `last` (the last accepted pose), or nothing when it can: it moved or
// turned faster than config.pose allows. Each limit gets three σ of the two poses' own
// uncertainty on top, so that a localiser's jitter at a standstill is never a glitch.
std::optional<std::string> implausible_motion(const PoseConfig& limits, const Pose& last, const Pose& pose) {
  const double dt = std::max(0.0, pose.stamp - last.stamp);
  const Eigen::Vector3d step = pose.T_world_sensor.translation() - last.T_world_sensor.translation();
  const Eigen::Matrix<double, 6, 6> cov = pose.covariance + last.covariance;
  const double slack_xy = 3 * std::sqrt(std::max(0.0, cov(0, 0) + cov(1, 1)));
  const double slack_z = 3 * std::sqrt(std::max(0.0, cov(2, 2)));
  const double slack_angle = 3 * std::sqrt(std::max(0.0, cov(3, 3) + cov(4, 4) + cov(5, 5)));
  const double xy = step.head<2>().norm(), z = std::abs(step.z());
  const double turn = Eigen::AngleAxisd(last.T_world_sensor.linear().transpose() * pose.T_world_sensor.linear()).angle();
  if (xy > limits.max_speed * dt + slack_xy)
    return format("pose refused: it moved %.3g m along the ground in %.3g s (pose.max_speed %.3g m/s)", xy, dt,
                  limits.max_speed);
  if (z > limits.max_vertical_speed * dt + slack_z)
    return format("pose refused: it moved %.3g m up or down in %.3g s (pose.max_vertical_speed %.3g m/s)", z, dt,
                  limits.max_vertical_speed);
  if (turn > limits.max_turn_rate * dt + slack_angle)
    return format("pose refused: it turned %.3g rad in %.3g s (pose.max_turn_rate %.3g rad/s)", turn, dt,
                  limits.max_turn_rate);
  return std::nullopt;
}
FrameCounters frame_counters(const IntegrateStats& stats, std::int64_t refused, std::int64_t resets) {
  FrameCounters counters;
  static_cast<IntegrateStats&>(counters) = stats;
  counters.poses_refused = refused;
  counters.map_resets = resets;
  return counters;
}

// The map's float heights are measured from its height origin, so a pose's z is used in double
// only, where its step at this height is still 0.12 µm. A pose farther up or down (2.6 times the
// Moon's distance) is an error, not a place, and is refused rather than mapped.
constexpr double kMaxAbsHeight = 1e9;  // m

void check_height(const Pose& pose) {
  const double z = pose.T_world_sensor.translation().z();
  if (std::abs(z) > kMaxAbsHeight) {
    char text[160];
    std::snprintf(text, sizeof(text), "pose: z = %.6g m is beyond ±%.6g m, which no robot reaches", z, kMaxAbsHeight);
    throw Error(text);
  }
}

// Detection at a pose reads the map from the pose's cell, an int. ElevationMap::move_to refuses a
// position more than kAddressableCells from the world origin; process() meets that refusal (or the
// motion limits) before it maps, and detect(), which moves nothing, must refuse the same positions
// itself: beyond them the cell index overflows, and each backend would read a different cell.
void check_position(const Pose& pose, double resolution) {
  const double limit = kAddressableCells * resolution;
  for (int axis = 0; axis < 2; ++axis) {
    const double v = pose.T_world_sensor.translation()[axis];
    if (std::abs(v) > limit) {
      char text[200];
      std::snprintf(text, sizeof(text),
                    "pose: %c = %.6g m is beyond the addressable range, ±%.6g m (1e9 cells of %.6g m)", "xy"[axis], v,
                    limit, resolution);
      throw Error(text);
    }
  }
}

// The stages measure heights from the map's height origin; the obstacles report world z. Depths,
// spans and box heights are differences and stay as they are.
void to_world_heights(double height_origin, FrameResult& result) {
  for (PositiveObstacle& box : result.positives) {
    box.center.z() += height_origin;
    box.ground_height += height_origin;
  }
  for (NegativeObstacle& hole : result.negatives) hole.edge.base_height += height_origin;
  for (Trench& trench : result.trenches) trench.edge.base_height += height_origin;
}

// What one frame needs in memory, for the message of an allocation that failed.
std::string memory_context(const Config& config, std::size_t points) {
  const double side = std::round(config.map.length / config.map.resolution);
  const double cells = side * side;
  // The map's layers plus the frame's copies of them, the ground, the class and the label.
  const double mib = cells * (2 * kLayerCount * 4.0 + 4 + 1 + 4) / (1024.0 * 1024.0);
  char text[256];
  std::snprintf(text, sizeof(text), "a map of %.0f cells (map.length %.6g m at map.resolution %.6g m, about %.0f MiB of layers)",
                cells, config.map.length, config.map.resolution, mib);
  std::string out = text;
  if (points) out += " and a cloud of " + std::to_string(points) + " points (" +
                     std::to_string(points * 3 * sizeof(float) >> 20) + " MiB of coordinates)";
  return out;
}

// How far robot.sensor_height may be from where the ground lies before the first scan says so: twice
// ground.seed_band's default, beyond which the tiles' seeds fall outside the band around the
// predicted ground, and more than the ground 3 m away rises on a 10 % slope.
constexpr double kSensorHeightTolerance = 0.3;  // m

// How far below the sensor the ground around it lies, from one scan: the most crowded 5 cm band
// of height (in the world's vertical, from the pose's rotation) among the returns 3-15 m away,
// where a spinning lidar's lowest rings reach the ground from any common mount (an HDL-64E 1.73 m
// up from 3.8 m, a VLP-16 0.8 m up from 3 m). None when fewer than 500 returns lie there, or the
// band holds less than a fifth of them (no ground to speak of: a wall, a crowd).
std::optional<double> ground_below_sensor(const PointCloudView& cloud, const Eigen::Matrix3d& rotation) {
  constexpr double kBin = 0.05, kLowest = -5.0;  // m
  constexpr int kBins = 100;                     // -5 to 0 m
  std::array<int, kBins> count{};
  int near = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = rotation * cloud[i].cast<double>();
    const double range = p.head<2>().norm();
    if (!p.allFinite() || range < 3 || range > 15) continue;
    ++near;
    const int bin = int(std::floor((p.z() - kLowest) / kBin));
    if (bin >= 0 && bin < kBins) ++count[std::size_t(bin)];
  }
  const auto most = std::max_element(count.begin(), count.end());
  if (near < 500 || 5 * *most < near) return std::nullopt;
  return -(kLowest + (double(most - count.begin()) + 0.5) * kBin);
}

}  // namespace

struct Pipeline::Impl {
  Config config;
  std::unique_ptr<Backend> backend;
  FrameLayers frame;
  DetectionLayers layers;
  HeightStepScratch height_steps;  // split_at_height_steps' buffers, kept from frame to frame
  GapLinks gap_links;              // join_across_gaps' joins, for split_non_convex
  std::optional<Pose> last_accepted;  // the motion check's reference
  detail::PoseHistory stamps;         // of the accepted poses
  int refused_in_a_row = 0;
  bool sensor_height_checked = false;  // the first scan with ground in it was compared with the configuration
  std::atomic<bool> busy{false};  // set while process() or detect() runs (the two-thread guard)

  // The first frame allocates and touches what every later frame reuses: the frame's layers and
  // the detection stages' buffers (run once on the empty map, seen from the origin), and
  // OpenMP's threads. Without it the first frame's load and negative stages took about 5x a later
  // frame's: fresh allocations fault page by page (docs/benchmarks.md, "First frame").
  explicit Impl(const Config& c) : config((validate(c), c)), backend(make_backend(c)) {
    const ThreadScope threads(config.threads);
    detect(Pose(), FrameResult{}, Clock::now());
  }

  FrameResult process(const PointCloudView& cloud, const Pose& pose);

  FrameResult detect(const Pose& pose, FrameResult result, Clock::time_point start) {
    auto t = Clock::now();
    backend->load_frame(frame);
    frame.place_robot(pose, config.robot.sensor_height);
    frame.face_band = config.mapper.top_band_sigmas * config.sensor.range_sigma;
    result.timing_ms.load = ms_since(t);

    t = Clock::now();
    backend->segment_ground(config.ground, config.mapper.mahalanobis_gate,
                            {frame.robot_xy, frame.base_height, pose.T_world_sensor.linear().col(2)}, frame);
    result.timing_ms.ground = ms_since(t);

    t = Clock::now();
    // Every cluster, however small, split at height steps, then the joins across ring gaps and
    // shadows, then the size filter.
    ClusterConfig every = config.cluster;
    every.min_cells = 1;
    backend->cluster_above(frame, every, layers.label);
    split_at_height_steps(frame, config.cluster.radius, config.cluster.step_ratio, config.cluster.min_cells,
                          layers.label, height_steps);
    std::vector<std::int32_t> roots =
        join_across_gaps(frame, config.sensor.vertical_resolution, config.mapper.mahalanobis_gate,
                         config.cluster.step_ratio, config.cluster.min_cells, layers.label, &gap_links);
    const std::int64_t clusters = std::int64_t(roots.size());
    result.timing_ms.cluster = ms_since(t);

    t = Clock::now();
    result.positives = backend->fit_positive(frame, layers.label, roots);
    split_non_convex(frame, config.cluster.max_ground_area, config.cluster.min_cells, config.cluster.radius,
                     gap_links, layers.label, roots, result.positives);
    merge_covered_boxes(config.ground.above_threshold, layers.label, roots, result.positives);
    // Before keep_standing_out, which drops boxes but keeps `roots`.
    mark_unseen_extents(frame, config.mapper.mahalanobis_gate, config.sensor, layers.label, roots,
                        result.positives);
    keep_standing_out(frame, config.ground.above_threshold, ground_step_rise(config.ground, frame.grid.resolution),
                      config.mapper.mahalanobis_gate, layers.label, roots, result.positives);
    result.timing_ms.positive = ms_since(t);

    t = Clock::now();
    HoleCells hole_cells;
    detect_holes(frame, config.negative, config.robot, result.negatives, result.trenches, &hole_cells);
    keep_deeper_than_noise(frame, config.mapper.mahalanobis_gate, config.negative, result.negatives,
                           result.trenches, hole_cells);
    result.timing_ms.negative = ms_since(t);

    t = Clock::now();
    assess_crossing(config.robot, result);
    planner_grid(frame, result, hole_cells, config.grid, layers.cost);
    result.timing_ms.crossing = ms_since(t);
    to_world_heights(frame.height_origin, result);
    result.timing_ms.total = ms_since(start);
    result.counters.clusters = clusters;  // before the non-convex ones were split
    layers.size = frame.grid.size;
    layers.origin_index = frame.grid.origin;
    layers.height_origin = frame.height_origin;
    layers.ground = frame.ground;
    layers.cls = frame.cls;
    return result;
  }
};

Pipeline::Pipeline(const Config& config) {
  validate(config);  // before memory_context reads the geometry
  try {
    impl_ = std::make_unique<Impl>(config);
  } catch (const std::bad_alloc&) {
    throw Error("Pipeline: out of memory for " + memory_context(config, 0));
  }
}
Pipeline::~Pipeline() = default;
Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;

namespace {
// One caller at a time: a second thread inside process() or detect() would race on the map and
// the per-frame buffers (heap corruption, not a wrong answer), so it is refused instead.
class OneCaller {
 public:
  OneCaller(std::atomic<bool>& busy, const char* what) : busy_(busy) {
    if (busy_.exchange(true, std::memory_order_acquire))
      throw Error(std::string("Pipeline::") + what +
                  ": called while another thread is inside this pipeline; give each thread its own Pipeline");
  }
  ~OneCaller() { busy_.store(false, std::memory_order_release); }
  OneCaller(const OneCaller&) = delete;
  OneCaller& operator=(const OneCaller&) = delete;

 private:
  std::atomic<bool>& busy_;
};
}  // namespace

Pipeline::Impl& Pipeline::impl(const char* what) const {
  if (!impl_) throw Error(std::string("Pipeline::") + what + ": this pipeline was moved from");
  return *impl_;
}

FrameResult Pipeline::process(const PointCloudView& cloud, const Pose& pose) {
  Impl& impl = this->impl("process");
  const OneCaller guard(impl.busy, "process");
  validate(pose);
  check_height(pose);
  if (double(cloud.size()) > impl.config.input.max_points)
    throw Error("Pipeline::process: a cloud of " + std::to_string(cloud.size()) +
                " points is more than input.max_points = " + std::to_string(std::int64_t(impl.config.input.max_points)));
  const ThreadScope threads(impl.config.threads);
  try {
    return impl.process(cloud, pose);
  } catch (const std::bad_alloc&) {
    throw Error("Pipeline::process: out of memory for " + memory_context(impl.config, cloud.size()));
  }
}

FrameResult Pipeline::Impl::process(const PointCloudView& cloud, const Pose& pose) {
  const auto start = Clock::now();
  Impl& impl = *this;
  FrameResult result;
  std::int64_t resets = 0;
  if (impl.last_accepted) {
    impl.stamps.check_stamp(pose);  // a stamp that goes back is an error, not a glitch
    if (auto why = implausible_motion(impl.config.pose, *impl.last_accepted, pose)) {
      if (++impl.refused_in_a_row < impl.config.pose.relocalize_after) {
        result.warnings.push_back(*why);
        IntegrateStats none;
        none.points_in = std::int64_t(cloud.size());
        result.counters = frame_counters(none, 1, 0);
        return impl.detect(*impl.last_accepted, std::move(result), start);
      }
      // The new poses agree with each other, not with the map: a relocalisation. Start over.
      result.warnings.push_back(*why + "; " + std::to_string(impl.refused_in_a_row) +
                                " in a row, so the map was cleared and the pose taken");
      impl.backend = make_backend(impl.config);
      resets = 1;
    }
  }
  // A sensor height far from where the ground is misplaces every tile's seed and the free-space
  // proofs: said once, on the first scan that shows the ground.
  if (!impl.sensor_height_checked)
    if (const auto below = ground_below_sensor(cloud, pose.T_world_sensor.linear())) {
      impl.sensor_height_checked = true;
      if (std::abs(*below - impl.config.robot.sensor_height) > kSensorHeightTolerance) {
        char text[256];
        std::snprintf(text, sizeof(text),
                      "robot.sensor_height is %.2f m, but most returns 3-15 m around the sensor lie %.2f m below "
                      "it: if that is the ground, set robot.sensor_height (relief detect --sensor-height)",
                      impl.config.robot.sensor_height, *below);
        result.warnings.push_back(text);
      }
    }
  const IntegrateStats stats = impl.backend->integrate(cloud, pose);
  impl.last_accepted = pose;
  impl.stamps.accept(pose, 0);
  impl.refused_in_a_row = 0;
  result.timing_ms.mapping = ms_since(start);
  result.counters = frame_counters(stats, 0, resets);
  return impl.detect(pose, std::move(result), start);
}

FrameResult Pipeline::detect(const Pose& pose) {
  Impl& impl = this->impl("detect");
  const OneCaller guard(impl.busy, "detect");
  validate(pose);
  check_height(pose);
  check_position(pose, impl.config.map.resolution);
  const ThreadScope threads(impl.config.threads);
  try {
    return impl.detect(pose, FrameResult{}, Clock::now());
  } catch (const std::bad_alloc&) {
    throw Error("Pipeline::detect: out of memory for " + memory_context(impl.config, 0));
  }
}

const ElevationMap& Pipeline::map() const { return impl("map").backend->map(); }
const DetectionLayers& Pipeline::layers() const { return impl("layers").layers; }
const Config& Pipeline::config() const { return impl("config").config; }

}  // namespace relief
