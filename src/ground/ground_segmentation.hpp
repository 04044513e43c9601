#pragma once
#include <vector>

#include "map/grid.hpp"
#include "relief/config.hpp"
#include "relief/pipeline.hpp"

namespace relief {

// The robot's footing, from which the ground is grown (the paper's first change to GPF: seeds
// are chosen relative to the robot's own height).
struct GroundPrior {
  Eigen::Vector2d robot_xy;
  double base_height;     // m, world z of the ground under the robot
  Eigen::Vector3d up;     // ground normal under the robot (the sensor's z axis)
};

// The most the ground may rise from one cell to the next, the `rise` of ground_on_step
// (kernels/ground_seed.cl): max_grade over one cell. Beyond it (and the heights' noise) a cell
// stands on a step.
inline double ground_step_rise(const GroundConfig& config, double resolution) {
  return config.max_grade * resolution;
}

// Sorts `values` (finite) in increasing order, as std::sort does (values that compare equal are
// equal, but for the sign of a zero): counted into buckets over [min, max], which leaves them
// nearly sorted, then an insertion pass; `scratch` is reused storage. A tile's candidates'
// residuals, whose lowest point representative reads them sorted (kernels/ground_seed.cl): on
// tiles of about 100 cells std::sort mispredicted a branch at nearly every step.
void sort_residuals(std::vector<double>& values, std::vector<double>& scratch);

// Ground plane fitting per segment (Zermas et al. 2017, GPF) on the map cells, with segments as
// square tiles processed outward from the robot. Writes the ground model's height under every
// cell (also under obstacles and unknown cells: the paper's second change) and the class of
// every cell. `height` and `variance` are the unwrapped layers; a cell that stands more than
// `gate` σ above a neighbour, beyond the grade, is no candidate (kernels/ground_seed.cl).
void segment_ground(const GroundConfig& config, const Grid& grid, const float* height, const float* variance,
                    double gate, const GroundPrior& prior, float* ground, CellClass* cls);

}  // namespace relief
