// Ground segmentation on the device: GPF (Zermas et al. 2017) per square tile, the tiles fitted
// ring by ring outward from the robot (one launch per ring; the tiles of a ring are
// independent), then the per-cell bilinear blend of the tile planes and the classification.
// The twin of src/ground/ground_segmentation.cpp.
#define GWG RELIEF_GROUND_WG

// G[...] and I[...]: kernels/layouts.cl.

// z = a (x - robot_x) + b (y - robot_y) + c
inline real plane_at(real a, real b, real c, real x, real y, __constant real* G) {
  return a * (x - G[G_ROBOT_X]) + b * (y - G[G_ROBOT_Y]) + c;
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

inline int reduce_int_min(int v, __local int* tmp) {
  const int lid = get_local_id(0);
  tmp[lid] = v;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = GWG / 2; s > 0; s >>= 1) {
    if (lid < s) tmp[lid] = min(tmp[lid], tmp[lid + s]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  const int total = tmp[0];
  barrier(CLK_LOCAL_MEM_FENCE);
  return total;
}

// Sums of the 8 moments of a least-squares plane fit over the work-group, in a fixed tree order
// (deterministic). Leaves the totals in sums[k * GWG].
inline void reduce_moments(real m[8], __local real* sums) {
  const int lid = get_local_id(0);
  for (int k = 0; k < 8; ++k) sums[k * GWG + lid] = m[k];
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = GWG / 2; s > 0; s >>= 1) {
    if (lid < s)
      for (int k = 0; k < 8; ++k) sums[k * GWG + lid] += sums[k * GWG + lid + s];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
}

// Which cells of the tile a fit uses. mode 0: seeds, candidates whose residual to the
// prediction lies within th_seeds of the LPR; mode 1: candidates within th_dist of `plane`.
inline bool in_fit(int mode, real r, real h, real x, real y, real lpr, __local const real* plane,
                   __constant real* G) {
  if (r != r) return false;  // not a candidate
  if (mode == 0) return fabs(r - lpr) < G[G_TH_SEEDS];
  return fabs(h - plane_at(plane[0], plane[1], plane[2], x, y, G)) < G[G_TH_DIST];
}

// The tiles of ring k (Chebyshev distance k from the robot's tile), one work-group each.
// Work-group g walks the ring's perimeter: 8k tiles, 2k per side (one tile for k = 0).
__kernel __attribute__((reqd_work_group_size(GWG, 1, 1))) void ground_tiles(
    __global const float* height, __global const float* variance, __constant real* G, __constant int* I, int k,
    __global real* tile_plane,
    __global int* tile_flags, __global real* residual, __global real* lowest) {
  __local real sums[8 * GWG];
  __local int itmp[GWG];
  __local real plane[3];
  __local real shared_value[1];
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

  // Candidates: known cells on no step within the band around the prediction (kernels/ground_seed.cl);
  // residual NaN otherwise.
  int candidates = 0;
  FOR_TILE_CELLS(c, ix, iy) {
    const float h = height[iy * N + ix];
    real r = (real)NAN;
    if (h == h) {
      const real rr = h - plane_at(pa, pb, pc, cell_center_x(ox, ix), cell_center_x(oy, iy), G);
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

  if (supported) {
    // The lowest point representative, at the level that continues the predicted ground
    // (kernels/ground_seed.cl). One work-item sorts the tile's few candidates (heap sort in the
    // tile's scratch), as the CPU does.
    if (lid == 0) {
      __global real* sorted = lowest + (long)tile * t * t;
      int m = 0;
      for (int c = 0; c < cells; ++c)
        if (res[c] == res[c]) sorted[m++] = res[c];
      sort_reals(sorted, m);
      shared_value[0] = seed_lpr(sorted, m, G[G_TH_SEEDS], I[I_N_LPR], I[I_MIN_SUPPORT]);
    }
    barrier(CLK_LOCAL_MEM_FENCE);
    const real lpr = shared_value[0];

    // Seeds, then n_iter refits on the cells within th_dist of the plane.
    for (int it = 0; it <= I[I_N_ITER] && supported; ++it) {
      const int mode = it == 0 ? 0 : 1;
      int count = 0, first = cells;
      FOR_TILE_CELLS(c, ix, iy) {
        if (in_fit(mode, res[c], height[iy * N + ix], cell_center_x(ox, ix), cell_center_x(oy, iy), lpr,
                   plane, G)) {
          ++count;
          first = min(first, c);
        }
      }
      count = reduce_int_sum(count, itmp);
      first = reduce_int_min(first, itmp);
      if (count < I[I_MIN_SUPPORT]) {
        supported = false;
        break;
      }
      // Least squares z = a u + b v + c about the first cell, pulled towards the predicted
      // slope by a prior worth min_support cells spread over the tile.
      const real rx = cell_center_x(ox, x0 + first % tw), ry = cell_center_x(oy, y0 + first / tw);
      real m[8] = {0, 0, 0, 0, 0, 0, 0, 0};  // uu uv u vv v zu zv z
      FOR_TILE_CELLS(c, ix, iy) {
        const real h = height[iy * N + ix];
        const real x = cell_center_x(ox, ix), y = cell_center_x(oy, iy);
        if (!in_fit(mode, res[c], h, x, y, lpr, plane, G)) continue;
        const real u = x - rx, v = y - ry;
        m[0] += u * u;
        m[1] += u * v;
        m[2] += u;
        m[3] += v * v;
        m[4] += v;
        m[5] += u * h;
        m[6] += v * h;
        m[7] += h;
      }
      reduce_moments(m, sums);
      if (lid == 0) {
        // LDL^T of the symmetric 3x3 normal matrix (positive definite with the prior).
        const real a00 = sums[0] + G[G_PRIOR], a01 = sums[GWG], a02 = sums[2 * GWG];
        const real a11 = sums[3 * GWG] + G[G_PRIOR], a12 = sums[4 * GWG], a22 = (real)count;
        const real b0 = sums[5 * GWG] + G[G_PRIOR] * pa, b1 = sums[6 * GWG] + G[G_PRIOR] * pb, b2 = sums[7 * GWG];
        const real d0 = a00, l10 = a01 / d0, l20 = a02 / d0;
        const real d1 = a11 - l10 * l10 * d0;
        const real l21 = (a12 - l20 * l10 * d0) / d1;
        const real d2 = a22 - l20 * l20 * d0 - l21 * l21 * d1;
        const real y0v = b0, y1v = b1 - l10 * y0v, y2v = b2 - l20 * y0v - l21 * y1v;
        const real x2 = y2v / d2, x1v = y1v / d1 - l21 * x2, x0v = y0v / d0 - l10 * x1v - l20 * x2;
        plane[0] = x0v;
        plane[1] = x1v;
        plane[2] = x2 - (x0v * (rx - G[G_ROBOT_X]) + x1v * (ry - G[G_ROBOT_Y]));
      }
      barrier(CLK_LOCAL_MEM_FENCE);
    }
  }
  if (lid == 0) {
    tile_plane[3 * tile] = supported ? plane[0] : pa;
    tile_plane[3 * tile + 1] = supported ? plane[1] : pb;
    tile_plane[3 * tile + 2] = supported ? plane[2] : pc;
    tile_flags[2 * tile] = supported;
    tile_flags[2 * tile + 1] = supported ? 0 : rings;
  }
#undef FOR_TILE_CELLS
}

// The ground under every cell: the planes of the four nearest tile centres blended bilinearly;
// then the class (0 unknown, 1 ground, 2 above, 3 below; CellClass).
__kernel void ground_blend(__global const float* height, __constant real* G, __constant int* I,
                           __global const real* tile_plane, __global float* ground, __global uchar* cls) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int ix = i % N, iy = i / N;
  const int t = I[I_T], nt = I[I_NT];
  const real fy = clamp(((real)iy + (real)0.5) / (real)t - (real)0.5, (real)0, (real)(nt - 1));
  const int ty0 = min((int)fy, nt - 1), ty1 = min(ty0 + 1, nt - 1);
  const real wy = fy - (real)ty0;
  const real fx = clamp(((real)ix + (real)0.5) / (real)t - (real)0.5, (real)0, (real)(nt - 1));
  const int tx0 = min((int)fx, nt - 1), tx1 = min(tx0 + 1, nt - 1);
  const real wx = fx - (real)tx0;
  const real x = cell_center_x(I[I_OX], ix), y = cell_center_x(I[I_OY], iy);
#define TILE_Z(TX, TY)                                                                          \
  plane_at(tile_plane[3 * ((TY) * nt + (TX))], tile_plane[3 * ((TY) * nt + (TX)) + 1],         \
           tile_plane[3 * ((TY) * nt + (TX)) + 2], x, y, G)
  const real g = ((real)1 - wy) * (((real)1 - wx) * TILE_Z(tx0, ty0) + wx * TILE_Z(tx1, ty0)) +
                 wy * (((real)1 - wx) * TILE_Z(tx0, ty1) + wx * TILE_Z(tx1, ty1));
#undef TILE_Z
  const float gf = (float)g;
  ground[i] = gf;
  const float h = height[i];
  uchar c;
  if (h != h)
    c = CLASS_UNKNOWN;
  else if (h - gf > (float)G[G_ABOVE])
    c = CLASS_ABOVE;
  else if (gf - h > (float)G[G_BELOW])
    c = CLASS_BELOW;
  else
    c = CLASS_GROUND;
  cls[i] = c;
}
