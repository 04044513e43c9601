// The plane of one ground tile (GPF's seed fit and refits, Zermas et al. 2017; the paper's
// section 3.2) and the ground between the tiles' centres (the paper's second change), written
// once in the common subset of C++ and OpenCL C: src/ground/ground_seed.hpp includes it for the
// CPU and the ground program is built with it, so both backends give every tile the same plane
// and every cell the same ground, bit for bit.
//
// A tile's cells c = 0 .. cells - 1 run row-major over its tw columns from cell (x0, y0) of the
// unwrapped n x n layers; res[c] is cell c's residual to the tile's predicted plane where the cell
// is a candidate (kernels/ground_seed.cl), NaN elsewhere. A plane is z = a (x - robot_x) +
// b (y - robot_y) + c over the world x and y of cell centres.
//
// The side that includes this file defines RELIEF_GLOBAL (an address-space qualifier), `real`,
// and fabs for it.

typedef struct {
  real th_seeds, th_dist;
  real gate;   // σ (mapper.mahalanobis_gate): a cell picks within th_seeds or th_dist, or this many of its σ
  real prior;  // min_support * side^2 / 12: the slope prior's weight
  real robot_x, robot_y, resolution;
  int origin_x, origin_y;  // world index of local cell (0, 0)
  int n_iter, min_support;
} GroundFitParams;

inline real ground_cell_center(int origin, int i, real resolution) {
  return ((real)(origin + i) + (real)0.5) * resolution;
}

inline real ground_plane_at(real a, real b, real c, real x, real y, real robot_x, real robot_y) {
  return a * (x - robot_x) + b * (y - robot_y) + c;
}

// The weighted least-squares sums of the cells one fit picks, about the first of them (u, v: a
// centre's offsets from that cell's; w: the weights' sum, count: the cells').
typedef struct {
  int count;
  real rx, ry;  // the first cell's centre
  real w, uu, uv, u, vv, v, zu, zv, z;
} GroundMoments;

// The sums over the candidates that `seeds` picks (within th_seeds of the lowest point
// representative `lpr`) or else those within th_dist of the plane (a, b, c), in the tile's order.
// A cell also counts within `gate` σ of its own height (eq. 4): where each ring is one frame's and
// pose noise moves it by more than th_dist, the lowest rings alone would be the plane, and every
// ring that stood 2σ higher would stand above it (squared: no square root on either side).
// Such a cell also weighs less, by the share of th_dist's noise (th_dist / gate σ) in its own
// variance: two rings of two frames 0.3 m apart in one tile, 0.15 m apart in height by their pose
// errors, would tilt its plane by a grade of 0.25 at equal weights, against the slope prior; a
// cell no noisier than that weighs 1, as every cell did before.
inline GroundMoments ground_moments(RELIEF_GLOBAL const real* res, RELIEF_GLOBAL const float* height,
                                    RELIEF_GLOBAL const float* variance, int n, int x0, int y0, int tw, int cells,
                                    int seeds, real lpr, real a, real b, real c, GroundFitParams p) {
  GroundMoments m = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const real th2 = p.th_dist * p.th_dist;
  for (int k = 0, iy = y0; k < cells; ++iy) {
    const real y = ground_cell_center(p.origin_y, iy, p.resolution);
    for (int ix = x0; ix < x0 + tw; ++ix, ++k) {
      const real r = res[k];
      if (r != r) continue;
      const real x = ground_cell_center(p.origin_x, ix, p.resolution);
      const real h = (real)height[iy * n + ix];
      const real d = seeds ? r - lpr : h - ground_plane_at(a, b, c, x, y, p.robot_x, p.robot_y);
      const real noise2 = p.gate * p.gate * (real)variance[iy * n + ix];
      const int picked = fabs(d) < (seeds ? p.th_seeds : p.th_dist) || d * d < noise2;
      if (!picked) continue;
      if (m.count++ == 0) {
        m.rx = x;
        m.ry = y;
      }
      const real w = noise2 > th2 ? th2 / noise2 : (real)1;
      const real u = x - m.rx, v = y - m.ry;
      m.w += w;
      m.uu += w * (u * u);
      m.uv += w * (u * v);
      m.u += w * u;
      m.vv += w * (v * v);
      m.v += w * v;
      m.zu += w * (u * h);
      m.zv += w * (v * h);
      m.z += w * h;
    }
  }
  return m;
}

inline int ground_same_moments(GroundMoments s, GroundMoments t) {
  return s.count == t.count && s.rx == t.rx && s.ry == t.ry && s.w == t.w && s.uu == t.uu && s.uv == t.uv &&
         s.u == t.u && s.vv == t.vv && s.v == t.v && s.zu == t.zu && s.zv == t.zv && s.z == t.z;
}

// Least squares z = a u + b v + c from the sums, pulled towards the predicted slope (pa, pb) by a
// prior worth min_support cells spread over the tile: a tile with little ground keeps the slope
// of its neighbours instead of tilting on noise. LDL^T of the symmetric 3x3 normal matrix
// (positive definite with the prior); the plane is written out about the robot.
inline void ground_solve(GroundMoments m, real pa, real pb, GroundFitParams p, real* plane) {
  const real a00 = m.uu + p.prior, a01 = m.uv, a02 = m.u;
  const real a11 = m.vv + p.prior, a12 = m.v, a22 = m.w;
  const real b0 = m.zu + p.prior * pa, b1 = m.zv + p.prior * pb, b2 = m.z;
  const real d0 = a00, l10 = a01 / d0, l20 = a02 / d0;
  const real d1 = a11 - l10 * l10 * d0;
  const real l21 = (a12 - l20 * l10 * d0) / d1;
  const real d2 = a22 - l20 * l20 * d0 - l21 * l21 * d1;
  const real y0 = b0, y1 = b1 - l10 * y0, y2 = b2 - l20 * y0 - l21 * y1;
  const real x2 = y2 / d2, x1 = y1 / d1 - l21 * x2, x0 = y0 / d0 - l10 * x1 - l20 * x2;
  plane[0] = x0;
  plane[1] = x1;
  plane[2] = x2 - (x0 * (m.rx - p.robot_x) + x1 * (m.ry - p.robot_y));
}

// The tile's plane: fitted to the seeds, then refitted n_iter times to the candidates within
// th_dist of it. A refit that picks what the fit before it picked ends the refits (the same sums
// give the same plane, and so would every refit after it). Returns 1 with `plane` written, or 0
// where a fit has fewer than min_support cells (the tile keeps its prediction).
inline int ground_fit_tile(RELIEF_GLOBAL const real* res, RELIEF_GLOBAL const float* height,
                           RELIEF_GLOBAL const float* variance, int n, int x0, int y0, int tw, int cells, real lpr,
                           real pa, real pb, GroundFitParams p, real* plane) {
  GroundMoments m = ground_moments(res, height, variance, n, x0, y0, tw, cells, 1, lpr, 0, 0, 0, p);
  if (m.count < p.min_support) return 0;
  ground_solve(m, pa, pb, p, plane);
  for (int it = 0; it < p.n_iter; ++it) {
    const GroundMoments next =
        ground_moments(res, height, variance, n, x0, y0, tw, cells, 0, lpr, plane[0], plane[1], plane[2], p);
    if (next.count < p.min_support) return 0;
    if (ground_same_moments(next, m)) break;
    m = next;
    ground_solve(m, pa, pb, p, plane);
  }
  return 1;
}

// Where cell i of a row (or column) lies among the centres of the tiles of t cells, nt of them:
// the two tiles whose planes it blends, t0 <= t1, and the weight of t1.
inline void ground_blend_axis(int i, int t, int nt, int* t0, int* t1, real* w) {
  const real f = ((real)i + (real)0.5) / (real)t - (real)0.5, last = (real)(nt - 1);
  const real clamped = f < (real)0 ? (real)0 : (last < f ? last : f);
  *t0 = (int)clamped < nt - 1 ? (int)clamped : nt - 1;
  *t1 = *t0 + 1 < nt - 1 ? *t0 + 1 : nt - 1;
  *w = clamped - (real)*t0;
}

// The ground under a cell: the planes (a, b, c per tile, the nt x nt tiles row-major) of the four
// nearest tile centres, blended bilinearly so that no seam appears at tile borders. (tx0, tx1, wx)
// and (ty0, ty1, wy) are ground_blend_axis's for the cell's column and row; dx, dy its centre's
// offsets from the robot.
inline real blended_ground(RELIEF_GLOBAL const real* planes, int nt, int tx0, int tx1, real wx, int ty0,
                           int ty1, real wy, real dx, real dy) {
#define RELIEF_TILE_Z(TX, TY) \
  (planes[3 * ((TY) * nt + (TX))] * dx + planes[3 * ((TY) * nt + (TX)) + 1] * dy + planes[3 * ((TY) * nt + (TX)) + 2])
  return ((real)1 - wy) * (((real)1 - wx) * RELIEF_TILE_Z(tx0, ty0) + wx * RELIEF_TILE_Z(tx1, ty0)) +
         wy * (((real)1 - wx) * RELIEF_TILE_Z(tx0, ty1) + wx * RELIEF_TILE_Z(tx1, ty1));
#undef RELIEF_TILE_Z
}

// A cell's class from its height h (NaN: unknown), the variance v of that height (eq. 4) and the
// ground g under it: 0 unknown, 1 ground, 2 above (h - g > above), 3 below (g - h > below);
// CellClass and kernels/layouts.cl's codes. Above and below also need the difference to exceed
// `gate` σ of the height: far away, one frame's pose error moves a ring of cells by more than the
// thresholds (0.2° of pitch is 3.5 cm at 10 m, per σ), and a ring that stands 2σ above its
// neighbours is noise, not an obstacle. (Squared, so that neither side takes a square root.)
inline int ground_class(float h, float v, float g, float above, float below, real gate) {
  if (h != h) return 0;
  const real d = (real)(h - g), noise2 = gate * gate * (real)v;
  if (h - g > above && d * d > noise2) return 2;
  if (g - h > below && d * d > noise2) return 3;
  return 1;
}
