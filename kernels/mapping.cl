// The mapping stage (paper section 3.1) on the device: movement update (eq. 5), recentring,
// measurement update (eqs. 3-4 and the gated 1-D Kalman fusion) and the ray walk (free space and
// seeing through, kernels/ray_walk.cl, the very code the CPU runs).
// The twin of src/map/mapper.cpp, operation for operation, so that the map is the same; the
// arithmetic per point and per cell is the CPU's own (point_measure.cl, cell_fusion.cl).
//
// Order independence: points are bucketed per cell by a counting sort (the atomic increment
// only decides where in its bucket a point lands), every bucket is sorted by value, and only
// then reduced in `real` (double where the device has cl_khr_fp64), in the canonical order the
// CPU uses, whatever the order in which work-items run.

// P[...] and counters[...]: kernels/layouts.cl.

// Eq. 5: variances grow by the displacement times the position covariance, up to the cap.
__kernel void movement_update(__global float* variance, float growth, float cap, int cells) {
  const int s = get_global_id(0);
  if (s >= cells) return;
  const float v = variance[s];
  if (v == v) variance[s] = fmin(cap, v + growth);
}

// Clears the world cells gx in [gx0, gx0 + width), gy in [gy0, gy0 + rows) except those with gx in
// [skip_lo, skip_hi) (cleared by the previous launch), counting the known ones.
__kernel void clear_cells(__global float* height, __global float* variance, __global float* free_height,
                          __global float* free_crossing, __global float* offset_x, __global float* offset_y,
                          __global float* moment_xx, __global float* moment_xy, __global float* moment_yy, int gx0,
                          int gy0, int width, int rows, int skip_lo, int skip_hi, __global int* counters) {
  const int k = get_global_id(0);
  if (k >= width * rows) return;
  const int gx = gx0 + k % width, gy = gy0 + k / width;
  if (gx >= skip_lo && gx < skip_hi) return;
  const int s = wrap_index(gy) * N + wrap_index(gx);
  if (height[s] == height[s]) atomic_inc(&counters[C_CLEARED]);
  const float nan_value = as_float(0x7fc00000);
  height[s] = nan_value;
  variance[s] = nan_value;
  free_height[s] = nan_value;
  free_crossing[s] = nan_value;
  offset_x[s] = nan_value;
  offset_y[s] = nan_value;
  moment_xx[s] = nan_value;
  moment_xy[s] = nan_value;
  moment_yy[s] = nan_value;
}

// Pass 1, per point: eq. 3 and 4 and the cell it falls in. `rank` is the point's place in its
// cell's bucket (arbitrary; the bucket is sorted before it is reduced). A return outside the map
// gets cell -2: it adds no height, but its ray is walked.
__kernel void measure_points(__global const float* points, int count, __constant real* P, int ox, int oy,
                             __global int* cell, __global float4* measured, __global int* rank,
                             __global int* bucket_count, __global int* counters) {
  const int i = get_global_id(0);
  if (i >= count) return;
  cell[i] = -1;
  const real3 p = convert_real3(vload3(i, points));
  if (!isfinite(p.x) || !isfinite(p.y) || !isfinite(p.z)) {
    atomic_inc(&counters[C_NONFINITE]);
    return;
  }
  if (P[P_HAS_BODY] != 0 && p.x >= P[P_BODY + 0] && p.y >= P[P_BODY + 1] && p.z >= P[P_BODY + 2] && p.x <= P[P_BODY + 3] &&
      p.y <= P[P_BODY + 4] && p.z <= P[P_BODY + 5]) {
    atomic_inc(&counters[C_BODY]);
    return;
  }
  // Eq. 3 and 4 (point_measure.cl).
  const real r2 = measure_range2(p.x, p.y, p.z);
  if (r2 < P[P_MIN_R2] || r2 > P[P_MAX_R2]) {
    atomic_inc(&counters[C_RANGE]);
    return;
  }
  real wx, wy, height;
  measure_world(P, p.x, p.y, p.z, &wx, &wy, &height);
  const real gx = floor(wx / RES), gy = floor(wy / RES);
  const real ix = gx - (real)ox, iy = gy - (real)oy;
  // The sensor's part of eq. 4; the pose's is the scan's, added once per cell (fuse_cells).
  const real variance = measure_sensor_variance(P, p.x, p.y, p.z, r2);
  measured[i] = (float4)((float)height, (float)variance, (float)(wx - (gx + (real)0.5) * RES),
                         (float)(wy - (gy + (real)0.5) * RES));
  if (ix < 0 || iy < 0 || ix >= N || iy >= N) {
    atomic_inc(&counters[C_OUTSIDE]);
    cell[i] = -2;
    return;
  }
  const int slot = map_slot(ox, oy, (int)ix, (int)iy);
  cell[i] = slot;
  rank[i] = atomic_inc(&bucket_count[slot]);
}

// Pass 2: every point to its place in its cell's bucket (bucket_start: exclusive prefix sum
// of bucket_count).
__kernel void scatter_points(__global const int* cell, __global const float4* measured, __global const int* rank,
                             __global const int* bucket_start, __global float4* bucketed, int count) {
  const int i = get_global_id(0);
  if (i >= count) return;
  const int c = cell[i];
  if (c >= 0) bucketed[bucket_start[c] + rank[i]] = measured[i];
}

// The CPU's canonical order of a cell's points: by (z, variance, dx, dy).
inline bool point_less(float4 a, float4 b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  if (a.z != b.z) return a.z < b.z;
  return a.w < b.w;
}

inline void sift_down(__global float4* p, int root, int end) {
  for (;;) {
    int child = 2 * root + 1;
    if (child >= end) return;
    if (child + 1 < end && point_less(p[child], p[child + 1])) ++child;
    if (!point_less(p[root], p[child])) return;
    const float4 t = p[root];
    p[root] = p[child];
    p[child] = t;
    root = child;
  }
}

// Sorts a bucket in place: insertion sort for the usual few points, heap sort for crowded cells
// (a wall next to the sensor). Equal keys are equal points, so any correct sort gives the same
// sequence.
inline void sort_bucket(__global float4* p, int n) {
  if (n <= 32) {
    for (int k = 1; k < n; ++k) {
      const float4 v = p[k];
      int j = k - 1;
      while (j >= 0 && point_less(v, p[j])) {
        p[j + 1] = p[j];
        --j;
      }
      p[j + 1] = v;
    }
    return;
  }
  for (int root = n / 2 - 1; root >= 0; --root) sift_down(p, root, n);
  for (int end = n - 1; end > 0; --end) {
    const float4 t = p[0];
    p[0] = p[end];
    p[end] = t;
    sift_down(p, 0, end);
  }
}

// Pass 3, per cell: the scan's top-surface estimate, then the gated 1-D Kalman fusion.
__kernel void fuse_cells(__global const int* bucket_count, __global const int* bucket_start,
                         __global float4* bucketed, __constant real* P, __global float* height,
                         __global float* variance, __global float* offset_x, __global float* offset_y,
                         __global float* moment_xx, __global float* moment_xy, __global float* moment_yy,
                         __global const int* seen_through, __global int* counters, int cells, int ox, int oy) {
  const int c = get_global_id(0);
  if (c >= cells) return;
  const int n = bucket_count[c];
  if (n == 0) {
    // Seen through and not hit: nothing is known to be there any more.
    if (seen_through[c]) {
      const float nan_value = as_float(0x7fc00000);
      height[c] = variance[c] = offset_x[c] = offset_y[c] = nan_value;
      moment_xx[c] = moment_xy[c] = moment_yy[c] = nan_value;
      atomic_inc(&counters[C_SEEN_THROUGH]);
    }
    return;
  }
  __global float4* p = bucketed + bucket_start[c];
  sort_bucket(p, n);
  // The scan's measurement of the cell, then its fusion (cell_fusion.cl).
  const real z_top = p[n - 1].x;
  CellSums sums = cell_sums_none();
  for (int k = 0; k < n; ++k) {
    const float4 q = p[k];
    cell_sums_add(&sums, q.x, q.y, q.z, q.w, z_top, P[P_BAND]);
  }
  // The scan's pose variance where its measurement lies (point_measure.cl).
  const real pose_variance =
      measure_cell_pose_variance(P, c, N, ox, oy, RES, sums.dx / sums.w, sums.dy / sums.w, sums.z / sums.w);
  const CellState measured = cell_measurement(sums, P[P_MIN_VAR], pose_variance);
  const CellState old = {height[c], variance[c], offset_x[c], offset_y[c], moment_xx[c], moment_xy[c], moment_yy[c]};
  CellState next;
  const int outcome = fuse_cell(old, measured, seen_through[c], P[P_GATE2], &next);
  atomic_inc(&counters[outcome == FUSE_RESET ? C_RESET
                       : outcome == FUSE_FUSED ? C_FUSED
                       : outcome == FUSE_SEEN_THROUGH ? C_SEEN_THROUGH
                                                      : C_IGNORED]);
  if (outcome == FUSE_IGNORED) return;
  height[c] = (float)next.height;
  variance[c] = (float)clamp(next.variance, P[P_MIN_VAR], P[P_MAX_VAR]);
  offset_x[c] = (float)next.dx;
  offset_y[c] = (float)next.dy;
  moment_xx[c] = (float)next.xx;
  moment_xy[c] = (float)next.xy;
  moment_yy[c] = (float)next.yy;
}

// The walk's parameters for this frame (src/map/mapper.cpp fills the same).
inline WalkParams walk_params(__constant real* P, int ox, int oy, int tiles) {
  WalkParams w;
  w.n = N;
  w.ox = ox;
  w.oy = oy;
  w.tiles = tiles;
  w.resolution = RES;
  w.trace_below = P[P_TRACE_BELOW];
  w.trace_grade = P[P_TRACE_GRADE];
  w.clear_margin = P[P_CLEAR_MARGIN];
  w.gate = P[P_GATE];
  w.sensor_x = P[P_TRANS + 0] / RES - (real)ox;
  w.sensor_y = P[P_TRANS + 1] / RES - (real)oy;
  w.sensor_variance = P[P_SIGMA_Z2];
  w.tilt_variance = walk_tilt_variance(P[P_SIGMA_RP + 0], P[P_SIGMA_RP + 1], P[P_SIGMA_RP + 3]);
  return w;
}

// The highest known surface and free-space proof of each walk tile, then (tile_top_all, one
// work-item) the highest surface of the map and the sector tables.
__kernel void tile_tops(__global const float* height, __global const float* free_height, __constant real* P, int ox,
                        int oy, int tiles, __global float* tile_top, __global float* tile_free) {
  const int t = get_global_id(0);
  if (t >= tiles * tiles) return;
  float top, proof;
  walk_tile_summary(t % tiles, t / tiles, walk_params(P, ox, oy, tiles), height, free_height, &top, &proof);
  tile_top[t] = top;
  tile_free[t] = proof;
}

__kernel void tile_top_all(__global float* tile_top, __global const float* tile_free, int tiles, __constant real* P,
                           int ox, int oy, __global const float* height, __global const float* free_height,
                           __global float* sector_table, __global float* sector_free) {
  if (get_global_id(0) != 0) return;
  float top = -INFINITY;
  for (int t = 0; t < tiles * tiles; ++t) top = fmax(top, tile_top[t]);
  tile_top[tiles * tiles] = top;
  const WalkParams w = walk_params(P, ox, oy, tiles);
  walk_sector_table(N, tiles, w.sensor_x, w.sensor_y, tile_top, sector_table);
  walk_sector_free(w, tile_free, height, free_height, sector_free);
}

// Pass 3, per ray, on the map as it was before this scan (kernels/ray_walk.cl): free space below
// the base, and the surfaces the ray saw through.
__kernel void walk_rays(__global const float* points, __global const int* cell, int count, __constant real* P,
                        int ox, int oy, int tiles, __global const float* tile_top, __global const float* tile_free,
                        __global const float* sector_table, __global const float* sector_free,
                        __global const float* height, __global const float* variance,
                        __global const float* offset_x, __global const float* offset_y,
                        __global float* free_height, __global float* free_crossing, __global int* seen_through,
                        __global int* counters) {
  const int i = get_global_id(0);
  if (i >= count || cell[i] == -1) return;
  atomic_inc(&counters[C_TRACED]);
  const real3 p = convert_real3(vload3(i, points));
  real wx, wy, wz;
  measure_world(P, p.x, p.y, p.z, &wx, &wy, &wz);
  const real r2 = measure_range2(p.x, p.y, p.z);
  const WalkParams w = walk_params(P, ox, oy, tiles);
  const WalkRay ray = make_walk_ray(wx, wy, wz, P[P_TRANS + 0], P[P_TRANS + 1], P[P_TRANS + 2], sqrt(r2),
                                    measure_variance(P, p.x, p.y, p.z, r2), P[P_RANGE_SIGMA], w);
  walk_ray(ray, w, tile_top, tile_free, sector_table, sector_free, height, variance, offset_x,
           offset_y, free_height, free_crossing, seen_through);
}

// The layers the detection stages read, unwrapped: out[iy * N + ix] = layer[slot(ix, iy)].
__kernel void unwrap_layers(__global const float* height, __global const float* variance,
                            __global const float* free_height, __global const float* free_crossing,
                            __global const float* offset_x, __global const float* offset_y,
                            __global const float* moment_xx, __global const float* moment_xy,
                            __global const float* moment_yy, int ox, int oy, __global float* out_height,
                            __global float* out_variance, __global float* out_free, __global float* out_crossing,
                            __global float* out_offset_x, __global float* out_offset_y, __global float* out_moment_xx,
                            __global float* out_moment_xy, __global float* out_moment_yy) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int s = map_slot(ox, oy, i % N, i / N);
  out_height[i] = height[s];
  out_variance[i] = variance[s];
  out_free[i] = free_height[s];
  out_crossing[i] = free_crossing[s];
  out_offset_x[i] = offset_x[s];
  out_offset_y[i] = offset_y[s];
  out_moment_xx[i] = moment_xx[s];
  out_moment_xy[i] = moment_xy[s];
  out_moment_yy[i] = moment_yy[s];
}
