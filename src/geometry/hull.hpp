#pragma once
// The C++ side of kernels/hull.cl: the compat definitions it asks for and a sort by std::sort,
// then the file itself, so that the CPU's convex hulls and minimum-area rectangles are the very
// code the OpenCL kernels run.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "backend/common_subset.hpp"

namespace relief::hull {

using common_subset::fmax;
using common_subset::fmin;
using common_subset::real;
using std::isfinite;
using std::sqrt;

// std::sort by point_less over the n points at p, (x, y) interleaved (defined below: point_less
// comes with the file).
template <typename Real>
void sort_points(Real* p, int n);

#define RELIEF_GLOBAL
#define RELIEF_SORT_POINTS sort_points
#include "../../kernels/hull.cl"
#undef RELIEF_SORT_POINTS
#undef RELIEF_GLOBAL

template <typename Real>
void sort_points(Real* p, int n) {
  thread_local std::vector<std::pair<Real, Real>> points;
  points.resize(std::size_t(n));
  for (int k = 0; k < n; ++k) points[std::size_t(k)] = {p[2 * k], p[2 * k + 1]};
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return point_less(a.first, a.second, b.first, b.second) != 0; });
  for (int k = 0; k < n; ++k) p[2 * k] = points[std::size_t(k)].first, p[2 * k + 1] = points[std::size_t(k)].second;
}

}  // namespace relief::hull
