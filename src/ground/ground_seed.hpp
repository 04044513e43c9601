#pragma once
// The C++ side of kernels/ground_seed.cl: the compat definitions it asks for, then the file
// itself, so that the CPU ground segmentation chooses and seeds its tiles' cells with the very
// code the OpenCL kernels run.

#include "backend/common_subset.hpp"

namespace relief::ground_seed {

using common_subset::real;
using std::sqrt;

#define RELIEF_GLOBAL
#include "../../kernels/ground_seed.cl"
#undef RELIEF_GLOBAL

}  // namespace relief::ground_seed
