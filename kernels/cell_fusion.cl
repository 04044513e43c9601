// One cell's update from one scan (the measurement update's last pass), written once in the
// common subset of C++ and OpenCL C: src/map/cell_fusion.hpp includes it for the CPU mapper and
// the mapping program is built with it, so both backends fuse alike.
//
// The scan's points in the cell, sorted by height, give one measurement: the inverse-variance
// mean of those in its top band (the top surface wins within a scan: points far below the highest
// one are box sides or ground beside an edge, not this cell's surface). The points carry the
// sensor's part of eq. 4 only: the pose's part is the scan's one error, shared by all of them
// (kernels/point_measure.cl), so it neither separates them nor shrinks when they are averaged,
// and it is added to the mean's variance once. That measurement is then
// fused with the cell by a 1-D Kalman update gated at mahalanobis_gate σ (eq. 4's variances), or
// replaces it, or is ignored (fuse_cell says when).
//
// The side that includes this file defines `real`, and fmax and sqrt for it.

// Sums of one cell's top-band points, each weighted by its inverse variance.
typedef struct {
  real w, z, dx, dy, xx, xy, yy;
} CellSums;

// A cell's layers: height (m) and its variance (m²), the surface centroid's offset from the cell
// centre (m) and the points' second moments about the centre (m²).
typedef struct {
  real height, variance, dx, dy, xx, xy, yy;
} CellState;

// What fuse_cell did, as the mapper's counters count it.
enum { FUSE_RESET = 0, FUSE_FUSED = 1, FUSE_SEEN_THROUGH = 2, FUSE_IGNORED = 3 };

inline CellSums cell_sums_none(void) {
  CellSums s = {0, 0, 0, 0, 0, 0, 0};
  return s;
}

// Adds one point (height z, variance, offsets dx dy from the cell centre) to `s` when it lies in
// the top band: no more than `band` of its own σ below the scan's highest point in the cell.
inline void cell_sums_add(CellSums* s, real z, real variance, real dx, real dy, real z_top, real band) {
  if (z < z_top - band * sqrt(variance)) return;
  const real w = (real)1 / fmax(variance, (real)1e-12);
  s->w += w;
  s->z += w * z;
  s->dx += w * dx;
  s->dy += w * dy;
  s->xx += w * (dx * dx);
  s->xy += w * (dx * dy);
  s->yy += w * (dy * dy);
}

// Fusing N Gaussian measurements at once: the inverse-variance weighted mean, variance 1/Σw of
// the sensor's noise plus the scan's `pose_variance` at the cell (no less than min_variance). The
// second moments of the offsets are weighted and fused as the offsets are: what the side
// placement needs to tell a covered part of the cell from a noise tail (kernels/side_model.cl).
inline CellState cell_measurement(const CellSums s, real min_variance, real pose_variance) {
  CellState m;
  m.height = s.z / s.w;
  m.variance = fmax((real)1 / s.w + pose_variance, min_variance);
  m.dx = s.dx / s.w;
  m.dy = s.dy / s.w;
  m.xx = s.xx / s.w;
  m.xy = s.xy / s.w;
  m.yy = s.yy / s.w;
  return m;
}

// The cell `old` after the scan's measurement `m`, in *out (its variance not yet clamped to the
// map's limits); `seen_through`: a ray of this scan passed clearly below the cell's surface
// (kernels/ray_walk.cl). Returns what was done; FUSE_IGNORED leaves *out unset.
inline int fuse_cell(const CellState old, const CellState m, int seen_through, real gate2, CellState* out) {
  if (old.height != old.height) {
    *out = m;  // an unknown cell takes the measurement
    return FUSE_RESET;
  }
  const real d2 = (m.height - old.height) * (m.height - old.height) / (old.variance + m.variance);
  if (d2 <= gate2) {
    // 1-D Kalman update. Also where a ray passed below the surface: this scan's own returns say
    // it is still there (a ray under a car's body while its side is hit).
    const real gain = old.variance / (old.variance + m.variance);
    out->height = old.height + gain * (m.height - old.height);
    out->variance = old.variance * m.variance / (old.variance + m.variance);
    out->dx = old.dx + gain * (m.dx - old.dx);
    out->dy = old.dy + gain * (m.dy - old.dy);
    out->xx = old.xx + gain * (m.xx - old.xx);
    out->xy = old.xy + gain * (m.xy - old.xy);
    out->yy = old.yy + gain * (m.yy - old.yy);
    return FUSE_FUSED;
  }
  if (m.height > old.height) {
    // A surface above the estimate (an obstacle appeared, or the top of one came into view)
    // replaces it at once.
    *out = m;
    return FUSE_RESET;
  }
  if (seen_through) {
    // A surface below the estimate, and a ray passed below the estimate too: what stood here has
    // gone, and the lower surface is what is there now.
    *out = m;
    return FUSE_SEEN_THROUGH;
  }
  // A surface below a confident estimate: the side of what stands here. Ignored, counted.
  return FUSE_IGNORED;
}
