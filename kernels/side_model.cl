// Where a straight side of an obstacle cuts one of its cells, written once in the common subset of
// C++ and OpenCL C: src/geometry/side_model.hpp includes it for the CPU's box sides and hole rims
// (positive_obstacles.cpp), and the boxes program is built with it, so both backends place a
// side with the same arithmetic.
//
// A side with outward normal m cuts a cell; s is the position along m from the cell centre. The
// cell's projection on m is a trapezoid, the sum of two uniforms of half-widths a, b: the density
// rho(s) of a uniformly covered cell. The surface covers {s <= t}, and each point is seen
// displaced along m by range noise of some spread sigma (unknown: it depends on the beam's angle
// to m), so the points fall with density
//   rho(s) * Phi((t - s) / sigma)      (1[s <= t] for sigma = 0)              a cover,
// truncated to the cell: a point that the noise puts past the cell's edge is the next cell's.
// For sigma = 0 this is the uniformly covered part {s <= t} that the centroid alone can place
// (its mean rises monotonically with t). A cell just outside a face holds only the noise tail
// spilled past it (docs/evaluation.md): its points crowd towards the face, narrower than a
// uniform cover of the same mean, and read as a cover they would place the face about 1.25
// sigma out. The variance tells the two apart: the model's two parameters (t, sigma) are solved
// from the two moments (mean and variance along m), so the tail cell places the face where the
// tail starts, t <= -reach, inside its neighbour. Nothing is fitted to a scene: sigma comes from
// each cell's own points, and is bounded by the cell's reach (a wider spread cannot be told from
// the cell's own extent).
//
// A side that faces the sensor is mostly a vertical face the lidar saw (a box's, a car's, a
// wall's), and its cells hold other points: the face's own, at the face's position t along m
// and spread about it by range noise, with few of the top's (seen from below its height, a ring
// falls on a top every rho^2 dtheta / (H - z) along it). Read as a cover, whose mean lies half
// way along it, that spike puts t past the face by about the face's distance from the cell's
// inner side (docs/evaluation.md, "Box faces seen from the front"). Such a cell is read as a face:
// its points fall with density
//   rho(s) * exp(-(s - t)^2 / (2 sigma^2))                                    a face,
// truncated to the cell, and (t, sigma) are solved from the same two moments.
//
// The model's moments are integrals of the piecewise linear rho times a Gaussian or its
// distribution function, and have closed forms in exp and erfc at the trapezoid's corners
// (side_moments). Both parameters are found by false position with the Illinois rule, which
// converges superlinearly where the bisection before it halved the bracket once per evaluation.
//
// The side that includes this file defines `real` and, for it, fabs, fmin, fmax, exp, erfc, rint
// and isfinite. box_axis, at the end, gives the direction the sides are placed along.

#define SIDE_SQRT_HALF 0.70710678118654752440
#define SIDE_SQRT_2PI 2.50662827463100050242
// Beyond this many sigma from t, the Gaussian (exp(-50)) and its tail (1e-23) lie below what a
// double resolves beside the terms they are added to: taken as 0 without calling exp or erfc.
#define SIDE_FAR 10
// The grid a side offset is reported on, m: 2^-28 (3.7 nm), far below anything a lidar resolves.
#define SIDE_GRID 3.7252902984619140625e-9
// Steps of a false-position search at most; it stops long before (a few steps) when its estimate
// moves by less than the tolerance.
#define SIDE_MAX_STEPS 60

// How a cell's points are weighted about the side at t with spread sigma.
#define SIDE_UNIFORM 0  // a cover seen without noise: all of the cell up to t
#define SIDE_COVER 1    // a cover: Phi((t - s) / sigma)
#define SIDE_FACE 2     // a face: exp(-(s - t)^2 / (2 sigma^2))

// The Gaussian at u = (s - t) / sigma, and the standard normal distribution below and above u,
// each from erfc of |u| so that the smaller tail keeps its precision.
typedef struct {
  real u, gauss, below, above;
} SideCorner;

inline SideCorner side_corner(real u) {
  SideCorner c;
  c.u = u;
  const real tail = fabs(u) < (real)SIDE_FAR ? (real)0.5 * erfc(fabs(u) * (real)SIDE_SQRT_HALF) : (real)0;
  c.gauss = fabs(u) < (real)SIDE_FAR ? exp((real)-0.5 * u * u) : (real)0;
  c.below = u < 0 ? tail : (real)1 - tail;
  c.above = u < 0 ? (real)1 - tail : tail;
  return c;
}

// g[i] = the integral of u^i exp(-u^2 / 2) from c0.u to c1.u, i = 0..4 (by parts:
// g[i] = [-u^(i-1) exp(-u^2 / 2)] + (i - 1) g[i - 2]).
inline void side_gaussian_moments(const SideCorner c0, const SideCorner c1, real* g) {
  g[0] = (real)SIDE_SQRT_2PI * (c0.u >= 0 ? c0.above - c1.above : c1.below - c0.below);
  g[1] = c0.gauss - c1.gauss;
  g[2] = c0.u * c0.gauss - c1.u * c1.gauss + g[0];
  g[3] = c0.u * c0.u * c0.gauss - c1.u * c1.u * c1.gauss + 2 * g[1];
  g[4] = c0.u * c0.u * c0.u * c0.gauss - c1.u * c1.u * c1.u * c1.gauss + 3 * g[2];
}

// Adds to m[0..2] the mass and the first two moments, in v = s - t, of the density p + q v on
// [v0, v1] under weight `kind` (c0, c1: the corners at v0 and v1).
inline void side_piece(int kind, real sigma, real v0, real v1, real p, real q, const SideCorner c0,
                       const SideCorner c1, real* m) {
  real k[4];  // the integral of v^j times the weight over [v0, v1], j = 0..3
  real w0 = v0, w1 = v1;
  if (kind == SIDE_UNIFORM) {
    for (int j = 0; j < 4; ++j) {
      k[j] = (w1 - w0) / (real)(j + 1);
      w0 *= v0;
      w1 *= v1;
    }
  } else {
    real g[5];
    side_gaussian_moments(c0, c1, g);
    real sigma_j = sigma;  // sigma^(j + 1)
    for (int j = 0; j < 4; ++j) {
      if (kind == SIDE_FACE) {
        k[j] = sigma_j * g[j];  // v = sigma u
      } else {
        // By parts: [v^(j+1)/(j+1) Phi(-v/sigma)] + sigma^(j+1)/(j+1) * g[j+1] / sqrt(2 pi).
        k[j] = (w1 * c1.above - w0 * c0.above + sigma_j * g[j + 1] / (real)SIDE_SQRT_2PI) / (real)(j + 1);
      }
      w0 *= v0;
      w1 *= v1;
      sigma_j *= sigma;
    }
  }
  m[0] += p * k[0] + q * k[1];
  m[1] += p * k[1] + q * k[2];
  m[2] += p * k[2] + q * k[3];
}

// Mean and variance along m of the model's points for side t and spread sigma, in a cell whose
// projection is the trapezoid of half-widths a, b (reach = a + b); mass 0 (no point can fall in
// the cell) reads as mean -reach, variance 0. The moments are taken about t, where a face's
// points lie, so that the variance keeps its precision however small sigma is.
inline void side_moments(int kind, real t, real sigma, real a, real b, real reach, real* mean, real* var) {
  // rho(s): reach + s on [-reach, -c], reach - c on [-c, c], reach - s on [c, reach].
  const real c = fabs(a - b);
  const real corner_s[4] = {-reach, -c, c, reach};
  const real p[3] = {reach + t, reach - c, reach - t}, q[3] = {1, 0, -1};
  SideCorner corner[4];
  // (No noise, no corners: SIDE_FAR stands in without calling exp or erfc.)
  for (int k = 0; k < 4; ++k)
    corner[k] = side_corner(kind == SIDE_UNIFORM ? (real)SIDE_FAR : (corner_s[k] - t) / sigma);
  real m[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const real hi = kind == SIDE_UNIFORM ? fmin(corner_s[k + 1], t) : corner_s[k + 1];
    if (hi > corner_s[k]) side_piece(kind, sigma, corner_s[k] - t, hi - t, p[k], q[k], corner[k], corner[k + 1], m);
  }
  if (!(m[0] > 0)) {
    *mean = -reach;
    *var = 0;
    return;
  }
  const real shift = m[1] / m[0];
  *mean = t + shift;
  *var = fmax((real)0, m[2] / m[0] - shift * shift);
}

// One step of false position with the Illinois rule on an increasing function: (x, f) replaces
// the end of the bracket [*lo, *hi] on its side of the root, and the other end's value is halved
// when the same end was replaced the step before (*side: -1 low, +1 high, 0 none yet), which keeps
// that end from staying put. Returns the next estimate, inside the bracket.
inline real side_illinois(real x, real f, real* lo, real* f_lo, real* hi, real* f_hi, int* side) {
  if (f < 0) {
    *lo = x;
    *f_lo = f;
    if (*side < 0) *f_hi *= (real)0.5;
    *side = -1;
  } else {
    *hi = x;
    *f_hi = f;
    if (*side > 0) *f_lo *= (real)0.5;
    *side = 1;
  }
  const real next = (*lo * *f_hi - *hi * *f_lo) / (*f_hi - *f_lo);
  return next > *lo && next < *hi ? next : (real)0.5 * (*lo + *hi);
}

// The side t in [lo, hi] whose model mean (which rises with t) is `target`, to within tol, and
// the model's variance there. The mean of points in the cell lies within reach of its centre, so
// the ends start from those bounds rather than from two evaluations; `guess` (inside the bracket)
// is tried first.
inline real side_solve(int kind, real target, real sigma, real lo, real hi, real guess, real tol, real a, real b,
                       real reach, real* var) {
  real f_lo = -reach - target, f_hi = reach - target, t = guess, mean = 0;
  int side = 0;
  for (int step = 0; step < SIDE_MAX_STEPS; ++step) {
    side_moments(kind, t, sigma, a, b, reach, &mean, var);
    const real f = mean - target;
    if (f == 0) break;
    const real next = side_illinois(t, f, &lo, &f_lo, &hi, &f_hi, &side);
    const bool settled = fabs(next - t) < tol || hi - lo < tol;
    t = next;
    if (settled) break;
  }
  side_moments(kind, t, sigma, a, b, reach, &mean, var);
  return t;
}

// Whether a spread sigma is too wide for the cell's points, as a signed value: positive where the
// model's variance at the t that keeps the mean (*t) exceeds the points' `spread`, or where that t
// lies more than sigma inside the cell's inner edge (past which a tail's shape no longer tells
// how far inside the face is), each in m^2.
inline real side_too_wide(int kind, real target, real spread, real sigma, real* t, real a, real b, real reach,
                          real tol) {
  const real pad = (kind == SIDE_FACE ? (real)5 : (real)4) * sigma;
  const real lo = -reach - pad, hi = kind == SIDE_FACE ? reach + pad : reach;
  real var = 0;
  *t = side_solve(kind, target, sigma, lo, hi, fmin(fmax(*t, lo + tol), hi - tol), tol, a, b, reach, &var);
  return fmax(var - spread, reach * (-reach - sigma - *t));
}

// side_offset before it is put on its grid.
inline real side_offset_solved(real target, real spread, real mx, real my, real resolution, bool face) {
  const real a = (real)0.5 * resolution * fabs(mx), b = fmax((real)0.5 * resolution * fabs(my), (real)1e-9);
  const real reach = a + b;
  const real tol = (real)1e-6 * resolution;
  real lo = 0, hi = reach, t_lo = 0, t_hi = 0, h_lo = 0, h_hi = 0;
  const int kind = face && isfinite(spread) ? SIDE_FACE : SIDE_COVER;
  if (kind == SIDE_FACE) {
    // The variance rises with sigma (the face placed anew to keep the mean) up to a uniform
    // cell's, while the face lies within about one sigma of the cell's inner edge: a face
    // farther inside leaves the cell a tail whose shape no longer tells how far (as for a cover,
    // below), and is reported at -reach - sigma.
    lo = (real)1e-4 * resolution;
    h_lo = side_too_wide(SIDE_FACE, target, spread, lo, &t_lo, a, b, reach, tol);
    if (!(h_lo < 0)) return fmax(t_lo, -reach - lo);
  } else {
    real uniform_var = 0;
    t_lo = side_solve(SIDE_UNIFORM, target, 0, -reach, reach, target, tol, a, b, reach, &uniform_var);
    // Points no wider than a uniform cover of their mean: no noise to undo.
    if (!(spread > uniform_var)) return t_lo;
    // Along the curve of covers t(sigma) that keep the mean, the variance rises with sigma while
    // t stays within about one sigma of the cell's inner edge; past that the tail's shape
    // flattens into an exponential, the variance falls again and the points no longer tell how
    // far inside the face is. So sigma is sought where t >= -reach - sigma, and a cell whose
    // points spread wider than that allows reports the face at -reach - sigma.
    h_lo = fmax(uniform_var - spread, reach * (-reach - t_lo));
  }
  t_hi = t_lo;
  h_hi = side_too_wide(kind, target, spread, hi, &t_hi, a, b, reach, tol);
  if (h_hi < 0) return fmax(t_hi, -reach - hi);
  // The widest sigma that is not too wide, by false position between the two ends.
  real sigma = (lo * h_hi - hi * h_lo) / (h_hi - h_lo), t = t_lo;
  int side = 0;
  for (int step = 0; step < SIDE_MAX_STEPS; ++step) {
    const real h = side_too_wide(kind, target, spread, sigma, &t, a, b, reach, tol);
    const real next = side_illinois(sigma, h, &lo, &h_lo, &hi, &h_hi, &side);
    const bool settled = fabs(next - sigma) < tol || hi - lo < tol;
    sigma = next;
    if (settled) break;
  }
  side_too_wide(kind, target, spread, sigma, &t, a, b, reach, tol);
  return fmax(t, -reach - sigma);
}

// The offset along the unit normal (mx, my), from the cell centre, at which a side cuts a cell of
// `resolution` m whose points have mean `target` and variance `spread` along it (spread NaN:
// unknown, the centroid alone); `face`: the points lie about a face (see the top of this file).
// Put on a grid of SIDE_GRID m: a device's exp and erfc may differ from the host's by an ulp, and
// the solve carries that into the offset's last bits; on the grid it shows only where an offset
// falls within such a difference of a grid boundary, so both backends give the same boxes.
inline real side_offset(real target, real spread, real mx, real my, real resolution, bool face) {
  const real scale = (real)1 / (real)SIDE_GRID;  // a power of two: both products are exact
  return rint(side_offset_solved(target, spread, mx, my, resolution, face) * scale) * (real)SIDE_GRID;
}

// The length axis of a box: the unit direction (ex, ey) of its rectangle's edge, or its normal
// where the rectangle is wider across that edge than along it (`across`), turned into the half
// plane x > 0 or onto (0, -1): the unit vector at the yaw that normalize_axis_yaw gives, by exact
// arithmetic (a quarter turn is a swap and a sign, a half turn a sign). The sides are placed along
// it and the host takes the one arc tangent of it, so no trigonometry runs on the device and both
// backends place the sides along the same vector.
inline void box_axis(real ex, real ey, int across, real* ax, real* ay) {
  real x = across ? -ey : ex, y = across ? ex : ey;
  if (x < 0 || (x == 0 && y > 0)) {
    x = -x;
    y = -y;
  }
  *ax = x;
  *ay = y;
}
