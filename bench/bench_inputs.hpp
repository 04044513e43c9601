#pragma once
// What every benchmark runs on: scans of the simulator's "complex" scene (boxes, a rock and a pit)
// from fixed seeds, the poses they were taken from, and the configuration they are mapped with.
// Everything is built once per process, on first use, so a filtered run pays only for what it uses.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "backend/backend.hpp"
#include "pipeline/stages.hpp"
#include "relief/config.hpp"
#include "relief/pose.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::bench {

inline constexpr std::uint64_t kSceneSeed = 7;
inline constexpr std::uint64_t kScanSeed = 11;
inline constexpr int kDriveFrames = 10;  // 1 m of drive at 1 m/s and 10 Hz

// The scene every benchmark scans, and the drive through it: true poses for the scans,
// reported poses (with covariance) for the mapper.
const sim::Scene& scene();
const sim::Trajectory& trajectory();

// The sensors of the suite: 16x1800, 64x1024, 64x2048 and 128x1024 beams x columns.
const std::vector<std::string>& sensors();

// A drive of kDriveFrames frames towards the obstacles, scanned by `sensor`: true poses for the
// scans, reported poses (with covariance) for the mapper.
struct Drive {
  std::vector<Pose> poses;
  std::vector<sim::Scan> scans;
};
const Drive& drive(const std::string& sensor);

// One cloud of exactly `points` points (x y z intensity, 16 bytes each), seen from drive("os1-128")
// frame 0: os1-128 scans with different noise seeds concatenated, then evenly subsampled. Ranges
// from 16 k (a VLP-16) to 1 M points (several sensors, or several sweeps, merged).
const std::vector<float>& cloud_of_size(std::size_t points);
PointCloudView view_of(const std::vector<float>& xyzi);

// The default configuration (0.1 m, 20 m map) with the noise model of `sensor`, the backend, and
// optionally another map side; `threads` 0, so that use_threads sets the thread count.
Config make_config(const std::string& sensor, const std::string& backend, double map_length = 0);

// Makes the backend, or tells the benchmark why it cannot (state.SkipWithError) and returns null.
std::unique_ptr<Backend> try_backend(benchmark::State& state, const Config& config);

// Fills `frame` the way Pipeline does before its detection stages.
void load_frame(Backend& backend, const Config& config, const Pose& pose, FrameLayers& frame);
GroundPrior ground_prior(const FrameLayers& frame, const Pose& pose);

// The reported pose of frame k of a ping-pong drive over a drive's frames (0..9, 9..0, ...), with
// the stamp of iteration k so that stamps always increase.
std::size_t ping_pong(std::size_t k);
Pose pose_at(const Drive& d, std::size_t k);

// Cells of a configuration's map, for cells/s.
std::int64_t map_cells(const Config& config);

// Sets OpenMP's thread count for the benchmark and records it.
void use_threads(int threads);

}  // namespace relief::bench
