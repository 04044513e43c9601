// Positive obstacles (paper section 3.4) on the device, one work-item per cluster: convex hull of
// the cells' surface centroids (monotone chain), the orientation of its minimum-area rectangle
// (rotating calipers, eqs. 6-8), then every side placed where the cells it cuts say their
// surface ends (sub-cell, the median over the open cells along the side), and the box height
// over the local ground. The twin of src/geometry/positive_obstacles.cpp and convex_hull.cpp; the
// side placement itself is kernels/side_model.cl, which both include.
// The sides are placed along the rectangle's axis as box_hull leaves it (side_model.cl's box_axis);
// the host takes its arc tangent, the box's yaw, after the boxes are read.
//
// Members are gathered by a counting sort on the cluster (any order), then sorted by cell
// index in the kernel: the CPU's order, so sums and hulls come out the same.

#ifdef RELIEF_FP64
#define REAL_LOWEST (-1e300)
#else
#define REAL_LOWEST (-INFINITY)
#endif

// BOX_AXIS_REALS, BOX_REALS and BOX_SCRATCH: kernels/layouts.cl.

__kernel void box_slots(__global const int* roots, int clusters, __global int* slot_of) {
  const int k = get_global_id(0);
  if (k < clusters) slot_of[roots[k]] = k;
}

__kernel void box_count(__global const int* label, __global const int* slot_of, __global int* member_count,
                        __global int* member_rank) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int l = label[i];
  if (l >= 0) member_rank[i] = atomic_inc(&member_count[slot_of[l]]);
}

__kernel void box_scatter(__global const int* label, __global const int* slot_of, __global const int* member_rank,
                          __global const int* member_start, __global int* members) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int l = label[i];
  if (l < 0) return;
  const int at = member_start[slot_of[l]] + member_rank[i];
  if (at < N * N) members[at] = i;  // always true; it also keeps PoCL from a very slow vectorised scatter
}

// The monotone chain's order: by x, then y.
inline bool point_less(real ax, real ay, real bx, real by) { return ax < bx || (ax == bx && ay < by); }

// Sorts the points (x, y interleaved) by point_less.
inline void sort_points(__global real* p, int n) {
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

inline real cross3(real ox, real oy, real ax, real ay, real bx, real by) {
  return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox);
}

// Convex hull (Andrew's monotone chain, counter-clockwise from the lowest then leftmost point, no
// collinear points) of the n points in `pts` (x, y interleaved; reordered), written to `hull`;
// returns its size. As convex_hull(), which says why not Graham's polar order.
inline bool turns_left(__global const real* hull, int h, real x, real y) {
  return cross3(hull[2 * (h - 2)], hull[2 * (h - 2) + 1], hull[2 * (h - 1)], hull[2 * (h - 1) + 1], x, y) > 0;
}

inline int convex_hull(__global real* pts, int n, __global real* hull) {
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
  sort_points(pts, n);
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

// The minimum-area rectangle of a convex polygon by rotating calipers (eqs. 6-8), as
// min_area_rectangle(), up to the part the box fit uses: the direction (ex, ey) of the chosen
// edge and whether the rectangle is wider across it than along it (box_axis turns the two into
// the length axis). Returns false for fewer than two points (axis (1, 0)). `p` is overwritten
// (relative to its first point).
inline bool min_area_rectangle_axis(__global real* p, int h, real* best_ex, real* best_ey, int* swapped) {
  if (h <= 1) return false;
  const real rx = p[0], ry = p[1];
  for (int i = 0; i < h; ++i) {
    p[2 * i] -= rx;
    p[2 * i + 1] -= ry;
  }
  real best_area = (real)INFINITY;
  bool found = false;
  int j = 1, k = 1, m = 1;
#define PROJ(q) ((p[2 * ((q) % h)] - ax) * ex + (p[2 * ((q) % h) + 1] - ay) * ey)
#define DIST(q) ((p[2 * ((q) % h)] - ax) * nx + (p[2 * ((q) % h) + 1] - ay) * ny)
  for (int i = 0; i < h; ++i) {
    const real ax = p[2 * i], ay = p[2 * i + 1];
    const real edx = p[2 * ((i + 1) % h)] - ax, edy = p[2 * ((i + 1) % h) + 1] - ay;
    const real len = sqrt(edx * edx + edy * edy);
    if (len == 0) continue;
    const real ex = edx / len, ey = edy / len, nx = -ey, ny = ex;
    if (i == 0) j = 1;
    for (int guard = 0; guard < h && PROJ(j + 1) > PROJ(j); ++guard) j = (j + 1) % h;
    if (i == 0) k = j;
    for (int guard = 0; guard < h && DIST(k + 1) > DIST(k); ++guard) k = (k + 1) % h;
    if (i == 0) m = k;
    for (int guard = 0; guard < h && PROJ(m + 1) < PROJ(m); ++guard) m = (m + 1) % h;
    const real lo = fmin((real)0, PROJ(m)), hi = fmax(len, PROJ(j)), wide = fmax((real)0, DIST(k));
    const real area = (hi - lo) * wide;
    if (!isfinite(best_area) || area < best_area - (real)1e-12 * ((real)1 + best_area)) {
      best_area = area;
      *best_ex = ex;
      *best_ey = ey;
      *swapped = wide > hi - lo;
      found = true;
    }
  }
#undef PROJ
#undef DIST
  return found;
}

inline bool in_cluster(__global const int* label, int root, int jx, int jy) {
  return jx >= 0 && jy >= 0 && jx < N && jy < N && label[jy * N + jx] == root;
}

// Pass 1, one work-item per cluster: the members in cell order, their surface centroids, the
// hull of those and the axis of its minimum-area rectangle, BOX_AXIS_REALS per cluster: (found,
// ex, ey, swapped). scratch: BOX_SCRATCH reals per member: centroids (2), a sorted copy (2), the hull (4:
// the monotone chain's stack, which holds the lower chain and a transient upper one) and the side
// estimates (1).
__kernel void box_hull(int clusters, __global const int* member_count, __global const int* member_start,
                       __global int* members, __global const float* offset_x, __global const float* offset_y,
                       int ox, int oy, __global real* scratch, __global real* axis) {
  const int k = get_global_id(0);
  if (k >= clusters) return;
  const int count = member_count[k], start = member_start[k];
  __global int* mem = members + start;
  sort_ints(mem, count);
  __global real* centroid = scratch + BOX_SCRATCH * (long)start;
  __global real* sorted = centroid + 2 * count;
  __global real* hull = sorted + 2 * count;
  for (int c = 0; c < count; ++c) {
    const int i = mem[c];
    const real dx = offset_x[i], dy = offset_y[i];
    const bool finite = isfinite(dx) && isfinite(dy);
    centroid[2 * c] = cell_center_x(ox, i % N) + (finite ? dx : (real)0);
    centroid[2 * c + 1] = cell_center_x(oy, i / N) + (finite ? dy : (real)0);
    sorted[2 * c] = centroid[2 * c];
    sorted[2 * c + 1] = centroid[2 * c + 1];
  }
  const int h = convex_hull(sorted, count, hull);
  real ex = 1, ey = 0;
  int swapped = 0;
  const bool found = min_area_rectangle_axis(hull, h, &ex, &ey, &swapped);
  __global real* a = axis + BOX_AXIS_REALS * k;
  a[0] = found ? 1 : 0;
  a[1] = ex;
  a[2] = ey;
  a[3] = swapped;
}

// Pass 2, one work-item per cluster: each side of the rectangle along box_hull's axis placed where
// the cells it cuts say their surface ends, then the box, BOX_REALS a cluster (centre x, y, z,
// length, width, height, length axis x, y, four corners, ground height, cells). `frame_reals`:
// BOX_FRAME_REALS of the frame's (sensor x, sensor y, face band).
__kernel void box_sides(int clusters, __global const int* roots, __global const int* member_count,
                        __global const int* member_start, __global const int* members, __global const int* label,
                        __global const float* height, __global const float* ground,
                        __global const float* moment_xx, __global const float* moment_xy,
                        __global const float* moment_yy, int ox, int oy, __global real* scratch,
                        __global const real* axis, __global const real* frame_reals, __global real* out) {
  const int k = get_global_id(0);
  if (k >= clusters) return;
  const int root = roots[k], count = member_count[k], start = member_start[k];
  __global const int* mem = members + start;
  __global const real* centroid = scratch + BOX_SCRATCH * (long)start;
  __global real* estimate = scratch + BOX_SCRATCH * (long)start + 8 * count;

  real top = REAL_LOWEST, ground_sum = 0;
  for (int c = 0; c < count; ++c) {
    const int i = mem[c];
    top = fmax(top, (real)height[i] - (real)ground[i]);
    ground_sum += ground[i];
  }
  __global const real* a = axis + BOX_AXIS_REALS * k;
  real ex, ey;
  box_axis(a[1], a[2], a[3] != 0, &ex, &ey);  // side_model.cl
  const real nx = -ey, ny = ex;
  const real sensor_x = frame_reals[0], sensor_y = frame_reals[1], face_band = frame_reals[2];
  const real side_x[4] = {ex, -ex, nx, -nx}, side_y[4] = {ey, -ey, ny, -ny};
  real position[4];
  for (int side = 0; side < 4; ++side) {
    const real mx = side_x[side], my = side_y[side];
    const real band = RES * (fabs(mx) + fabs(my));
    real outermost = REAL_LOWEST;
    for (int c = 0; c < count; ++c) {
      const int i = mem[c];
      outermost = fmax(outermost, cell_center_x(ox, i % N) * mx + cell_center_x(oy, i / N) * my);
    }
    int estimates = 0;
    for (int c = 0; c < count; ++c) {
      const int i = mem[c], ix = i % N, iy = i / N;
      const real cx = cell_center_x(ox, ix), cy = cell_center_x(oy, iy);
      const real along = cx * mx + cy * my;
      if (along < outermost - band) continue;
      const bool open = (mx > (real)0.3 && !in_cluster(label, root, ix + 1, iy)) ||
                        (mx < (real)-0.3 && !in_cluster(label, root, ix - 1, iy)) ||
                        (my > (real)0.3 && !in_cluster(label, root, ix, iy + 1)) ||
                        (my < (real)-0.3 && !in_cluster(label, root, ix, iy - 1));
      if (!open) continue;
      const real target = (centroid[2 * c] - cx) * mx + (centroid[2 * c + 1] - cy) * my;
      const real spread = ((mx * mx) * (real)moment_xx[i] + 2 * (mx * my) * (real)moment_xy[i] +
                           (my * my) * (real)moment_yy[i]) - target * target;
      const bool face = (sensor_x - cx) * mx + (sensor_y - cy) * my > 0 &&
                        top - ((real)height[i] - (real)ground[i]) <= face_band;
      estimate[estimates++] = along + side_offset(target, spread, mx, my, RES, face);  // side_model.cl
    }
    if (estimates == 0) {
      position[side] = outermost + (real)0.5 * band;
      continue;
    }
    sort_reals(estimate, estimates);
    position[side] = estimate[estimates / 2];
  }
  // position[] are offsets along e, -e, n, -n from the world origin.
  const real along_hi = position[0], along_lo = -position[1], across_hi = position[2], across_lo = -position[3];
  const real sa = along_hi + along_lo, sc = across_hi + across_lo;
  const real centre_x = ex * (real)0.5 * sa + nx * (real)0.5 * sc;
  const real centre_y = ey * (real)0.5 * sa + ny * (real)0.5 * sc;
  const real corner[8] = {ex * along_lo + nx * across_lo, ey * along_lo + ny * across_lo,
                          ex * along_hi + nx * across_lo, ey * along_hi + ny * across_lo,
                          ex * along_hi + nx * across_hi, ey * along_hi + ny * across_hi,
                          ex * along_lo + nx * across_hi, ey * along_lo + ny * across_hi};
  real length = fmax((real)0, along_hi - along_lo), width = fmax((real)0, across_hi - across_lo);
  const int across = width > length;
  if (across) {
    const real t = length;
    length = width;
    width = t;
  }
  real axis_x, axis_y;
  box_axis(ex, ey, across, &axis_x, &axis_y);
  __global real* o = out + BOX_REALS * k;
  const real ground_height = ground_sum / (real)count;
  o[0] = centre_x;
  o[1] = centre_y;
  o[2] = ground_height + (real)0.5 * top;
  o[3] = length;
  o[4] = width;
  o[5] = top;
  o[6] = axis_x;
  o[7] = axis_y;
  for (int c = 0; c < 4; ++c) {
    const int from = (c + across) % 4;
    o[8 + 2 * c] = corner[2 * from];
    o[9 + 2 * c] = corner[2 * from + 1];
  }
  o[16] = ground_height;
  o[17] = (real)count;
}
