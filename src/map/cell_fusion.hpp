#pragma once
// The C++ side of kernels/cell_fusion.cl: the compat definitions it asks for, then the file
// itself, so that the CPU mapper fuses each cell with the very code the OpenCL kernels run.
#include <cmath>

#include "backend/common_subset.hpp"

namespace relief::fusion {

using common_subset::fmax;
using common_subset::real;
using std::sqrt;

#include "../../kernels/cell_fusion.cl"

}  // namespace relief::fusion
