#pragma once
// What simulate() and simulate_sequence() share: the lidar a SimulateOptions asks for, and the
// truth record of a drive.
#include <cstdint>
#include <optional>

#include "relief/sim/sequence.hpp"

namespace relief::sim {

// The sensor preset with the options' range noise, dropout and ego body.
LidarModel simulated_lidar(const SimulateOptions& options);

// truth.json of a drive of `frames` frames: the movers where the last scan saw them (scans are
// taken at frame / rotation_hz), the first reported pose's covariance diagonal.
TruthRecord drive_truth(const Scene& scene, const LidarModel& model, std::size_t frames, double sensor_height,
                        double rate_hz, std::uint64_t scan_seed,
                        const std::optional<Eigen::Matrix<double, 6, 1>>& first_covariance);

}  // namespace relief::sim
