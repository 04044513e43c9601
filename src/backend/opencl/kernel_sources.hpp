#pragma once
// The kernels/*.cl files, embedded into the library at build time (see embed_kernels.cmake).
#include <string_view>

namespace relief::opencl {

// Text of kernels/<name>.cl, or an empty view when there is no such file.
std::string_view kernel_source(std::string_view name);

}  // namespace relief::opencl
