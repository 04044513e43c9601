#pragma once
// The C++ side of kernels/ground_seeds.cl: the compat definitions it asks for, then the file
// itself, so that the CPU ground fit anchors its seeds with the very code the OpenCL kernel runs.

namespace relief::ground_seeds {

using real = double;

#define RELIEF_GLOBAL
#include "../../kernels/ground_seeds.cl"
#undef RELIEF_GLOBAL

}  // namespace relief::ground_seeds
