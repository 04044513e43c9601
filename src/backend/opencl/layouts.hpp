#pragma once
// The host's side of kernels/layouts.cl: the parameter blocks, counters, class codes and result
// records that the kernels read and write, from the very file every program is built with.

namespace relief::opencl {

#include "../../../kernels/layouts.cl"

}  // namespace relief::opencl
