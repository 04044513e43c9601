// One benchmark per stage of a frame, for each backend, sensor and thread count, and the stages
// whose cost grows with the map over the map-size sweep. Names:
//   stage/<stage>/<backend>/<sensor>/threads:<n>
//   map_sweep/<stage>/<backend>/map:<metres>/threads:<n>      (os1-64 scans)
//   point_sweep/measurement/<backend>/points:<n>/threads:<n>  (merged os1-128 scans)
// Stages: movement (eq. 5 and recentring, through Mapper::integrate with an empty scan: the
// mapper exposes no smaller entry point), empty_scan (the same call without moving: what the
// movement row carries besides eq. 5 and recentring), measurement (eqs. 3-4 and the Kalman fusion of one scan
// at a fixed pose), load (map -> unwrapped frame layers), ground, cluster, positive (hull ->
// rectangle -> box) and negative (holes and trenches; shared code after the backend).
#include <benchmark/benchmark.h>

#include <functional>

#include "bench_inputs.hpp"
#include "cluster/clustering.hpp"
#include "relief/sim/lidar.hpp"

namespace relief::bench {

namespace {

enum class Stage { movement, empty_scan, measurement, load, ground, cluster, positive, negative };

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::movement: return "movement";
    case Stage::empty_scan: return "empty_scan";
    case Stage::measurement: return "measurement";
    case Stage::load: return "load";
    case Stage::ground: return "ground";
    case Stage::cluster: return "cluster";
    case Stage::positive: return "positive";
    case Stage::negative: return "negative";
  }
  return "?";
}

// A backend whose map holds a drive's worth of scans, and the detection layers of its last frame.
struct Prepared {
  Config config;
  std::unique_ptr<Backend> backend;
  FrameLayers frame;
  std::vector<std::int32_t> label, roots;
  Pose pose;           // of the last frame integrated
  std::size_t next_k;  // next iteration number for pose_at (stamps must increase)
};

std::unique_ptr<Prepared> prepare(benchmark::State& state, const Config& config, const Drive& d) {
  auto p = std::make_unique<Prepared>();
  p->config = config;
  p->backend = try_backend(state, config);
  if (!p->backend) return nullptr;
  for (std::size_t k = 0; k < std::size_t(kDriveFrames); ++k)
    p->backend->integrate(d.scans[k].view(), pose_at(d, k));
  p->pose = pose_at(d, kDriveFrames - 1);
  p->next_k = kDriveFrames;
  load_frame(*p->backend, config, p->pose, p->frame);
  p->backend->segment_ground(config.ground, config.mapper.mahalanobis_gate, ground_prior(p->frame, p->pose), p->frame);
  p->roots = p->backend->cluster_above(p->frame, config.cluster, p->label);
  benchmark::DoNotOptimize(p->backend->fit_positive(p->frame, p->label, p->roots));
  return p;
}

void run_stage(benchmark::State& state, Stage stage, const Config& config, const std::string& sensor, int threads) {
  use_threads(threads);
  const Drive& d = drive(sensor);
  const std::unique_ptr<Prepared> p = prepare(state, config, d);
  if (!p) return;
  Backend& backend = *p->backend;
  const sim::Scan& scan = d.scans[kDriveFrames - 1];
  const std::int64_t cells = map_cells(config);
  std::int64_t points = 0;
  IntegrateStats stats;
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  // The movement update alternates between the last two poses of the drive (0.1 m apart): each
  // call grows every variance and recentres the map by about one cell.
  const Pose previous = pose_at(d, kDriveFrames - 2);
  for (auto _ : state) {
    switch (stage) {
      case Stage::movement: {
        Pose pose = (p->next_k % 2) ? previous : p->pose;
        pose.stamp = 0.1 * double(p->next_k++);
        benchmark::DoNotOptimize(backend.integrate(PointCloudView(), pose));
        break;
      }
      case Stage::empty_scan: {  // what movement costs without moving: validation, the sort's reset
        Pose pose = p->pose;
        pose.stamp = 0.1 * double(p->next_k++);
        benchmark::DoNotOptimize(backend.integrate(PointCloudView(), pose));
        break;
      }
      case Stage::measurement: {
        Pose pose = p->pose;
        pose.stamp = 0.1 * double(p->next_k++);
        stats = backend.integrate(scan.view(), pose);
        points += std::int64_t(scan.size());
        break;
      }
      case Stage::load:
        load_frame(backend, config, p->pose, p->frame);
        break;
      case Stage::ground:
        backend.segment_ground(config.ground, config.mapper.mahalanobis_gate, ground_prior(p->frame, p->pose),
                               p->frame);
        break;
      case Stage::cluster:
        benchmark::DoNotOptimize(backend.cluster_above(p->frame, config.cluster, p->label));
        break;
      case Stage::positive:
        benchmark::DoNotOptimize(backend.fit_positive(p->frame, p->label, p->roots));
        break;
      case Stage::negative:
        negatives.clear();
        trenches.clear();
        detect_holes(p->frame, config.negative, config.robot, negatives, trenches);
        benchmark::DoNotOptimize(negatives.data());
        break;
    }
    benchmark::ClobberMemory();
  }
  const double iterations = double(state.iterations());
  if (points > 0) state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
  state.counters["cells/s"] = benchmark::Counter(double(cells) * iterations, benchmark::Counter::kIsRate);
  state.counters["scan_points"] = double(scan.size());
  state.counters["map_cells"] = double(cells);
  state.counters["clusters"] = double(p->roots.size());
  if (stage == Stage::measurement) {  // what the last call did: the work behind the time
    state.counters["points_used"] = double(stats.points_used);
    state.counters["cells_updated"] = double(stats.cells_fused + stats.cells_reset + stats.cells_ignored_below);
    state.counters["rays_traced"] = double(stats.rays_traced);
  }
  if (stage == Stage::negative) state.counters["holes"] = double(negatives.size() + trenches.size());
}

// Measurement update of a merged cloud of `points` points at a fixed pose.
void run_point_sweep(benchmark::State& state, const std::string& backend_name, std::size_t points, int threads) {
  use_threads(threads);
  const std::vector<float>& cloud = cloud_of_size(points);
  const Drive& d = drive("os1-128");
  const Config config = make_config("os1-128", backend_name);
  const std::unique_ptr<Backend> backend = try_backend(state, config);
  if (!backend) return;
  std::size_t k = 0;
  const auto pose = [&] {
    Pose p = d.poses[0];
    p.stamp = 0.1 * double(k++);
    return p;
  };
  for (int warm = 0; warm < 3; ++warm) backend->integrate(view_of(cloud), pose());
  std::int64_t used = 0;
  for (auto _ : state) {
    const IntegrateStats stats = backend->integrate(view_of(cloud), pose());
    used = stats.points_used;
    benchmark::ClobberMemory();
  }
  const double iterations = double(state.iterations());
  state.counters["points/s"] = benchmark::Counter(double(points) * iterations, benchmark::Counter::kIsRate);
  state.counters["cells/s"] = benchmark::Counter(double(map_cells(config)) * iterations, benchmark::Counter::kIsRate);
  state.counters["scan_points"] = double(points);
  state.counters["points_used"] = double(used);
}

template <typename F>
void add(const std::string& name, F fn) {
  benchmark::RegisterBenchmark(name.c_str(), fn)->UseRealTime()->Unit(benchmark::kMicrosecond);
}

const bool registered = [] {
  const std::vector<Stage> all = {Stage::movement, Stage::empty_scan, Stage::measurement, Stage::load,
                                  Stage::ground,   Stage::cluster,    Stage::positive,    Stage::negative};
  for (const std::string backend : {"cpu", "opencl"})
    for (const std::string& sensor : sensors())
      for (int threads : {1, 2})
        for (Stage stage : all)
          add("stage/" + std::string(stage_name(stage)) + "/" + backend + "/" + sensor + "/threads:" +
                  std::to_string(threads),
              [=](benchmark::State& state) { run_stage(state, stage, make_config(sensor, backend), sensor, threads); });

  const std::vector<Stage> map_stages = {Stage::movement, Stage::measurement, Stage::load,
                                         Stage::ground,   Stage::cluster,     Stage::negative};
  for (const std::string backend : {"cpu", "opencl"})
    for (int length : {10, 20, 40, 60, 80, 100})
      for (int threads : {1, 2})
        for (Stage stage : map_stages)
          add("map_sweep/" + std::string(stage_name(stage)) + "/" + backend + "/map:" + std::to_string(length) +
                  "/threads:" + std::to_string(threads),
              [=](benchmark::State& state) {
                run_stage(state, stage, make_config("os1-64", backend, length), "os1-64", threads);
              });

  for (const std::string backend : {"cpu", "opencl"})
    for (int shift = 14; shift <= 20; ++shift)
      for (int threads : {1, 2})
        add("point_sweep/measurement/" + backend + "/points:" + std::to_string(1 << shift) +
                "/threads:" + std::to_string(threads),
            [=](benchmark::State& state) { run_point_sweep(state, backend, std::size_t(1) << shift, threads); });
  return true;
}();

}  // namespace

}  // namespace relief::bench
