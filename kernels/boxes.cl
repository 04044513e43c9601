// Positive obstacles (paper section 3.4) on the device: per cluster, the convex hull of the cells'
// surface centroids (monotone chain) and the orientation of its minimum-area rectangle (rotating
// calipers, eqs. 6-8); per member, where it says each side ends (sub-cell); per cluster again,
// every side at the median of those over the open cells along it, and the box height over the
// local ground. The steps of src/geometry/positive_obstacles.cpp; the hull and the rectangle are
// kernels/hull.cl, the side placement kernels/side_model.cl, which both backends include.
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

// BOX_CLUSTER_REALS, BOX_FRAME_REALS, BOX_REALS and BOX_SCRATCH: kernels/layouts.cl.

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
                          __global const int* member_start, __global int* members, __global int* member_cluster) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int l = label[i];
  if (l < 0) return;
  const int k = slot_of[l], at = member_start[k] + member_rank[i];
  if (at < N * N) {  // always true; it also keeps PoCL from a very slow vectorised scatter
    members[at] = i;
    member_cluster[at] = k;
  }
}

// The minimum-area rectangle's direction (kernels/hull.cl) and whether the rectangle is wider
// across it than along it (box_axis turns the two into the length axis). Fewer than two points
// leave (ex, ey) as they are (the caller's (1, 0), as the CPU's). `p` is overwritten.
inline void min_area_rectangle_axis(__global real* p, int h, real* ex, real* ey, int* swapped) {
  const CaliperEdge edge = min_area_edge(p, h);
  if (!edge.found) return;
  *ex = edge.ex;
  *ey = edge.ey;
  *swapped = edge.wide > edge.hi - edge.lo;
}

inline bool in_cluster(__global const int* label, int root, int jx, int jy) {
  return jx >= 0 && jy >= 0 && jx < N && jy < N && label[jy * N + jx] == root;
}

// The outward normals of a box's four sides, along e, -e, n and -n for the length axis e and its
// normal n = (-ey, ex): x and y of side `side`.
inline real side_normal_x(real ex, real ey, int side) { return side == 0 ? ex : side == 1 ? -ex : side == 2 ? -ey : ey; }
inline real side_normal_y(real ex, real ey, int side) { return side == 0 ? ey : side == 1 ? -ey : side == 2 ? ex : -ex; }

// Pass 1, one work-item per cluster: the members in cell order, their surface centroids, the
// hull of those, the axis of its minimum-area rectangle, and what the sides need of the whole
// cluster: BOX_CLUSTER_REALS per cluster, (axis x, axis y, top over the local ground, sum of the
// ground under the members, and for each side the outermost member centre along its normal).
// scratch: BOX_SCRATCH reals per member: centroids (2), a sorted copy (2), the hull (4: the
// monotone chain's stack, which holds the lower chain and a transient upper one), one side's
// estimates gathered (1) and the member's estimate for each side (4).
__kernel void box_hull(int clusters, __global const int* member_count, __global const int* member_start,
                       __global int* members, __global const float* offset_x, __global const float* offset_y,
                       __global const float* height, __global const float* ground, int ox, int oy,
                       __global real* scratch, __global real* cluster) {
  const int k = get_global_id(0);
  if (k >= clusters) return;
  const int count = member_count[k], start = member_start[k];
  __global int* mem = members + start;
  sort_ints(mem, count);
  __global real* centroid = scratch + BOX_SCRATCH * (long)start;
  __global real* sorted = centroid + 2 * count;
  __global real* hull = sorted + 2 * count;
  real top = REAL_LOWEST, ground_sum = 0;
  for (int c = 0; c < count; ++c) {
    const int i = mem[c];
    const real dx = offset_x[i], dy = offset_y[i];
    const bool finite = isfinite(dx) && isfinite(dy);
    centroid[2 * c] = cell_center_x(ox, i % N) + (finite ? dx : (real)0);
    centroid[2 * c + 1] = cell_center_x(oy, i / N) + (finite ? dy : (real)0);
    sorted[2 * c] = centroid[2 * c];
    sorted[2 * c + 1] = centroid[2 * c + 1];
    top = fmax(top, (real)height[i] - (real)ground[i]);
    ground_sum += ground[i];
  }
  const int h = convex_hull_of(sorted, count, hull);
  real ex = 1, ey = 0;
  int swapped = 0;
  min_area_rectangle_axis(hull, h, &ex, &ey, &swapped);
  real ax, ay;
  box_axis(ex, ey, swapped, &ax, &ay);  // side_model.cl
  __global real* r = cluster + BOX_CLUSTER_REALS * k;
  r[0] = ax;
  r[1] = ay;
  r[2] = top;
  r[3] = ground_sum;
  for (int side = 0; side < 4; ++side) {
    const real mx = side_normal_x(ax, ay, side), my = side_normal_y(ax, ay, side);
    real outermost = REAL_LOWEST;
    for (int c = 0; c < count; ++c) {
      const int i = mem[c];
      outermost = fmax(outermost, cell_center_x(ox, i % N) * mx + cell_center_x(oy, i / N) * my);
    }
    r[4 + side] = outermost;
  }
}

// Pass 2, one work-item per member of every cluster (they lie one cluster after another in
// `members`, `member_cluster` saying whose): where the member says each side of its cluster's
// rectangle ends, NaN where it is not on that side (farther in than a cell's band from the
// outermost member, or closed by a neighbour of its cluster). The side model is the work of the
// stage, and a large cluster's members now spread over the device rather than one work-item.
// `frame_reals`: BOX_FRAME_REALS of the frame's (sensor x, sensor y, face band).
__kernel void box_estimates(int clusters, __global const int* roots, __global const int* member_count,
                            __global const int* member_start, __global const int* members,
                            __global const int* member_cluster, __global const int* label,
                            __global const float* height, __global const float* ground,
                            __global const float* moment_xx, __global const float* moment_xy,
                            __global const float* moment_yy, int ox, int oy, __global real* scratch,
                            __global const real* cluster, __global const real* frame_reals) {
  const int j = get_global_id(0);
  if (clusters == 0 || j >= member_start[clusters - 1] + member_count[clusters - 1]) return;
  const int k = member_cluster[j], start = member_start[k], count = member_count[k], c = j - start;
  const int root = roots[k], i = members[j], ix = i % N, iy = i / N;
  __global const real* r = cluster + BOX_CLUSTER_REALS * k;
  __global const real* centroid = scratch + BOX_SCRATCH * (long)start + 2 * c;
  __global real* estimate = scratch + BOX_SCRATCH * (long)start + 9 * count + 4 * c;
  const real sensor_x = frame_reals[0], sensor_y = frame_reals[1], face_band = frame_reals[2];
  const real cx = cell_center_x(ox, ix), cy = cell_center_x(oy, iy);
  for (int side = 0; side < 4; ++side) {
    const real mx = side_normal_x(r[0], r[1], side), my = side_normal_y(r[0], r[1], side);
    const real band = RES * (fabs(mx) + fabs(my));
    const real along = cx * mx + cy * my;
    const bool open = (mx > (real)0.3 && !in_cluster(label, root, ix + 1, iy)) ||
                      (mx < (real)-0.3 && !in_cluster(label, root, ix - 1, iy)) ||
                      (my > (real)0.3 && !in_cluster(label, root, ix, iy + 1)) ||
                      (my < (real)-0.3 && !in_cluster(label, root, ix, iy - 1));
    if (along < r[4 + side] - band || !open) {
      estimate[side] = NAN;
      continue;
    }
    const real target = (centroid[0] - cx) * mx + (centroid[1] - cy) * my;
    const real spread = ((mx * mx) * (real)moment_xx[i] + 2 * (mx * my) * (real)moment_xy[i] +
                         (my * my) * (real)moment_yy[i]) - target * target;
    const bool face = (sensor_x - cx) * mx + (sensor_y - cy) * my > 0 &&
                      r[2] - ((real)height[i] - (real)ground[i]) <= face_band;
    estimate[side] = along + side_offset(target, spread, mx, my, RES, face);  // side_model.cl
  }
}

// Pass 3, one work-item per cluster: each side at the median of its members' estimates (the
// outermost member and half a band where none has one), then the box, BOX_REALS a cluster (centre
// x, y, z, length, width, height, length axis x, y, four corners, ground height, cells).
__kernel void box_finish(int clusters, __global const int* member_count, __global const int* member_start,
                         __global real* scratch, __global const real* cluster, __global real* out) {
  const int k = get_global_id(0);
  if (k >= clusters) return;
  const int count = member_count[k], start = member_start[k];
  __global const real* r = cluster + BOX_CLUSTER_REALS * k;
  __global real* gathered = scratch + BOX_SCRATCH * (long)start + 8 * count;
  __global const real* estimate = scratch + BOX_SCRATCH * (long)start + 9 * count;
  const real ex = r[0], ey = r[1], nx = -ey, ny = ex, top = r[2];
  real position[4];
  for (int side = 0; side < 4; ++side) {
    int n = 0;
    for (int c = 0; c < count; ++c) {
      const real e = estimate[4 * c + side];
      if (e == e) gathered[n++] = e;
    }
    if (n == 0) {
      const real band = RES * (fabs(side_normal_x(ex, ey, side)) + fabs(side_normal_y(ex, ey, side)));
      position[side] = r[4 + side] + (real)0.5 * band;
      continue;
    }
    sort_reals(gathered, n);
    position[side] = gathered[n / 2];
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
  const real ground_height = r[3] / (real)count;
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
