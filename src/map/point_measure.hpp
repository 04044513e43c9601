#pragma once
// The C++ side of kernels/point_measure.cl: the compat definitions it asks for, the parameter
// block's layout (kernels/layouts.cl), then the file itself, so that the CPU mapper places and
// weighs every return with the very code the OpenCL kernels run.
#include <cmath>

#include "backend/common_subset.hpp"
#include "map/pose_terms.hpp"
#include "relief/sensor_model.hpp"

namespace relief::measure {

using common_subset::real;
using std::sqrt;

#include "../../kernels/layouts.cl"
#define RELIEF_PARAMS
#include "../../kernels/point_measure.cl"
#undef RELIEF_PARAMS

// Fills the pose's and the sensor's terms of the mapping parameter block P (P_ROT to
// P_BEAM_DIVERGENCE), which point_measure.cl reads; the OpenCL backend uploads the same block.
inline void write_measure_terms(const PoseTerms& terms, const SensorModel& sensor, real* P) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) P[P_ROT + 3 * r + c] = terms.rotation(r, c);
  for (int k = 0; k < 3; ++k) {
    P[P_TRANS + k] = terms.translation(k);
    P[P_DZ_DROLL + k] = terms.dz_droll(k);
    P[P_DZ_DPITCH + k] = terms.dz_dpitch(k);
  }
  P[P_SIGMA_RP + 0] = terms.sigma_roll_pitch(0, 0);
  P[P_SIGMA_RP + 1] = terms.sigma_roll_pitch(0, 1);
  P[P_SIGMA_RP + 2] = terms.sigma_roll_pitch(1, 0);
  P[P_SIGMA_RP + 3] = terms.sigma_roll_pitch(1, 1);
  P[P_SIGMA_Z2] = terms.sigma_z2;
  P[P_RANGE_SIGMA] = sensor.range_sigma;
  P[P_BEAM_DIVERGENCE] = sensor.beam_divergence;
}

}  // namespace relief::measure
