#pragma once
// What the files written in the common subset of C++ and OpenCL C (kernels/point_measure.cl,
// ray_walk.cl, cell_fusion.cl, ground_seed.cl, ground_fit.cl, hull.cl, side_model.cl) ask of the
// C++ side that includes them: `real` is double, as on an OpenCL device with cl_khr_fp64, and
// fmin/fmax without libm's NaN rules.
#include <cmath>

namespace relief::common_subset {

using real = double;
// OpenCL's fmin/fmax are single instructions; std::fmin/fmax are calls into libm (for their NaN
// rules, which these files never need: their operands are finite or infinite, never NaN).
inline real fmin(real a, real b) { return b < a ? b : a; }
inline real fmax(real a, real b) { return a < b ? b : a; }

}  // namespace relief::common_subset
