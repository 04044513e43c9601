// kernels/side_model.cl, the side placement both backends include: its closed-form moments
// against the integrals they stand for, and its solve against the model's own moments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geometry/side_model.hpp"

namespace {

using namespace relief::side;

constexpr double kResolution = 0.1;

struct Cell {
  double mx, my, a, b, reach;
  explicit Cell(double angle) : mx(std::cos(angle)), my(std::sin(angle)) {
    a = 0.5 * kResolution * std::abs(mx);
    b = std::max(0.5 * kResolution * std::abs(my), 1e-9);
    reach = a + b;
  }
};

// The model's density at s: the trapezoid times the noise weight of `kind` about t.
double density(const Cell& c, int kind, double t, double sigma, double s) {
  const double rho = std::max(0.0, std::min(c.a, s + c.b) - std::max(-c.a, s - c.b));
  if (kind == SIDE_UNIFORM) return s <= t ? rho : 0;
  if (kind == SIDE_FACE) return rho * std::exp(-0.5 * (s - t) * (s - t) / (sigma * sigma));
  return rho * 0.5 * std::erfc((s - t) / (sigma * std::sqrt(2.0)));
}

TEST(SideModel, ClosedFormMomentsAreTheIntegralsOfTheModel) {
  constexpr int kSteps = 200000;  // midpoint rule over the cell: errors far below the tolerances
  for (const double angle : {0.0, 0.5, M_PI / 4}) {
    const Cell c(angle);
    for (const int kind : {SIDE_UNIFORM, SIDE_COVER, SIDE_FACE})
      for (const double sigma : {0.002, 0.02, 0.05})
        for (const double f : {-1.3, -0.6, 0.0, 0.45, 0.9, 1.2}) {
          const double t = f * c.reach;
          double mass = 0, m1 = 0, m2 = 0;
          const double ds = 2 * c.reach / kSteps;
          for (int k = 0; k < kSteps; ++k) {
            const double s = -c.reach + (k + 0.5) * ds, w = density(c, kind, t, sigma, s) * ds;
            mass += w, m1 += w * s, m2 += w * s * s;
          }
          double mean = 0, var = 0;
          side_moments(kind, t, sigma, c.a, c.b, c.reach, &mean, &var);
          const std::string where = "angle " + std::to_string(angle) + ", kind " + std::to_string(kind) +
                                    ", sigma " + std::to_string(sigma) + ", t " + std::to_string(t);
          if (!(mass > 1e-12 * c.reach * c.reach)) continue;  // no point falls in the cell
          EXPECT_NEAR(mean, m1 / mass, 1e-7) << where;
          EXPECT_NEAR(var, m2 / mass - (m1 / mass) * (m1 / mass), 1e-9) << where;
        }
  }
}

// Points that the model itself made, a cover up to t or a face at t seen through noise of spread
// sigma, give back their side: the solve inverts the moments wherever they tell t (t no more
// than sigma inside the cell's inner edge). A cover up to the far corner is the exception: the
// corner's last tenth holds about 1 % of the cell, which no mean resolves from a full cell.
TEST(SideModel, TheSideIsRecoveredFromTheModelsOwnMoments) {
  for (const double angle : {0.0, 0.5, M_PI / 4}) {
    const Cell c(angle);
    for (const bool face : {false, true})
      for (const double sigma : {0.005, 0.01, 0.02, 0.03})
        for (double f = -0.9; f <= 0.8; f += 0.1) {
          const double t = f * c.reach;
          double mean = 0, var = 0;
          side_moments(face ? SIDE_FACE : SIDE_COVER, t, sigma, c.a, c.b, c.reach, &mean, &var);
          EXPECT_NEAR(side_offset(mean, var, c.mx, c.my, kResolution, face), t, 1e-5)
              << "angle " << angle << (face ? ", face" : ", cover") << ", sigma " << sigma << ", t " << t;
        }
  }
}

// Without noise a cover's mean alone places the side, as the sub-cell centroid rule did: a cell
// covered up to its centre along an axis has its points' mean a quarter cell inside.
TEST(SideModel, ACoverWithoutNoiseIsPlacedByItsMeanAlone) {
  const Cell c(0.0);
  double mean = 0, var = 0;
  side_moments(SIDE_UNIFORM, 0.0, 0.0, c.a, c.b, c.reach, &mean, &var);
  EXPECT_NEAR(mean, -0.25 * kResolution, 1e-9);  // b = 1e-9, not 0: a sliver of trapezoid
  EXPECT_NEAR(side_offset(mean, var, c.mx, c.my, kResolution, false), 0.0, 1e-6);
  EXPECT_NEAR(side_offset(mean, NAN, c.mx, c.my, kResolution, false), 0.0, 1e-6);
}

}  // namespace
