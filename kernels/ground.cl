// Ground segmentation on the device: GPF (Zermas et al. 2017) per square tile, the tiles fitted
// ring by ring outward from the robot (one launch per ring; the tiles of a ring are
// independent), then the per-cell bilinear blend of the tile planes and the classification.
// A tile's candidates, lowest point representative and fits are the CPU's own code
// (kernels/ground_seed.cl, kernels/ground_fit.cl); src/ground/ground_segmentation.cpp drives the
// same steps on the host.
#define GWG RELIEF_GROUND_WG

// G[...] and I[...]: kernels/layouts.cl.

// z = a (x - robot_x) + b (y - robot_y) + c
inline real plane_at(real a, real b, real c, real x, real y, __constant real* G) {
  return ground_plane_at(a, b, c, x, y, G[G_ROBOT_X], G[G_ROBOT_Y]);
}

inline int reduce_int_sum(int v, __local int* tmp) {
  const int lid = get_local_id(0);
  tmp[lid] = v;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = GWG / 2; s > 0; s >>= 1) {
    if (lid < s) tmp[lid] += tmp[lid + s];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  const int total = tmp[0];
  barrier(CLK_LOCAL_MEM_FENCE);
  return total;
}

// The tiles of ring k (Chebyshev distance k from the robot's tile), one work-group each.
// Work-group g walks the ring's perimeter: 8k tiles, 2k per side (one tile for k = 0).
__kernel __attribute__((reqd_work_group_size(GWG, 1, 1))) void ground_tiles(
    __global const float* height, __global const float* variance, __constant real* G, __constant int* I, int k,
    __global real* tile_plane, __global int* tile_flags, __global real* residual, __global real* lowest) {
  __local int itmp[GWG];
  __local real plane[3];
  __local int rings_shared[1];
  const int lid = get_local_id(0), g = get_group_id(0);
  const int nt = I[I_NT], t = I[I_T], ox = I[I_OX], oy = I[I_OY];
  int tx = I[I_RTX], ty = I[I_RTY];
  if (k > 0) {
    const int side = g / (2 * k), o = g % (2 * k);
    if (side == 0) {
      tx = I[I_RTX] - k + o;
      ty = I[I_RTY] - k;
    } else if (side == 1) {
      tx = I[I_RTX] + k;
      ty = I[I_RTY] - k + o;
    } else if (side == 2) {
      tx = I[I_RTX] + k - o;
      ty = I[I_RTY] + k;
    } else {
      tx = I[I_RTX] - k;
      ty = I[I_RTY] + k - o;
    }
  }
  if (tx < 0 || ty < 0 || tx >= nt || ty >= nt) return;  // the whole work-group
  const int tile = ty * nt + tx;

  // The prediction: the mean plane of the neighbours one ring closer, supported ones first.
  if (lid == 0) {
    if (k == 0) {
      plane[0] = G[G_ROBOT_A];
      plane[1] = G[G_ROBOT_B];
      plane[2] = G[G_ROBOT_C];
      rings_shared[0] = 0;
    } else {
      real sa = 0, sb = 0, sc = 0, aa = 0, ab = 0, ac = 0;
      int n_supported = 0, n_all = 0, rings = INT_MAX;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = tx + dx, ny = ty + dy;
          if (nx < 0 || ny < 0 || nx >= nt || ny >= nt) continue;
          if (max(abs(nx - I[I_RTX]), abs(ny - I[I_RTY])) != k - 1) continue;
          const int nb = ny * nt + nx;
          const real pa = tile_plane[3 * nb], pb = tile_plane[3 * nb + 1], pc = tile_plane[3 * nb + 2];
          if (tile_flags[2 * nb]) {
            sa += pa;
            sb += pb;
            sc += pc;
            ++n_supported;
          } else {
            aa += pa;
            ab += pb;
            ac += pc;
            ++n_all;
          }
          rings = min(rings, tile_flags[2 * nb + 1] + 1);
        }
      const int used = n_supported ? n_supported : n_all;
      plane[0] = (n_supported ? sa : aa) / (real)used;
      plane[1] = (n_supported ? sb : ab) / (real)used;
      plane[2] = (n_supported ? sc : ac) / (real)used;
      rings_shared[0] = rings;
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  const real pa = plane[0], pb = plane[1], pc = plane[2];
  const int rings = rings_shared[0];

  const int x0 = tx * t, y0 = ty * t;
  const int x1 = min(N, x0 + t), y1 = min(N, y0 + t);
  const int tw = x1 - x0, cells = tw * (y1 - y0);
  // Each work-item walks cells c = lid, lid + GWG, ... of the tile (row-major) and their (ix, iy),
  // stepping without a division per cell.
  const int step_x = GWG % tw, step_y = GWG / tw, lx = x0 + lid % tw, ly = y0 + lid / tw;
#define FOR_TILE_CELLS(c, ix, iy)                                                \
  for (int c = lid, ix = lx, iy = ly; c < cells; c += GWG, ix += step_x, iy += step_y, \
           iy += ix >= x1 ? 1 : 0, ix -= ix >= x1 ? tw : 0)
  // As ground_segmentation.cpp: max_grade per metre beyond the first tile since ground was seen.
  const real band = G[G_SEED_BAND] + G[G_MAX_GRADE] * ((real)t * RES) * (real)max(0, rings - 1);
  __global real* res = residual + (long)tile * t * t;

  // Candidates: known cells on no step within the band around the prediction
  // (kernels/ground_seed.cl); residual NaN otherwise.
  int candidates = 0;
  FOR_TILE_CELLS(c, ix, iy) {
    const float h = height[iy * N + ix];
    real r = (real)NAN;
    if (h == h) {
      const real x = ground_cell_center(ox, ix, RES), y = ground_cell_center(oy, iy, RES);
      const real rr = h - plane_at(pa, pb, pc, x, y, G);
      if (fabs(rr) < band && !ground_on_step(height, variance, N, ix, iy, G[G_STEP_RISE], G[G_GATE])) {
        r = rr;
        ++candidates;
      }
    }
    res[c] = r;
  }
  barrier(CLK_GLOBAL_MEM_FENCE);
  candidates = reduce_int_sum(candidates, itmp);
  bool supported = candidates >= I[I_MIN_SUPPORT];

  // The lowest point representative, at the level that continues the predicted ground, and the
  // fits: one work-item, in the tile's cell order, with the CPU's code (its sums in its order).
  // The candidates' residuals are sorted in the tile's scratch (heap sort).
  if (lid == 0) {
    real fitted[3] = {pa, pb, pc};
    if (supported) {
      __global real* sorted = lowest + (long)tile * t * t;
      int m = 0;
      for (int c = 0; c < cells; ++c)
        if (res[c] == res[c]) sorted[m++] = res[c];
      sort_reals(sorted, m);
      const real lpr = seed_lpr(sorted, m, G[G_TH_SEEDS], I[I_N_LPR], I[I_MIN_SUPPORT]);
      const GroundFitParams p = {G[G_TH_SEEDS], G[G_TH_DIST], G[G_GATE], G[G_PRIOR], G[G_ROBOT_X], G[G_ROBOT_Y],
                                 RES, ox, oy, I[I_N_ITER], I[I_MIN_SUPPORT]};
      real fit[3];
      supported = ground_fit_tile(res, height, variance, N, x0, y0, tw, cells, lpr, pa, pb, p, fit);
      if (supported) fitted[0] = fit[0], fitted[1] = fit[1], fitted[2] = fit[2];
    }
    tile_plane[3 * tile] = fitted[0];
    tile_plane[3 * tile + 1] = fitted[1];
    tile_plane[3 * tile + 2] = fitted[2];
    tile_flags[2 * tile] = supported;
    tile_flags[2 * tile + 1] = supported ? 0 : rings;
  }
#undef FOR_TILE_CELLS
}

// The ground under every cell and its class (kernels/ground_fit.cl).
__kernel void ground_blend(__global const float* height, __global const float* variance, __constant real* G,
                           __constant int* I, __global const real* tile_plane, __global float* ground,
                           __global uchar* cls) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int ix = i % N, iy = i / N;
  int tx0, tx1, ty0, ty1;
  real wx, wy;
  ground_blend_axis(ix, I[I_T], I[I_NT], &tx0, &tx1, &wx);
  ground_blend_axis(iy, I[I_T], I[I_NT], &ty0, &ty1, &wy);
  const real dx = ground_cell_center(I[I_OX], ix, RES) - G[G_ROBOT_X];
  const real dy = ground_cell_center(I[I_OY], iy, RES) - G[G_ROBOT_Y];
  const float g = (float)blended_ground(tile_plane, I[I_NT], tx0, tx1, wx, ty0, ty1, wy, dx, dy);
  ground[i] = g;
  cls[i] = (uchar)ground_class(height[i], variance[i], g, (float)G[G_ABOVE], (float)G[G_BELOW], G[G_GATE]);
}
