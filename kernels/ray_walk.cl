// The walk of one lidar ray through the map, written once in the common subset of C++ and
// OpenCL C: src/map/mapper.cpp includes it (through src/map/ray_walk.hpp) and the mapping
// program is built with it, so both backends visit the same cells and decide alike.
//
// A ray runs from its return back to the sensor. In every cell it crosses it proves two things:
//  - free space: where the ray may be below the ground, the lowest crossing is kept in
//    `free_height` (the hole detector's proof that the ground is missing), raised by what the
//    pose's noise may have done to the ray, and as measured in `free_crossing` (where the ray went
//    if the pose was right: where a hole's edge lies). The ground may be there
//    wherever it lies below the base height plus `trace_grade` per metre from the sensor: on a
//    slope up ahead, the rays into a pit never pass below the base height itself;
//  - visibility: a ray that passes clearly below a cell's stored surface proves that surface is
//    not there any more (a person who walked on, a car that drove off, a frame with a bad pose).
//    The cell is marked `seen_through`; the fusion that follows forgets or lowers it.
// The surface is where its points were: the cell's surface centroid (offset_x/y). The ray proves
// something about it only where it passes that point, within `lateral` cells (a ray that passes
// beside a thin pole in the corner of its cell proves nothing about the pole), and only more than
// RELIEF_WALK_NOISE_SIGMAS range σ before its return (noise puts a return that far behind the
// surface it hit).
// There, "clearly below" means below the surface by more than clear_margin and by the gate in σ
// of the cell's height and of the ray's own height at that point (eq. 4 split along the ray:
// walk_line_variance). The return's own cell counts too: a ray that passes under a surface's
// centroid and ends farther on in the same cell went through where the surface was.
//
// Most rays can clear nothing: they pass far above every surface. The map is summarised in
// square tiles of RELIEF_WALK_TILE cells holding their highest known surface; a tile that the
// ray crosses above that height and above the base is skipped whole. And a ray runs straight
// out from the sensor, so what it can still meet on its way back lies in its own direction and
// nearer: the walk stops where the rising ray is above the highest surface of the tiles in its
// azimuth sector that are no farther from the sensor (the sector table). Where the ray may be
// below the ground, a crossing proves free space only if it is lower than the proof the cell
// holds (a minimum only falls), and on a cell with a surface only if that proof is not yet within
// clear_margin of the surface (walk_tile_summary says why no more is needed): the tiles and sectors
// keep their highest such proofs too, and a tile or a rest of the walk that would lower none is
// skipped in the same way.
//
// The side that includes this file defines RELIEF_GLOBAL (an address-space qualifier), `real`,
// floor/fabs/fmin/fmax/sqrt for `real`, INFINITY, load_float (a read of a float that other rays
// may be lowering), atomic_min_float and mark_seen_through.

#define RELIEF_WALK_TILE 8
// How far behind the surface it hit range noise may put a return, in σ_r: 3 σ of the distance
// between the return and the surface's centroid, each as noisy along the ray as one return
// (3 √2; the centroid of a kerb's top lies a few centimetres in front of its face, and a return
// at its foot a few behind it).
#define RELIEF_WALK_NOISE_SIGMAS 4.2426406871192848
// A cell is seen through only by a ray that passes this close (in cells) to its surface
// centroid: objects thinner than twice this can hide in a cell corner and are left alone.
#define RELIEF_WALK_LATERAL 0.3
// Azimuth sectors of the sector table. An angle is measured as the "diamond angle" in [0, 4)
// (dy / (|dx| + |dy|) per quadrant), monotonic in the true angle and free of atan2, whose last
// bits differ between libm and OpenCL.
#define RELIEF_WALK_SECTORS 512

inline int walk_wrap(int g, int n) {
  const int r = g % n;
  return r < 0 ? r + n : r;
}

inline int walk_clamp(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

// A storage index one step out of [0, n) brought back in (walk_wrap without the division).
inline int walk_wrap_step(int c, int n) { return c < 0 ? c + n : (c >= n ? c - n : c); }

typedef struct {
  real ax, ay;    // the return, in local cell units (world / resolution - map origin)
  real dx, dy;    // sensor minus return, in cell units
  real z0, dz;    // the return's height, sensor minus return height (m)
  real t_noise;   // fraction of the ray, from its return, where range noise may still lie
  real variance;  // m², the return's height variance (eq. 4)
  real sensor_variance;   // m², of the sensor's height: moves the whole line (eq. 4, J_r Σ_r J_rᵀ)
  real angular_variance;  // m², at the return, of what tilts the line about the sensor
  real pose_tilt_variance;  // m², at the return, the part of that from the pose's roll and pitch
} WalkRay;

typedef struct {
  int n;              // cells per side
  int ox, oy;         // world index of local cell (0, 0)
  int tiles;          // tiles per side
  real resolution;    // m per cell
  real trace_below;   // m: free space is recorded below this height at the sensor
  real trace_grade;   // and below a height that rises this much per metre away from it
  real clear_margin;  // m
  real gate;          // σ
  real sensor_x, sensor_y;  // the sensor, in local cell units
  real sensor_variance;     // m², the pose's height variance Σ_r(z, z)
  real tilt_variance;       // rad², walk_tilt_variance of its roll and pitch covariance
} WalkParams;

// The ray from the sensor (sx, sy, sz) to its return (wx, wy, wz), world frame, m. `variance` is
// the return's height variance (eq. 4); the map's layout and the pose's variances come from `w`.
inline WalkRay make_walk_ray(real wx, real wy, real wz, real sx, real sy, real sz, real range,
                             real variance, real range_sigma, const WalkParams w) {
  const real resolution = w.resolution;
  const int ox = w.ox, oy = w.oy;
  const real sensor_variance = w.sensor_variance;
  WalkRay r;
  r.ax = wx / resolution - (real)ox;
  r.ay = wy / resolution - (real)oy;
  r.dx = (sx - wx) / resolution;
  r.dy = (sy - wy) / resolution;
  r.z0 = wz;
  r.dz = sz - wz;
  r.t_noise = range > 0 ? (real)RELIEF_WALK_NOISE_SIGMAS * range_sigma / range : (real)1;
  r.variance = variance;
  // Eq. 4 along the ray. Range noise (σ_r² c², c the beam's z component) moves the return along
  // its line, not the line; the sensor's height moves the whole line; the rest (divergence, roll
  // and pitch) tilts it about the sensor, so it grows with the distance from the sensor.
  const real c = range > 0 ? r.dz / range : (real)0;
  r.sensor_variance = sensor_variance;
  r.angular_variance = fmax((real)0, variance - range_sigma * range_sigma * c * c - sensor_variance);
  // A tilt of the pose by δ moves the line's height by δ times the distance from the sensor.
  r.pose_tilt_variance = w.tilt_variance * ((r.dx * r.dx + r.dy * r.dy) * (resolution * resolution));
  return r;
}

// The largest eigenvalue of the pose's 2x2 roll/pitch covariance [a b; b d]: its variance of tilt
// in the worst direction, which bounds the tilt along any ray.
inline real walk_tilt_variance(real a, real b, real d) {
  const real spread = (real)0.5 * (a - d);
  return (real)0.5 * (a + d) + sqrt(spread * spread + b * b);
}

// The height variance of the ray's line at parameter t (0 at the return, 1 at the sensor).
inline real walk_line_variance(const WalkRay r, real t) {
  const real s = (real)1 - t;
  return r.sensor_variance + s * s * r.angular_variance;
}

// The part of that variance that the pose gives (its height and its tilt): common to every ray
// of the scan, so no minimum over many rays averages it out.
inline real walk_pose_variance(const WalkRay r, real t) {
  const real s = (real)1 - t;
  return r.sensor_variance + s * s * r.pose_tilt_variance;
}

// What a proof adds to the ray's height for a pose variance (walk_pose_variance): the gate in σ.
inline real walk_allowance(const WalkParams w, real pose_variance) {
  return pose_variance > 0 ? w.gate * sqrt(pose_variance) : (real)0;
}

// The free-space proof (free_height: the lowest height a ray crossed the cell at) of local cell
// (ix, iy) that a ray could still usefully lower: +inf when it has none, -inf when no lower one
// would change what is read. What matters: the whole proof of an unknown cell (the hole
// detector's and the ring gaps' evidence), and of a known cell only whether some ray crossed it
// within `margin` of its surface (the moved-in rule reads no more: in_own_shadow in
// src/geometry/non_convex.cpp asks for a crossing in the lower half of an obstacle's height, and an
// obstacle stands more than twice the margin tall). "Within" by the ray's height: the proof may
// lie above it by what the pose's noise adds to every proof there (walk_cell).
inline float walk_open_proof(int ix, int iy, float h, float f, const WalkParams w) {
  if (f != f) return INFINITY;
  if (h != h) return f;
  real done = (real)h + w.clear_margin;
  if (w.sensor_variance + w.tilt_variance > 0) {
    const real ex = ((real)ix + (real)0.5 - w.sensor_x) * w.resolution;
    const real ey = ((real)iy + (real)0.5 - w.sensor_y) * w.resolution;
    done += walk_allowance(w, w.sensor_variance + (ex * ex + ey * ey) * w.tilt_variance);
  }
  return (real)f <= done ? -INFINITY : f;
}

// What the walk needs to know of tile (tx, ty), in one pass over its cells: *top, its highest
// known surface (-inf when it has none), and *proof, the highest walk_open_proof of its cells. A
// ray that crosses the tile no lower than *proof can lower no proof that matters, and where it
// sees through nothing either the tile is skipped.
inline void walk_tile_summary(int tx, int ty, const WalkParams w, RELIEF_GLOBAL const float* height,
                              RELIEF_GLOBAL const float* free_height, float* top, float* proof) {
  const int n = w.n;
  float highest = -INFINITY, open = -INFINITY;
  const int x0 = tx * RELIEF_WALK_TILE, y0 = ty * RELIEF_WALK_TILE;
  const int x1 = x0 + RELIEF_WALK_TILE, y1 = y0 + RELIEF_WALK_TILE;
  const int col0 = walk_wrap(w.ox + x0, n);
  for (int iy = y0; iy < y1 && iy < n; ++iy) {
    const int row = walk_wrap(w.oy + iy, n) * n;
    int col = col0;
    for (int ix = x0; ix < x1 && ix < n; ++ix) {
      const float h = height[row + col], f = free_height[row + col];
      if (h > highest) highest = h;
      if (!(f <= open)) open = fmax(open, walk_open_proof(ix, iy, h, f, w));
      col = walk_wrap_step(col + 1, n);
    }
  }
  *top = highest;
  *proof = open;
}

// Narrows [*t0, *t1) to the parameters where a + t d lies in [0, size), along one axis; 0 when
// the ray never does.
inline int walk_clip(real a, real d, real size, real* t0, real* t1) {
  if (d == 0) return a >= 0 && a < size;
  const real ta = ((real)0 - a) / d, tb = (size - a) / d;
  *t0 = fmax(*t0, fmin(ta, tb));
  *t1 = fmin(*t1, fmax(ta, tb));
  return 1;
}

// Next parameter at which the ray leaves cell `c` along one axis (a + t d crosses c or c + 1);
// inv_d = 1 / d.
inline real walk_boundary(int c, real a, real d, real inv_d, real inf) {
  if (d > 0) return ((real)(c + 1) - a) * inv_d;
  if (d < 0) return ((real)c - a) * inv_d;
  return inf;
}

// Does the ray, crossing cell (cx, cy) (storage slot `slot`) for t in [t_enter, t_exit), pass
// clearly below the cell's surface where that surface is? Marks the cell seen through if so.
inline void walk_see_through(const WalkRay r, const WalkParams w, int slot, int cx, int cy, real t_enter,
                             real t_exit, RELIEF_GLOBAL const float* height, RELIEF_GLOBAL const float* variance,
                             RELIEF_GLOBAL const float* offset_x, RELIEF_GLOBAL const float* offset_y,
                             RELIEF_GLOBAL int* seen_through) {
  if (!(t_exit > r.t_noise)) return;  // the whole crossing lies within the return's range noise
  const real h = height[slot];
  if (h != h) return;
  // Below the surface by clear_margin at least, somewhere in the cell: most cells fail here.
  const real z_low = fmin(r.z0 + r.dz * t_enter, r.z0 + r.dz * t_exit);
  if (!(z_low < h - w.clear_margin)) return;
  // The surface centroid relative to the return, in cells, and its distance from the ray's line.
  const real qx = ((real)cx + (real)0.5 + (real)offset_x[slot] / w.resolution) - r.ax;
  const real qy = ((real)cy + (real)0.5 + (real)offset_y[slot] / w.resolution) - r.ay;
  const real length2 = r.dx * r.dx + r.dy * r.dy;
  if (!(length2 > 0)) return;  // a vertical ray passes no surface beside its return
  const real across = fabs(r.dx * qy - r.dy * qx);  // times sqrt(length2)
  const real lateral = (real)RELIEF_WALK_LATERAL;
  if (!(across * across <= lateral * lateral * length2)) return;
  // Where the ray passes the centroid, within this cell: that far before its return, that high.
  const real t = fmin(fmax((qx * r.dx + qy * r.dy) / length2, t_enter), t_exit);
  if (t < r.t_noise) return;
  const real z = r.z0 + r.dz * t;
  const real margin = fmax(w.clear_margin, w.gate * sqrt((real)variance[slot] + walk_line_variance(r, t)));
  if (z < h - margin) mark_seen_through(&seen_through[slot]);
}

// Cell (cx, cy), storage slot `slot`, crossed by the ray for t in [t_enter, t_exit); the ray may
// be below the ground for t < t_free. `under` is 0 where the ray passes no surface of the cell's
// tile by clear_margin (walk_see_through would find none).
inline void walk_cell(const WalkRay r, const WalkParams w, real t_free, int under, int slot, int cx, int cy,
                      real t_enter, real t_exit,
                      RELIEF_GLOBAL const float* height, RELIEF_GLOBAL const float* variance,
                      RELIEF_GLOBAL const float* offset_x, RELIEF_GLOBAL const float* offset_y,
                      RELIEF_GLOBAL float* free_height, RELIEF_GLOBAL float* free_crossing,
                      RELIEF_GLOBAL int* seen_through) {
  // Free space where the ground may be: the ray's height where it leaves the cell towards the
  // sensor, raised by the gate in σ of what the pose's noise does to it there. A scan whose pose
  // is tilted or low puts all its rays below where they were, and the lowest crossing of many
  // frames is the frame that erred lowest: a proof must hold wherever the pose may have put the
  // ray. Range noise and divergence are not counted: they move one ray, not the scan.
  if (t_enter < t_free) {
    // The allowance is never negative: a cell whose proof is no higher than the ray keeps it, and
    // the square root is not taken.
    const real z = r.z0 + r.dz * t_exit;
    if (!(load_float(&free_height[slot]) <= (float)z))
      atomic_min_float(&free_height[slot], (float)(z + walk_allowance(w, walk_pose_variance(r, t_exit))));
    // The crossing itself: no lower than free_height where the pose has no variance.
    if (!(load_float(&free_crossing[slot]) <= (float)z)) atomic_min_float(&free_crossing[slot], (float)z);
  }
  if (under)
    walk_see_through(r, w, slot, cx, cy, t_enter, t_exit, height, variance, offset_x, offset_y, seen_through);
}

inline real walk_diamond(real x, real y) {
  const real s = fabs(x) + fabs(y);
  if (s == 0) return 0;
  if (y >= 0) return x >= 0 ? y / s : (real)1 - x / s;
  return x < 0 ? (real)2 - y / s : (real)3 + x / s;
}

inline int walk_sector(real x, real y) {
  const int k = (int)floor(walk_diamond(x, y) * (real)(RELIEF_WALK_SECTORS / 4));
  return walk_clamp(k, 0, RELIEF_WALK_SECTORS - 1);
}

// Range bins of the sector tables for a map of n cells: tiles from the sensor to the far corner.
inline int walk_range_bins(int n) { return (int)((real)1.5 * (real)n / (real)RELIEF_WALK_TILE) + 2; }

// The sectors [*first, *first + *count) (modulo RELIEF_WALK_SECTORS) that the square
// [x0, x1] x [y0, y1] (cell units, relative to the sensor) overlaps, widened by `slack` in
// diamond units; all of them when the square holds the sensor. Returns the square's nearest
// point's distance from the sensor, and its farthest corner's in *far.
inline real walk_square_sectors(real x0, real y0, real x1, real y1, real slack, int* first, int* count, real* far) {
  const int sectors = RELIEF_WALK_SECTORS;
  const real nx = x0 > 0 ? x0 : (x1 < 0 ? x1 : (real)0), ny = y0 > 0 ? y0 : (y1 < 0 ? y1 : (real)0);
  const real fx = fmax(fabs(x0), fabs(x1)), fy = fmax(fabs(y0), fabs(y1));
  *far = sqrt(fx * fx + fy * fy);
  *first = 0;
  *count = sectors;
  if (nx != 0 || ny != 0) {
    // The square's corners seen from the sensor, relative to its centre's direction.
    const real centre = walk_diamond((x0 + x1) / 2, (y0 + y1) / 2);
    real lo = 0, hi = 0;
    for (int c = 0; c < 4; ++c) {
      real d = walk_diamond(c & 1 ? x1 : x0, c & 2 ? y1 : y0) - centre;
      if (d > 2) d -= 4;
      if (d < -2) d += 4;
      lo = fmin(lo, d);
      hi = fmax(hi, d);
    }
    *first = (int)floor((centre + lo - slack) * (real)(sectors / 4));
    *count = (int)floor((centre + hi + slack) * (real)(sectors / 4)) - *first + 1;
    if (*count > sectors) *count = sectors;
  }
  return sqrt(nx * nx + ny * ny);
}

// Fills table[sector * bins + bin] with the highest surface of the tiles that overlap the sector
// and come within bin tiles of the sensor (sx, sy, in local cell units): a maximum over every
// tile, then a running maximum outwards. One pass, for one work-item.
inline void walk_sector_table(int n, int tiles, real sx, real sy, RELIEF_GLOBAL const float* tile_top,
                              RELIEF_GLOBAL float* table) {
  const int bins = walk_range_bins(n), sectors = RELIEF_WALK_SECTORS;
  for (int k = 0; k < sectors * bins; ++k) table[k] = -INFINITY;
  const real tile = (real)RELIEF_WALK_TILE;
  for (int t = 0; t < tiles * tiles; ++t) {
    const float top = tile_top[t];
    if (!(top > -INFINITY)) continue;
    const real x0 = (real)(t % tiles) * tile - sx, y0 = (real)(t / tiles) * tile - sy;
    int first, count;
    real far;
    const real near = walk_square_sectors(x0, y0, x0 + tile, y0 + tile, 0, &first, &count, &far);
    const int bin = walk_clamp((int)floor(near / tile), 0, bins - 1);
    for (int k = 0; k < count; ++k) {
      const int at = walk_wrap(first + k, sectors) * bins + bin;
      if (top > table[at]) table[at] = top;
    }
  }
  for (int sector = 0; sector < sectors; ++sector)
    for (int b = 1; b < bins; ++b)
      if (table[sector * bins + b - 1] > table[sector * bins + b])
        table[sector * bins + b] = table[sector * bins + b - 1];
}

// How far (cells, and diamond units of angle) a cell is registered beyond its own extent in
// walk_sector_free: the ray's distance from the sensor and its sector are computed along the ray,
// the cell's from its corners, and the two may round apart.
#define RELIEF_WALK_SLACK 1e-3

// Registers `proof` in free_table at the sectors [first, first + count) (modulo
// RELIEF_WALK_SECTORS) and the range bins from distance `near` to `far` (cells from the sensor),
// each widened by RELIEF_WALK_SLACK: what walk_square_sectors gives for a square.
inline void walk_register_proof(int first, int count, real near, real far, float proof, int bins,
                                RELIEF_GLOBAL float* free_table) {
  const real tile = (real)RELIEF_WALK_TILE, slack = (real)RELIEF_WALK_SLACK;
  const int b0 = walk_clamp((int)floor((near - slack) / tile), 0, bins - 1);
  const int b1 = walk_clamp((int)floor((far + slack) / tile), 0, bins - 1);
  for (int k = 0; k < count; ++k) {
    RELIEF_GLOBAL float* of_sector = free_table + walk_wrap(first + k, RELIEF_WALK_SECTORS) * bins;
    for (int b = b0; b <= b1; ++b)
      if (proof > of_sector[b]) of_sector[b] = proof;
  }
}

// A tile that spans more sectors than this (one near the sensor) is registered cell by cell in
// walk_sector_free: what that costs is a few cells' sectors, what it saves is the walk of every
// ground ray whose free stretch the tile's extent would cover. Farther out a tile is as sharp.
#define RELIEF_WALK_CELL_SECTORS 16

// Fills free_table[sector * bins + bin] with the highest walk_open_proof of the cells that
// overlap the sector and reach into the bin's ring ([bin, bin + 1) tiles from the sensor, each
// cell over the whole range of distances it spans): a ray that crosses a cell at distance d from
// the sensor finds it in the bin of d. Near the sensor by cells, not tiles: the cells there that
// no ray can cross below the trace height (under and around the robot) hold no proof (+inf) for
// ever, and a tile's extent would spread them over the free stretch of every ground ray. Only
// the tiles whose summary holds such a proof are read (`tile_free`). One pass, for one work-item.
inline void walk_sector_free(const WalkParams w, RELIEF_GLOBAL const float* tile_free,
                             RELIEF_GLOBAL const float* height, RELIEF_GLOBAL const float* free_height,
                             RELIEF_GLOBAL float* free_table) {
  const int n = w.n, bins = walk_range_bins(n), sectors = RELIEF_WALK_SECTORS;
  for (int k = 0; k < sectors * bins; ++k) free_table[k] = -INFINITY;
  const real tile = (real)RELIEF_WALK_TILE, slack = (real)RELIEF_WALK_SLACK;
  int first, count;
  real near, far;
  for (int t = 0; t < w.tiles * w.tiles; ++t) {
    const float tile_proof = tile_free[t];
    if (!(tile_proof > -INFINITY)) continue;
    const int x0 = (t % w.tiles) * RELIEF_WALK_TILE, y0 = (t / w.tiles) * RELIEF_WALK_TILE;
    const real rx = (real)x0 - w.sensor_x, ry = (real)y0 - w.sensor_y;
    near = walk_square_sectors(rx, ry, rx + tile, ry + tile, slack, &first, &count, &far);
    if (count <= RELIEF_WALK_CELL_SECTORS) {
      walk_register_proof(first, count, near, far, tile_proof, bins, free_table);
      continue;
    }
    for (int iy = y0; iy < y0 + RELIEF_WALK_TILE && iy < n; ++iy) {
      const int row = walk_wrap(w.oy + iy, n) * n;
      for (int ix = x0; ix < x0 + RELIEF_WALK_TILE && ix < n; ++ix) {
        const int slot = row + walk_wrap(w.ox + ix, n);
        const float proof = walk_open_proof(ix, iy, height[slot], free_height[slot], w);
        if (!(proof > -INFINITY)) continue;
        const real cx = (real)ix - w.sensor_x, cy = (real)iy - w.sensor_y;
        near = walk_square_sectors(cx, cy, cx + 1, cy + 1, slack, &first, &count, &far);
        walk_register_proof(first, count, near, far, proof, bins, free_table);
      }
    }
  }
}

// Walks one ray. `tile_top` holds the highest known surface of each tile (-inf when none),
// tiles * tiles entries in local order (ty * tiles + tx), then the highest of them all;
// `tile_free` each tile's highest free-space proof still to be lowered (walk_tile_summary), in the
// same order. Both are taken from the map before the scan: proofs only fall during the walk, so a
// tile skipped on them is one in which the walk would change nothing that is read.
// `sector_table` is walk_sector_table's table, `sector_free` walk_sector_free's.
inline void walk_ray(const WalkRay r, const WalkParams w, RELIEF_GLOBAL const float* tile_top,
                     RELIEF_GLOBAL const float* tile_free, RELIEF_GLOBAL const float* sector_table,
                     RELIEF_GLOBAL const float* sector_free,
                     RELIEF_GLOBAL const float* height, RELIEF_GLOBAL const float* variance,
                     RELIEF_GLOBAL const float* offset_x, RELIEF_GLOBAL const float* offset_y,
                     RELIEF_GLOBAL float* free_height, RELIEF_GLOBAL float* free_crossing,
                     RELIEF_GLOBAL int* seen_through) {
  const int bins = walk_range_bins(w.n);
  const int sector = walk_sector(-r.dx, -r.dy);
  RELIEF_GLOBAL const float* sector_top = sector_table + sector * bins;
  RELIEF_GLOBAL const float* sector_proof = sector_free + sector * bins;
  const real length = sqrt(r.dx * r.dx + r.dy * r.dy);  // cells, sensor to return
  // The ray may be below the ground (below the trace height, which rises by trace_grade per metre
  // from the sensor) for t < t_free: its height less the trace height is linear in t and positive
  // at the sensor, which stands above the base. Free space is proven only by a ray whose return
  // lies below the trace height by more than the gate in σ of its own height: one that ends
  // within its noise of it may just have hit the ground, and the stretch it runs below is that
  // noise (half of all ground returns).
  const real below_0 = r.z0 - w.trace_below - w.trace_grade * length * w.resolution;
  const real below_1 = r.z0 + r.dz - w.trace_below;
  const real t_free = !(below_0 < -w.gate * sqrt(r.variance))
                          ? (real)0
                          : (below_1 <= 0 ? (real)1 : below_0 / (below_0 - below_1));
  // Most rays do nothing: they rise from a return that proves no free space and stands above
  // every surface nearer in their sector. The loop below would stop at its first step for them
  // (its height only grows and the sector's top only falls on the way in); stop them here,
  // before the clipping and the stepping are set up.
  if (r.dz > 0 && t_free <= 0 &&
      r.z0 >= (real)sector_top[walk_clamp((int)floor(length / (real)RELIEF_WALK_TILE), 0, bins - 1)] - w.clear_margin) {
    return;
  }
  const real inf = (real)INFINITY;
  const real size = (real)w.n;
  // The part of the ray inside the map, t in [t0, t1). The sensor is always inside (the map is
  // centred on it); only a return outside needs clipping.
  real t0 = 0, t1 = 1;
  if ((r.ax < 0 || r.ay < 0 || r.ax >= size || r.ay >= size) &&
      !(walk_clip(r.ax, r.dx, size, &t0, &t1) && walk_clip(r.ay, r.dy, size, &t0, &t1)))
    return;
  // A ray that rises towards the sensor can do nothing once it is above the highest surface
  // (less the margin) and past where the ground may be.
  if (r.dz > 0) t1 = fmin(t1, fmax(t_free, ((real)tile_top[w.tiles * w.tiles] - w.clear_margin - r.z0) / r.dz));
  if (!(t0 < t1)) return;

  const int tile = RELIEF_WALK_TILE;
  const int step_x = r.dx > 0 ? 1 : -1, step_y = r.dy > 0 ? 1 : -1;
  const real inv_dx = r.dx != 0 ? (real)1 / r.dx : inf, inv_dy = r.dy != 0 ? (real)1 / r.dy : inf;
  // The cell where the walk begins: the return's own, or where the ray enters the map.
  int cx = walk_clamp((int)floor(r.ax + t0 * r.dx), 0, w.n - 1);
  int cy = walk_clamp((int)floor(r.ay + t0 * r.dy), 0, w.n - 1);
  if (t0 == 0) {
    // The return's own cell: the ray ends in it, so it proves no free space there, but it may
    // have passed under the cell's surface before its return.
    const real tx = walk_boundary(cx, r.ax, r.dx, inv_dx, inf), ty = walk_boundary(cy, r.ay, r.dy, inv_dy, inf);
    walk_see_through(r, w, walk_wrap(w.oy + cy, w.n) * w.n + walk_wrap(w.ox + cx, w.n), cx, cy, 0,
                     fmin(fmin(tx, ty), (real)1), height, variance, offset_x, offset_y, seen_through);
    t0 = fmin(tx, ty);
    if (tx < ty) cx += step_x; else cy += step_y;
    if (cx < 0 || cy < 0 || cx >= w.n || cy >= w.n) return;
  }
  // The lowest range bin of sector_free that a cell crossed in the free stretch is found in: the
  // free stretch begins (1 - t_free) length from the sensor, and walk_sector_free registers each
  // cell RELIEF_WALK_SLACK beyond its extent.
  const real slack = (real)RELIEF_WALK_SLACK;
  const int free_bin =
      walk_clamp((int)floor((((real)1 - t_free) * length - (real)2 * slack) / (real)tile), 0, bins - 1);
  // The highest proof of the free stretch's bins from free_bin out to where it was first asked
  // for (NaN: not yet). The bins still ahead only get fewer, so it stays an upper bound.
  real proof = NAN;
  // A proof records the ray's height plus its pose allowance, which is least at the sensor.
  const real least_allowance = walk_allowance(w, r.sensor_variance);
  real t_enter = t0;
  while (t_enter < t1) {
    if (r.dz > 0) {
      // Nothing nearer in this direction stands above the ray (it only rises from here), and
      // where the ray may still be below the ground, no tile of its free stretch holds a proof
      // above it: what is left of the walk would change nothing.
      const int bin = walk_clamp((int)floor(((real)1 - t_enter) * length / (real)tile), 0, bins - 1);
      const real z = r.z0 + r.dz * t_enter;
      if (z >= (real)sector_top[bin] - w.clear_margin) {
        if (t_enter >= t_free) return;
        if (proof != proof) {
          proof = -INFINITY;
          for (int b = free_bin; b <= bin; ++b) proof = fmax(proof, (real)sector_proof[b]);
        }
        if (z + least_allowance >= proof) return;
        // Bin by bin: the ray rises on its way in, and meets the cells it finds in bin b no
        // farther from the sensor than the bin's far side. Not where a bin holds a cell with no
        // proof at all (+inf; a new map's first scan), which no ray height passes.
        int open = proof < (real)INFINITY;
        for (int b = free_bin; b <= bin && open; ++b) {
          const real t_far = fmax(t_enter, (real)1 - ((real)(b + 1) * (real)tile + slack) / length);
          open = r.z0 + r.dz * t_far + least_allowance >= (real)sector_proof[b];
        }
        if (open) return;
      }
    }
    const int tx = cx / tile, ty = cy / tile;
    // Where the ray leaves this tile.
    const int bx = r.dx > 0 ? (tx + 1) * tile : tx * tile, by = r.dy > 0 ? (ty + 1) * tile : ty * tile;
    const real tile_x = r.dx != 0 ? ((real)bx - r.ax) * inv_dx : inf;
    const real tile_y = r.dy != 0 ? ((real)by - r.ay) * inv_dy : inf;
    const real tile_exit = fmin(fmin(tile_x, tile_y), (real)1);
    const real z_low = fmin(r.z0 + r.dz * t_enter, r.z0 + r.dz * tile_exit);
    const int x_lo = tx * tile, y_lo = ty * tile;
    const int x_hi = walk_clamp(x_lo + tile, 0, w.n) - 1, y_hi = walk_clamp(y_lo + tile, 0, w.n) - 1;
    // Where the ray may be below the ground, its crossing is a proof only if it is lower than one
    // a cell already holds: on ground seen before (most of a ground return's last metres) the
    // tile holds lower proofs from the rays that ended in it, and is skipped.
    // The pose's allowance (never negative) is added only where it can decide.
    const int t_index = ty * w.tiles + tx;
    const real tile_proof = (real)tile_free[t_index];
    // Below a surface of the tile: a cell of it may be seen through. Most tiles are walked for
    // their proofs only, and their cells' surfaces (all lower than the tile's top) go unread.
    const int under = z_low < (real)tile_top[t_index] - w.clear_margin;
    int by_cell = under;
    if (!by_cell && t_enter < t_free && z_low < tile_proof)
      by_cell = tile_proof == (real)INFINITY || z_low + walk_allowance(w, walk_pose_variance(r, tile_exit)) < tile_proof;
    if (by_cell) {
      // Cell by cell through this tile; the storage column and row follow the steps.
      int col = walk_wrap(w.ox + cx, w.n), row = walk_wrap(w.oy + cy, w.n);
      while (cx >= x_lo && cx <= x_hi && cy >= y_lo && cy <= y_hi && t_enter < t1) {
        const real next_x = walk_boundary(cx, r.ax, r.dx, inv_dx, inf);
        const real next_y = walk_boundary(cy, r.ay, r.dy, inv_dy, inf);
        const real t_exit = fmin(fmin(next_x, next_y), (real)1);
        walk_cell(r, w, t_free, under, row * w.n + col, cx, cy, t_enter, t_exit, height, variance, offset_x,
                  offset_y, free_height, free_crossing, seen_through);
        if (next_x < next_y) {
          cx += step_x;
          col = walk_wrap_step(col + step_x, w.n);
        } else {
          cy += step_y;
          row = walk_wrap_step(row + step_y, w.n);
        }
        t_enter = t_exit;
      }
    } else {
      // Skip the tile: step to the first cell beyond it.
      if (tile_x < tile_y) {
        cx = r.dx > 0 ? bx : bx - 1;
        cy = walk_clamp((int)floor(r.ay + tile_x * r.dy), y_lo, y_hi);
      } else {
        cy = r.dy > 0 ? by : by - 1;
        cx = walk_clamp((int)floor(r.ax + tile_y * r.dx), x_lo, x_hi);
      }
      t_enter = tile_exit;
    }
    if (cx < 0 || cy < 0 || cx >= w.n || cy >= w.n || t_enter >= (real)1) return;
  }
}
