#pragma once
// The C++ side of kernels/ray_walk.cl: the compat definitions it asks for, then the file itself,
// so that the CPU mapper walks rays with the very code the OpenCL kernels run.
#include <atomic>
#include <cmath>

#include "backend/common_subset.hpp"

namespace relief::walk {

using common_subset::fmax;
using common_subset::fmin;
using common_subset::real;
using std::fabs;
using std::floor;
using std::sqrt;

// The lowest of the stored and the new value; an unknown (NaN) one is always replaced. Rays run
// on several threads, and a minimum does not depend on their order.
inline void atomic_min_float(float* address, float value) {
  std::atomic_ref<float> cell(*address);
  float current = cell.load(std::memory_order_relaxed);
  while (!(current <= value) && !cell.compare_exchange_weak(current, value, std::memory_order_relaxed)) {
  }
}

// A relaxed read of a float that other threads may be lowering with atomic_min_float.
inline float load_float(const float* address) {
  return std::atomic_ref<float>(*const_cast<float*>(address)).load(std::memory_order_relaxed);
}

inline void mark_seen_through(int* flag) { std::atomic_ref<int>(*flag).store(1, std::memory_order_relaxed); }

#define RELIEF_GLOBAL
#include "../../kernels/ray_walk.cl"
#undef RELIEF_GLOBAL

}  // namespace relief::walk
