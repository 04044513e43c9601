#pragma once
// The C++ side of kernels/side_model.cl: the compat definitions it asks for, then the file itself,
// so that the CPU places box sides and hole rims with the very code the OpenCL kernels run.
#include <cmath>

#include "backend/common_subset.hpp"

namespace relief::side {

using common_subset::fmax;
using common_subset::fmin;
using common_subset::real;
using std::erfc;
using std::exp;
using std::fabs;
using std::isfinite;
using std::rint;

#include "../../kernels/side_model.cl"

}  // namespace relief::side
