// The convex hull of a cluster's surface centroids (Andrew's monotone chain) and the edge of its
// minimum-area rectangle (rotating calipers, the paper's eqs. 6-8), written once in the common
// subset of C++ and OpenCL C: src/geometry/hull.hpp includes it for the CPU (convex_hull,
// min_area_rectangle) and the boxes program is built with it, so both backends fit alike.
// Points are (x, y) interleaved.
//
// The side that includes this file defines RELIEF_GLOBAL (an address-space qualifier), `real`,
// and fmin, fmax, sqrt and isfinite for it; it may name in RELIEF_SORT_POINTS its own sort of n
// points by point_less (any correct sort gives the same order: points that compare equal are
// equal), else the heap sort below is used.

// The monotone chain's order: by x, then y. A lexicographic order is a strict weak order whatever
// the rounding; the polar angle about the pivot (Graham's scan) is not: a row of cell centres is
// collinear only up to rounding, the angle comparison turned intransitive on it, and the scan kept
// interior points (and any two sorts could disagree).
inline int point_less(real ax, real ay, real bx, real by) { return ax < bx || (ax == bx && ay < by); }

#ifndef RELIEF_SORT_POINTS
// Heap sort: no recursion and no room beyond the points (the device's way).
inline void sort_points_heap(RELIEF_GLOBAL real* p, int n) {
  for (int start = n / 2 - 1, end = n; end > 1;) {
    int root;
    if (start >= 0) {
      root = start--;
    } else {
      --end;
      const real tx = p[0], ty = p[1];
      p[0] = p[2 * end];
      p[1] = p[2 * end + 1];
      p[2 * end] = tx;
      p[2 * end + 1] = ty;
      root = 0;
    }
    for (;;) {
      int child = 2 * root + 1;
      if (child >= end) break;
      if (child + 1 < end && point_less(p[2 * child], p[2 * child + 1], p[2 * child + 2], p[2 * child + 3])) ++child;
      if (!point_less(p[2 * root], p[2 * root + 1], p[2 * child], p[2 * child + 1])) break;
      const real tx = p[2 * root], ty = p[2 * root + 1];
      p[2 * root] = p[2 * child];
      p[2 * root + 1] = p[2 * child + 1];
      p[2 * child] = tx;
      p[2 * child + 1] = ty;
      root = child;
    }
  }
}
#define RELIEF_SORT_POINTS sort_points_heap
#endif

inline real cross3(real ox, real oy, real ax, real ay, real bx, real by) {
  return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox);
}

inline int turns_left(RELIEF_GLOBAL const real* hull, int h, real x, real y) {
  return cross3(hull[2 * (h - 2)], hull[2 * (h - 2) + 1], hull[2 * (h - 1)], hull[2 * (h - 1) + 1], x, y) > 0;
}

// The convex hull of the n points in `pts` (reordered, and left as scratch), written to `hull`
// (room for 2n points: the chain's stack holds the lower chain and a transient upper one);
// returns its size. Counter-clockwise from the lowest (then leftmost) point, without collinear
// points; collinear input keeps its two ends. The work is relative to that point, so that large
// world coordinates keep their precision.
inline int convex_hull_of(RELIEF_GLOBAL real* pts, int n, RELIEF_GLOBAL real* hull) {
  if (n < 2) {
    for (int k = 0; k < 2 * n; ++k) hull[k] = pts[k];
    return n;
  }
  int pivot = 0;
  for (int k = 1; k < n; ++k)
    if (pts[2 * k + 1] < pts[2 * pivot + 1] || (pts[2 * k + 1] == pts[2 * pivot + 1] && pts[2 * k] < pts[2 * pivot]))
      pivot = k;
  const real px = pts[2 * pivot], py = pts[2 * pivot + 1];
  for (int k = 0; k < n; ++k) {
    pts[2 * k] -= px;
    pts[2 * k + 1] -= py;
  }
  RELIEF_SORT_POINTS(pts, n);
  int m = 1;  // distinct points
  for (int k = 1; k < n; ++k)
    if (pts[2 * k] != pts[2 * (m - 1)] || pts[2 * k + 1] != pts[2 * (m - 1) + 1]) {
      pts[2 * m] = pts[2 * k];
      pts[2 * m + 1] = pts[2 * k + 1];
      ++m;
    }
  int h = 0;
  for (int k = 0; k < m; ++k) {  // lower chain, left to right
    while (h >= 2 && !turns_left(hull, h, pts[2 * k], pts[2 * k + 1])) --h;
    hull[2 * h] = pts[2 * k];
    hull[2 * h + 1] = pts[2 * k + 1];
    ++h;
  }
  const int lower = h;
  for (int k = m - 2; k >= 1; --k) {  // upper chain, right to left
    while (h > lower && !turns_left(hull, h, pts[2 * k], pts[2 * k + 1])) --h;
    hull[2 * h] = pts[2 * k];
    hull[2 * h + 1] = pts[2 * k + 1];
    ++h;
  }
  while (h > lower && !turns_left(hull, h, pts[0], pts[1])) --h;
  // Rotated to start at the pivot (0, 0), through the points' scratch (free now), and moved back.
  int first = 0;
  while (first < h && !(hull[2 * first] == 0 && hull[2 * first + 1] == 0)) ++first;
  if (first == h) first = 0;
  for (int k = 0; k < h; ++k) {
    const int from = (first + k) % h;
    pts[2 * k] = hull[2 * from];
    pts[2 * k + 1] = hull[2 * from + 1];
  }
  for (int k = 0; k < h; ++k) {
    hull[2 * k] = pts[2 * k] + px;
    hull[2 * k + 1] = pts[2 * k + 1] + py;
  }
  return h;
}

// The minimum-area rectangle's edge: the direction e of the hull edge it lies on, that edge's
// start a (relative to the hull's first point), and the rectangle's extent along e from a
// (lo, hi) and across it (wide, towards the hull). found: 0 for fewer than two distinct points.
typedef struct {
  real ex, ey, ax, ay, lo, hi, wide;
  int found;
} CaliperEdge;

// Rotating calipers over the h points of a convex polygon, counter-clockwise (as convex_hull_of
// leaves it): for each edge, the points farthest along it, farthest from it and farthest back,
// advanced monotonically. `p` is made relative to its first point, in place.
inline CaliperEdge min_area_edge(RELIEF_GLOBAL real* p, int h) {
  CaliperEdge best = {1, 0, 0, 0, 0, 0, 0, 0};
  if (h <= 1) return best;
  const real rx = p[0], ry = p[1];
  for (int i = 0; i < h; ++i) {
    p[2 * i] -= rx;
    p[2 * i + 1] -= ry;
  }
  real best_area = (real)INFINITY;
  int j = 1, k = 1, m = 1;  // farthest along the edge, farthest from it, farthest back
#define RELIEF_PROJ(q) ((p[2 * ((q) % h)] - ax) * ex + (p[2 * ((q) % h) + 1] - ay) * ey)  // eq. 6
#define RELIEF_DIST(q) ((p[2 * ((q) % h)] - ax) * nx + (p[2 * ((q) % h) + 1] - ay) * ny)
  for (int i = 0; i < h; ++i) {
    const real ax = p[2 * i], ay = p[2 * i + 1];
    const real edx = p[2 * ((i + 1) % h)] - ax, edy = p[2 * ((i + 1) % h) + 1] - ay;
    const real len = sqrt(edx * edx + edy * edy);
    if (len == 0) continue;
    const real ex = edx / len, ey = edy / len, nx = -ey, ny = ex;  // n points into the hull
    if (i == 0) j = 1;
    for (int guard = 0; guard < h && RELIEF_PROJ(j + 1) > RELIEF_PROJ(j); ++guard) j = (j + 1) % h;
    if (i == 0) k = j;
    for (int guard = 0; guard < h && RELIEF_DIST(k + 1) > RELIEF_DIST(k); ++guard) k = (k + 1) % h;
    if (i == 0) m = k;
    for (int guard = 0; guard < h && RELIEF_PROJ(m + 1) < RELIEF_PROJ(m); ++guard) m = (m + 1) % h;
    const real lo = fmin((real)0, RELIEF_PROJ(m)), hi = fmax(len, RELIEF_PROJ(j));
    const real wide = fmax((real)0, RELIEF_DIST(k));
    const real area = (hi - lo) * wide;
    if (!isfinite(best_area) || area < best_area - (real)1e-12 * ((real)1 + best_area)) {
      best_area = area;
      best.ex = ex;
      best.ey = ey;
      best.ax = ax;
      best.ay = ay;
      best.lo = lo;
      best.hi = hi;
      best.wide = wide;
      best.found = 1;
    }
  }
#undef RELIEF_PROJ
#undef RELIEF_DIST
  return best;
}
