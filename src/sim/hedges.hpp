#pragma once
// Hedges as the scanner sees them: a box of foliage that a ray enters and returns from at a
// random depth, or passes through.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "relief/sim/scene.hpp"
#include "sim/oriented_box.hpp"

namespace relief::sim {

struct HedgeVolume {
  OrientedBox box;  // the outer envelope, as in the truth
  double mean_free_path = 0.25;
  double surface_noise = 0.05;
  // The bumps: three plane waves in 3-D whose mean sets how far the foliage starts inside the
  // envelope at a point. A function of position, so the hedge looks the same in every frame.
  std::array<Eigen::Vector3d, 3> wave_vectors;  // rad per metre
  std::array<double, 3> phases{};

  // Depth of the foliage's surface below the envelope at p: in [0, surface_noise].
  double inset(const Eigen::Vector3d& p) const;
};

// The hedges of a scene, in the order of spec().hedges.
std::vector<HedgeVolume> hedge_volumes(const Scene& scene);

// Where a ray (unit direction) returns from the hedge: it enters the envelope, travels the
// surface inset there, then an exponential depth with the mean free path, drawn as
// counter_uniform(key, counter) through the inverse CDF (only for rays that enter, which keeps
// the misses cheap). nullopt when the ray misses the envelope within [0, t_max] or the depth
// takes it out of the far side (it passes through). `normal` gets the face it came in through.
std::optional<double> hedge_return(const HedgeVolume& hedge, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double t_max,
                                   std::uint64_t key, std::uint64_t counter,
                                   Eigen::Vector3d* normal = nullptr);

}  // namespace relief::sim
