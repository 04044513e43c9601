#include <algorithm>
#include <numbers>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "geometry/convex_hull.hpp"
#include "pipeline/stages.hpp"

namespace relief {

namespace {

// Where a straight side with outward normal m cuts a cell, from the mean and the variance of the
// cell's points along m. The cell's projection on m is a trapezoid, the sum of two uniforms of
// half-widths a, b: the density rho(s) of a uniformly covered cell, s from the cell centre. The
// surface covers {s <= t}, and each point is seen displaced along m by range noise of some
// spread sigma (unknown: it depends on the beam's angle to m), so the points fall with density
//   rho(s) * P(s is covered) = rho(s) * Phi((t - s) / sigma)      (1[s <= t] for sigma = 0),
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
// inner side (docs/evaluation.md, "Box faces seen from the front"). Such a cell is read as a face
// (`face`): its points fall with density
//   rho(s) * exp(-(s - t)^2 / (2 sigma^2)),
// truncated to the cell, and (t, sigma) are solved from the same two moments.
struct SideModel {
  double a, b, reach;
  bool face = false;  // the points lie about a face at t, not on a cover up to t
  // Mean and variance along m of the model's points for cover (or face) t and spread sigma; mass
  // 0 (no point can fall in the cell) reads as mean -reach, variance 0.
  void moments(double t, double sigma, double& mean, double& var) const {
    constexpr int kSamples = 16;  // midpoint rule on each piece: sub-mm at these cell sizes
    double mass = 0, m1 = 0, m2 = 0;
    const auto piece = [&](double lo, double hi, bool noisy) {
      if (hi <= lo) return;
      // A face's Gaussian at the samples by recurrence, three exponentials a piece: at
      // u_k = (s_k - t) / sigma, steps d apart, exp(-u_{k+1}^2 / 2) = exp(-u_k^2 / 2) * step_k
      // with step_k = exp(-u_0 d - d^2 / 2) * exp(-d^2)^k.
      const double d = face ? (hi - lo) / kSamples / sigma : 0;
      const double u0 = face ? (lo + 0.5 * (hi - lo) / kSamples - t) / sigma : 0;
      double gauss = face ? std::exp(-0.5 * u0 * u0) : 0, step = face ? std::exp(-u0 * d - 0.5 * d * d) : 0;
      const double step_ratio = face ? std::exp(-d * d) : 0;
      for (int k = 0; k < kSamples; ++k) {
        const double s = lo + (k + 0.5) * (hi - lo) / kSamples;
        double density = std::max(0.0, std::min(a, s + b) - std::max(-a, s - b));
        if (face) {
          density *= gauss;
          gauss *= step;
          step *= step_ratio;
        } else if (noisy) {
          density *= 0.5 * std::erfc((s - t) / (sigma * std::numbers::sqrt2));
        }
        density *= (hi - lo);
        mass += density;
        m1 += density * s;
        m2 += density * (s * s);
      }
    };
    if (face) {
      // The face's points within 5 sigma of it (exp(-12.5) < 4e-6 beyond).
      piece(std::max(-reach, t - 5 * sigma), std::min(reach, t + 5 * sigma), true);
    } else if (sigma > 0) {
      // Fully covered below t - 4 sigma (Phi > 1 - 4e-5), the noisy transition within 4 sigma of t.
      piece(-reach, std::min(reach, t - 4 * sigma), false);
      piece(std::max(-reach, t - 4 * sigma), std::min(reach, t + 4 * sigma), true);
    } else {
      piece(-reach, std::min(reach, t), false);
    }
    if (!(mass > 0)) {
      mean = -reach;
      var = 0;
      return;
    }
    mean = m1 / mass;
    var = std::max(0.0, m2 / mass - mean * mean);
  }
  // The face t whose model mean is `target`, for spread sigma > 0 (bisection: the mean rises
  // with t), and the model's variance there.
  double face_at(double target, double sigma, int iterations, double& var) const {
    double lo = -reach - 5 * sigma, hi = reach + 5 * sigma, mean = 0;
    for (int it = 0; it < iterations; ++it) {
      const double mid = 0.5 * (lo + hi);
      moments(mid, sigma, mean, var);
      (mean < target ? lo : hi) = mid;
    }
    const double t = 0.5 * (lo + hi);
    moments(t, sigma, mean, var);
    return t;
  }
  // The cover t whose model mean is `target`, for spread sigma (bisection: the mean rises with t).
  double cover(double target, double sigma, int iterations, double* var = nullptr) const {
    double mean, v;
    moments(reach, sigma, mean, v);
    double t = reach;
    if (target < mean) {
      double lo = -reach - 4 * sigma, hi = reach;
      for (int it = 0; it < iterations; ++it) {
        const double mid = 0.5 * (lo + hi);
        moments(mid, sigma, mean, v);
        (mean < target ? lo : hi) = mid;
      }
      t = 0.5 * (lo + hi);
    }
    if (var) moments(t, sigma, mean, *var);
    return t;
  }
};

// `target` and `spread` are the mean and the variance of the cell's points along m, from the
// cell centre (spread NaN: unknown, the centroid alone); `face`: the cell holds a face's points
// (SideModel). Returns t.
double side_offset(double target, double spread, const Eigen::Vector2d& m, double resolution, bool face = false) {
  SideModel model;
  model.a = 0.5 * resolution * std::abs(m.x());
  model.b = std::max(0.5 * resolution * std::abs(m.y()), 1e-9);
  model.reach = model.a + model.b;
  constexpr int kIterations = 16;  // 2^-16 of a cell
  constexpr int kInner = 12, kOuter = 10;
  if (face && std::isfinite(spread)) {
    // The variance rises with sigma (the face placed anew to keep the mean) up to a uniform
    // cell's, while the face lies within about one sigma of the cell's inner edge: a face
    // farther inside leaves the cell a tail whose shape no longer tells how far (as for a cover,
    // below), and is reported at -reach - sigma.
    model.face = true;
    double lo = 1e-4 * resolution, hi = model.reach, var = 0;
    for (int it = 0; it < kOuter; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double t = model.face_at(target, mid, kInner, var);
      (t >= -model.reach - mid && var < spread ? lo : hi) = mid;
    }
    const double sigma = 0.5 * (lo + hi);
    return std::max(model.face_at(target, sigma, kIterations, var), -model.reach - sigma);
  }
  double uniform_var = 0;
  const double t0 = model.cover(target, 0, kIterations, &uniform_var);
  // Points no wider than a uniform cover of their mean: no noise to undo.
  if (!(spread > uniform_var)) return t0;
  // Along the curve of covers t(sigma) that keep the mean, the variance rises with sigma while t
  // stays within about one sigma of the cell's inner edge; past that the tail's shape flattens
  // into an exponential, the variance falls again and the points no longer tell how far inside the
  // face is. So sigma is sought where t >= -reach - sigma, and a cell whose points spread wider
  // than that allows reports the face at -reach - sigma.
  double lo = 0, hi = model.reach;
  for (int it = 0; it < kOuter; ++it) {
    const double mid = 0.5 * (lo + hi);
    double var = 0;
    const double t = model.cover(target, mid, kInner, &var);
    (t >= -model.reach - mid && var < spread ? lo : hi) = mid;
  }
  const double sigma = 0.5 * (lo + hi);
  return std::max(model.cover(target, sigma, kIterations), -model.reach - sigma);
}

// The variance along the unit m of cell i's points about `mean` (their mean along m, from the
// cell centre), from the fused second moments; NaN without the moment layers.
double spread_along(const FrameLayers& frame, int i, const Eigen::Vector2d& m, double mean) {
  if (frame.moment_xx.size() != frame.offset_x.size()) return std::numeric_limits<double>::quiet_NaN();
  return (m.x() * m.x()) * frame.moment_xx[i] + 2 * (m.x() * m.y()) * frame.moment_xy[i] +
         (m.y() * m.y()) * frame.moment_yy[i] - mean * mean;
}

}  // namespace

Eigen::Vector2d FrameLayers::surface_end(int index, const Eigen::Vector2d& u) const {
  const double half = 0.5 * grid.resolution;
  const Eigen::Vector2d centre = grid.center(index);
  const double o = Eigen::Vector2d(offset_x[index], offset_y[index]).dot(u);
  if (!std::isfinite(o)) return centre + half * u;
  // The cover and the noise spread from the points' mean and variance along u, as for a box side:
  // a rim's last ground cell may hold only the noise tail spilled past the rim.
  // Without the moments, the covered part's closed form (a uniform cover reaches twice its
  // centroid's offset past the far side).
  const double spread = spread_along(*this, index, u, o);
  if (!std::isfinite(spread)) return centre + std::clamp(2.0 * o + half, -half, half) * u;
  return centre + side_offset(o, spread, u, grid.resolution) * u;
}

PositiveObstacle fit_box(const FrameLayers& frame, const std::vector<std::int32_t>& label, std::int32_t root,
                         const std::vector<int>& members, std::optional<double> yaw) {
  const Grid& grid = frame.grid;
  const int n = grid.size;
  const double res = grid.resolution;
  const auto in = [&](int jx, int jy) { return grid.contains(jx, jy) && label[grid.index(jx, jy)] == root; };
  // Pass 1: the orientation, from the hull of the surface centroids of the cells (monotone
  // chain and rotating calipers, eqs. 6-8).
  std::vector<Eigen::Vector2d> centroids;
  double top = -1e300, ground_sum = 0;
  for (int i : members) {
    const Eigen::Vector2d o(frame.offset_x[i], frame.offset_y[i]);
    centroids.push_back(grid.center(i) + (o.allFinite() ? o : Eigen::Vector2d::Zero()));
    top = std::max(top, double(frame.height[i]) - frame.ground[i]);
    ground_sum += frame.ground[i];
  }
  Rectangle first;
  if (yaw) first.yaw = *yaw;
  else first = min_area_rectangle(convex_hull(centroids));
  // Pass 2: each side of that rectangle placed where the cells it cuts say their surface ends
  // (sub-cell), the median over the open cells along the side.
  const Eigen::Vector2d e(std::cos(first.yaw), std::sin(first.yaw)), nrm(-e.y(), e.x());
  const Eigen::Vector2d sides[4] = {e, -e, nrm, -nrm};
  const Eigen::Vector2d sensor = frame.sensor().head<2>();
  double position[4];
  for (int side = 0; side < 4; ++side) {
    const Eigen::Vector2d& m = sides[side];
    const double band = res * (std::abs(m.x()) + std::abs(m.y()));
    double outermost = -1e300;
    for (int i : members) outermost = std::max(outermost, grid.center(i).dot(m));
    std::vector<double> estimates;
    for (std::size_t c = 0; c < members.size(); ++c) {
      const int i = members[c];
      const Eigen::Vector2d centre = grid.center(i);
      if (centre.dot(m) < outermost - band) continue;
      const int ix = i % n, iy = i / n;
      const bool open = (m.x() > 0.3 && !in(ix + 1, iy)) || (m.x() < -0.3 && !in(ix - 1, iy)) ||
                        (m.y() > 0.3 && !in(ix, iy + 1)) || (m.y() < -0.3 && !in(ix, iy - 1));
      if (!open) continue;
      const double target = (centroids[c] - centre).dot(m);
      // A side facing the sensor whose cell stands within the top band of the obstacle's top
      // holds a vertical face's top (SideModel); a flank rising from the ground (a rock's) stands
      // lower at its outer cells.
      const double below_top = top - (double(frame.height[i]) - frame.ground[i]);
      const bool face = (sensor - centre).dot(m) > 0 && below_top <= frame.face_band;
      estimates.push_back(centre.dot(m) + side_offset(target, spread_along(frame, i, m, target), m, res, face));
    }
    if (estimates.empty()) {
      position[side] = outermost + 0.5 * band;
      continue;
    }
    std::nth_element(estimates.begin(), estimates.begin() + estimates.size() / 2, estimates.end());
    position[side] = estimates[estimates.size() / 2];
  }
  // position[] are offsets along e, -e, n, -n from the world origin.
  const double along_hi = position[0], along_lo = -position[1], across_hi = position[2], across_lo = -position[3];
  Rectangle rect;
  rect.center = e * 0.5 * (along_hi + along_lo) + nrm * 0.5 * (across_hi + across_lo);
  rect.corners = {e * along_lo + nrm * across_lo, e * along_hi + nrm * across_lo, e * along_hi + nrm * across_hi,
                  e * along_lo + nrm * across_hi};
  rect.length = std::max(0.0, along_hi - along_lo);
  rect.width = std::max(0.0, across_hi - across_lo);
  rect.yaw = first.yaw;
  if (rect.width > rect.length) {
    std::swap(rect.length, rect.width);
    rect.yaw = normalize_axis_yaw(rect.yaw + std::numbers::pi / 2);
    std::rotate(rect.corners.begin(), rect.corners.begin() + 1, rect.corners.end());
  }
  PositiveObstacle box;
  box.length = rect.length;
  box.width = rect.width;
  box.yaw = rect.yaw;
  box.footprint = rect.corners;
  box.height = top;  // the highest point over the local ground (paper: bounding box generation)
  box.ground_height = ground_sum / double(members.size());
  box.center = {rect.center.x(), rect.center.y(), box.ground_height + 0.5 * top};
  box.cells = int(members.size());
  return box;
}

std::vector<PositiveObstacle> fit_positive_obstacles(const FrameLayers& frame,
                                                     const std::vector<std::int32_t>& label,
                                                     const std::vector<std::int32_t>& roots) {
  const int n = frame.grid.size;
  std::unordered_map<std::int32_t, std::size_t> slot;
  for (std::size_t k = 0; k < roots.size(); ++k) slot[roots[k]] = k;
  std::vector<std::vector<int>> members(roots.size());
  for (int i = 0; i < n * n; ++i)
    if (label[i] >= 0) members[slot[label[i]]].push_back(i);

  std::vector<PositiveObstacle> out(roots.size());
#pragma omp parallel for schedule(dynamic)
  for (std::size_t k = 0; k < roots.size(); ++k) out[k] = fit_box(frame, label, roots[k], members[k]);
  return out;
}

}  // namespace relief
