#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/convex_hull.hpp"
#include "geometry/side_model.hpp"

using namespace relief;

namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Brute force: the smallest rectangle aligned with any direction in a fine sweep, refined on
// every pair direction (the optimum has a side collinear with a hull edge).
double brute_force_area(const std::vector<Eigen::Vector2d>& points) {
  double best = 1e300;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = 0; j < points.size(); ++j) {
      const Eigen::Vector2d d = points[j] - points[i];
      if (d.norm() < 1e-12) continue;
      const Eigen::Vector2d e = d.normalized(), n(-e.y(), e.x());
      double lo_e = 1e300, hi_e = -1e300, lo_n = 1e300, hi_n = -1e300;
      for (const auto& p : points) {
        lo_e = std::min(lo_e, p.dot(e)), hi_e = std::max(hi_e, p.dot(e));
        lo_n = std::min(lo_n, p.dot(n)), hi_n = std::max(hi_n, p.dot(n));
      }
      best = std::min(best, (hi_e - lo_e) * (hi_n - lo_n));
    }
  return best;
}

}  // namespace

TEST(ConvexHull, ContainsEveryPointAndIsConvexCounterClockwise) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Eigen::Vector2d> points(3 + trial * 3);
    for (auto& p : points) p = {g(rng), g(rng)};
    const auto hull = convex_hull(points);
    ASSERT_GE(hull.size(), 3u);
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      EXPECT_GT(cross(a, b, hull[(i + 2) % hull.size()]), 0);  // strictly convex, CCW
      for (const auto& p : points) EXPECT_GE(cross(a, b, p), -1e-9);
    }
  }
}

TEST(ConvexHull, DegenerateInputs) {
  EXPECT_TRUE(convex_hull({}).empty());
  EXPECT_EQ(convex_hull({{1, 2}}).size(), 1u);
  EXPECT_EQ(convex_hull({{1, 2}, {1, 2}, {1, 2}}).size(), 1u);
  const auto line = convex_hull({{0, 0}, {1, 1}, {2, 2}, {3, 3}, {1.5, 1.5}});
  ASSERT_EQ(line.size(), 2u);
  EXPECT_EQ(line[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(line[1], Eigen::Vector2d(3, 3));
  // Collinear points on a square's sides are dropped.
  EXPECT_EQ(convex_hull({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}).size(), 4u);
}

TEST(MinAreaRectangle, MatchesBruteForceOnRandomSets) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Eigen::Vector2d> points(4 + trial % 30);
    const double sx = 0.2 + std::abs(u(rng)), sy = 0.2 + std::abs(u(rng));
    for (auto& p : points) p = {sx * u(rng), sy * u(rng)};
    const Rectangle r = min_area_rectangle(convex_hull(points));
    EXPECT_NEAR(r.length * r.width, brute_force_area(points), 1e-9) << trial;
    EXPECT_GE(r.length, r.width);
    EXPECT_GE(r.yaw, -std::numbers::pi / 2);
    EXPECT_LT(r.yaw, std::numbers::pi / 2);
  }
}

TEST(MinAreaRectangle, RecoversARotatedRectangleFarFromTheOrigin) {
  for (double yaw : {-1.5, -0.7, 0.0, 0.3, 1.2}) {
    const Eigen::Vector2d centre(1e6 + 0.25, -2e6 + 0.75);  // huge coordinates
    const Eigen::Vector2d e(std::cos(yaw), std::sin(yaw)), n(-e.y(), e.x());
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 4; ++j) points.push_back(centre + (i / 10.0 - 0.5) * 2.0 * e + (j / 4.0 - 0.5) * 0.8 * n);
    const Rectangle r = min_area_rectangle(convex_hull(points));
    EXPECT_NEAR(r.length, 2.0, 1e-6);
    EXPECT_NEAR(r.width, 0.8, 1e-6);
    EXPECT_NEAR((r.center - centre).norm(), 0.0, 1e-6);
    EXPECT_NEAR(r.yaw, yaw, 1e-6);
    EXPECT_NEAR((r.axis - Eigen::Vector2d(std::cos(r.yaw), std::sin(r.yaw))).norm(), 0.0, 1e-12);
  }
}

TEST(MinAreaRectangle, OnePointAndOneSegment) {
  const Rectangle point = min_area_rectangle({{3, 4}});
  EXPECT_EQ(point.length, 0);
  EXPECT_EQ(point.center, Eigen::Vector2d(3, 4));
  const Rectangle segment = min_area_rectangle(convex_hull({{0, 0}, {0, 2}}));
  EXPECT_NEAR(segment.length, 2, 1e-12);
  EXPECT_NEAR(segment.width, 0, 1e-12);
  EXPECT_NEAR(segment.yaw, -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(segment.center.y(), 1, 1e-12);
}

// The length axis of a box, turned into [-pi/2, pi/2) by exact arithmetic: the unit vector at the
// yaw that normalising the angle (edge's angle, a quarter turn more when the rectangle is wider
// across the edge) into that range gives.
TEST(BoxAxis, IsTheUnitVectorAtTheNormalisedYaw) {
  const double pi = std::numbers::pi;
  const auto normalised = [pi](double yaw) {
    yaw = std::fmod(yaw + pi / 2, pi);
    if (yaw < 0) yaw += pi;
    yaw -= pi / 2;
    return yaw >= pi / 2 ? yaw - pi : yaw;
  };
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-4, 4);
  for (int trial = 0; trial < 1000; ++trial) {
    const double a = angle(rng);
    for (const int across : {0, 1}) {
      Eigen::Vector2d axis;
      side::box_axis(std::cos(a), std::sin(a), across, &axis.x(), &axis.y());
      const double yaw = std::atan2(axis.y(), axis.x());
      EXPECT_GE(yaw, -pi / 2);
      EXPECT_LT(yaw, pi / 2);
      EXPECT_NEAR(yaw, normalised(a + across * pi / 2), 1e-12) << a << " " << across;
    }
  }
  // The ends of the range: straight up is straight down, and -0 stays there.
  Eigen::Vector2d up;
  side::box_axis(0, 1, 0, &up.x(), &up.y());
  EXPECT_EQ(std::atan2(up.y(), up.x()), -pi / 2);
  side::box_axis(1, 0, 1, &up.x(), &up.y());
  EXPECT_EQ(std::atan2(up.y(), up.x()), -pi / 2);
}

TEST(ConvexHull, ARowOfCellCentresCollinearOnlyUpToRoundingLeavesTheCorners) {
  // Cell centres of a 4.5 x 1.8 m block as the grid computes them, (origin + i + 0.5) * 0.1:
  // their rows are collinear only up to rounding, which made Graham's polar order intransitive
  // and left interior points in the hull (a 4.7 x 3.2 m rectangle at 22 degrees).
  for (const int origin : {0, -60, 12345}) {
    std::vector<Eigen::Vector2d> points;
    for (int iy = 0; iy < 18; ++iy)
      for (int ix = 0; ix < 45; ++ix) points.emplace_back((origin + ix + 0.5) * 0.1, (origin + iy + 0.5) * 0.1);
    const std::vector<Eigen::Vector2d> hull = convex_hull(points);
    ASSERT_EQ(hull.size(), 4u) << origin;
    EXPECT_EQ(hull[0], points.front()) << "starts at the lowest, then leftmost point";
    const Rectangle r = min_area_rectangle(hull);
    EXPECT_NEAR(r.length, 4.4, 1e-9) << origin;
    EXPECT_NEAR(r.width, 1.7, 1e-9) << origin;
    EXPECT_NEAR(std::abs(r.yaw), 0.0, 1e-9) << origin;
  }
}
