#pragma once
// The C++ side of kernels/ground_seed.cl and kernels/ground_fit.cl: the compat definitions they
// ask for, then the files themselves, so that the CPU ground segmentation chooses, seeds and fits
// its tiles' cells with the very code the OpenCL kernels run.

#include "backend/common_subset.hpp"

namespace relief::ground_seed {

using common_subset::real;
using std::fabs;
using std::sqrt;

#define RELIEF_GLOBAL
#include "../../kernels/ground_seed.cl"
#include "../../kernels/ground_fit.cl"
#undef RELIEF_GLOBAL

}  // namespace relief::ground_seed
