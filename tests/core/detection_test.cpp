// Each detection stage on hand-built maps whose answer is known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "cluster/clustering.hpp"
#include "ground/ground_segmentation.hpp"
#include "pipeline/stages.hpp"

using namespace relief;

namespace {

// A 12 m map at 0.1 m, robot at the origin, flat ground at z = 0 everywhere known.
FrameLayers flat_frame() {
  FrameLayers f;
  f.grid = {120, 0.1, {-60, -60}};
  const std::size_t cells = 120 * 120;
  f.height.assign(cells, 0.f);
  f.free_height.assign(cells, NAN);
  f.offset_x.assign(cells, 0.f);
  f.offset_y.assign(cells, 0.f);
  f.ground.assign(cells, 0.f);
  f.cls.assign(cells, CellClass::ground);
  f.base_height = 0;
  f.sensor_height = 0.8;
  return f;
}

template <typename F>
void for_cells(const FrameLayers& f, F fn) {
  for (int iy = 0; iy < f.grid.size; ++iy)
    for (int ix = 0; ix < f.grid.size; ++ix) fn(f.grid.index(ix, iy), f.grid.center(ix, iy));
}

// A hole x in [x0, x1), |y| < half_width: unknown, proven by rays `proof` m below the ground;
// its far part (x >= floor_from) was seen, `depth` below.
void cut_hole(FrameLayers& f, double x0, double x1, double half_width, double depth, double floor_from) {
  for_cells(f, [&](int i, const Eigen::Vector2d& c) {
    if (c.x() < x0 || c.x() >= x1 || std::abs(c.y()) >= half_width) return;
    if (c.x() >= floor_from) {
      f.height[i] = float(-depth);
      f.cls[i] = CellClass::below;
    } else {
      f.height[i] = NAN;
      f.cls[i] = CellClass::unknown;
      // The ray grazing the near edge, at the cell's sensor-side boundary as the mapper records it.
      const double side = c.x() - 0.05;
      f.free_height[i] = float(-0.8 * std::max(0.0, side - x0) / side);
    }
  });
}

}  // namespace

// A 10 m map at 0.1 m around the origin for the ground segmentation: heights from a function of
// the cell centre (NaN: never seen), then the ground and the classes.
struct GroundMap {
  Grid grid{100, 0.1, {-50, -50}};
  std::vector<float> height = std::vector<float>(100 * 100), ground = std::vector<float>(100 * 100);
  std::vector<float> variance = std::vector<float>(100 * 100, 1e-4f);  // σ 1 cm
  std::vector<CellClass> cls = std::vector<CellClass>(100 * 100);
  template <typename F>
  explicit GroundMap(F height_at) {
    for (int iy = 0; iy < 100; ++iy)
      for (int ix = 0; ix < 100; ++ix) height[grid.index(ix, iy)] = float(height_at(grid.center(ix, iy)));
  }
  void segment(const GroundPrior& prior) {
    segment_ground(GroundConfig{}, grid, height.data(), variance.data(), 3.0, prior, ground.data(), cls.data());
  }
  int at(double x, double y) const {
    const Eigen::Vector2i c = grid.cell_of({x, y});
    return grid.index(c.x(), c.y());
  }
};

TEST(GroundSegmentation, RecoversAKnownSlopedPlaneAndClassifiesABox) {
  const double grade = 0.12;  // rising along +x
  GroundMap map([&](const Eigen::Vector2d& c) {
    const bool blind = c.norm() < 2.0;  // the lidar's blind zone
    const bool box = c.x() > 2.5 && c.x() < 3.2 && std::abs(c.y()) < 0.4;
    return blind ? NAN : grade * c.x() + (box ? 0.5 : 0.0);
  });
  // The robot stands on the slope, tilted with it.
  map.segment({{0, 0}, 0.0, Eigen::Vector3d(-grade, 0, 1).normalized()});
  double worst = 0;
  for (int iy = 0; iy < 100; ++iy)
    for (int ix = 0; ix < 100; ++ix) {
      const Eigen::Vector2d c = map.grid.center(ix, iy);
      worst = std::max(worst, std::abs(map.ground[map.grid.index(ix, iy)] - grade * c.x()));
    }
  EXPECT_LT(worst, 0.02);
  EXPECT_EQ(map.cls[map.at(2.85, 0.05)], CellClass::above);
  EXPECT_EQ(map.cls[map.at(4.05, 1.05)], CellClass::ground);
  EXPECT_EQ(map.cls[map.at(0.05, 0.05)], CellClass::unknown);
}

// Far away each lidar ring is one frame's, moved by that frame's pose error: rings 0.3 m apart
// stand up to 0.17 m apart in height (each within 2σ), each cell with the σ of 4.5 cm that eq. 4
// gives it there. That is noise: the ground runs through the rings, and none stands above or
// below it. The same heights with σ 1 cm are steps, and a box whose top many frames have fused
// stays above.
TEST(GroundSegmentation, RingsMovedByPoseNoiseAreGroundWithinTheirVariance) {
  const double ring_offset[] = {-0.09, 0.03, 0.08, 0.05, -0.08, 0.01, -0.04, 0.07, -0.06};
  const auto ring_of = [](const Eigen::Vector2d& c) { return int(std::floor((c.norm() - 2.5) / 0.3)); };
  const auto box = [](const Eigen::Vector2d& c) { return c.x() > 3.5 && c.x() < 4.2 && std::abs(c.y()) < 0.4; };
  GroundMap map([&](const Eigen::Vector2d& c) {
    if (c.norm() < 2.0) return double(NAN);
    if (box(c)) return 0.25;
    const int ring = ring_of(c);
    return ring < 0 ? 0.0 : ring_offset[ring % 9];
  });
  const std::vector<float> steady = map.variance;
  for (int i = 0; i < 100 * 100; ++i)
    if (ring_of(map.grid.center(i)) >= 0 && !box(map.grid.center(i)))
      map.variance[std::size_t(i)] = 0.045f * 0.045f;
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  int above = 0, below = 0;
  double worst = 0;
  for (int i = 0; i < 100 * 100; ++i) {
    const Eigen::Vector2d c = map.grid.center(i);
    if (box(c) || c.norm() < 2.0 || c.norm() > 4.5) continue;
    above += map.cls[std::size_t(i)] == CellClass::above;
    below += map.cls[std::size_t(i)] == CellClass::below;
    worst = std::max(worst, std::abs(double(map.ground[std::size_t(i)])));
  }
  EXPECT_EQ(above, 0);
  EXPECT_EQ(below, 0);
  EXPECT_LT(worst, 0.06);
  EXPECT_EQ(map.cls[map.at(3.85, 0.05)], CellClass::above);
  map.variance = steady;
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  int steps = 0;
  for (int i = 0; i < 100 * 100; ++i) {
    const Eigen::Vector2d c = map.grid.center(i);
    const CellClass cls = map.cls[std::size_t(i)];
    steps += !box(c) && c.norm() <= 4.5 && (cls == CellClass::above || cls == CellClass::below);
  }
  EXPECT_GT(steps, 100);
}

TEST(GroundSegmentation, DoesNotFollowTheGroundDownADropOff) {
  GroundMap map([](const Eigen::Vector2d& c) { return c.x() < 2.0 ? 0.0 : (c.x() < 3.5 ? NAN : -0.6); });
  map.segment({{-4, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  EXPECT_EQ(map.cls[map.at(4.05, 0.05)], CellClass::below);
}

TEST(GroundSegmentation, ALowBoxThatCoversMostOfATileIsAboveTheGroundAroundIt) {
  // A box 0.12 m tall (1.2 times above_threshold) on 64 of the 100 cells of the tile x in [3, 4),
  // y in [0, 1): within the seed band, and the tile's median. The ground is where the tiles
  // nearer the robot say it continues.
  GroundMap map([](const Eigen::Vector2d& c) {
    const bool box = c.x() > 3.0 && c.x() < 3.8 && c.y() > 0.1 && c.y() < 0.9;
    return c.norm() < 2.0 ? NAN : (box ? 0.12 : 0.0);
  });
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  EXPECT_NEAR(map.ground[map.at(3.45, 0.45)], 0.0, 0.005);
  EXPECT_EQ(map.cls[map.at(3.45, 0.45)], CellClass::above);
  EXPECT_EQ(map.cls[map.at(3.95, 0.95)], CellClass::ground);
}

// A parked car hides the road but for a strip of it between the car and a kerb, behind which the
// pavement lies at the kerb's height. In the tile that holds the strip, most known cells are
// pavement, but the ground goes on at the road's level, which the strip shows: the strip is
// ground (not a hole under the kerb's level), the kerb stands above it, and one tile farther,

// small-low seed 13: a box 0.12 m tall whose face towards the robot fills a row of cells with
// heights between the road's and its top (a cell's top band holds the face's upper returns), and
// whose far half lies in its own shadow. The face cells lie within th_seeds of the road, and as
// seeds they tilted the tile's plane up towards the box until the box stood under the threshold.
// They stand on a step (higher than the road cell in front by more than the grade and the noise
// allow), so they are no candidates, and the ground under the box stays the road's.
TEST(GroundSegmentation, AThresholdBoxsFaceCellsDoNotTiltItsTilesGround) {
  const auto face = [](int row) { return 0.06 + 0.01 * (row % 3); };  // 0.06-0.08 m
  GroundMap map([&](const Eigen::Vector2d& c) {
    if (c.norm() < 2.0) return double(NAN);  // the blind zone
    if (c.y() > 0 && c.y() < 1) {
      if (c.x() > 3.8) return double(NAN);                         // the box's shadow
      if (c.x() > 3.6) return 0.12;                                // its top
      if (c.x() > 3.5) return face(int(std::floor(10 * c.y())));  // its face
    }
    return 0.0;
  });
  for (auto& v : map.variance) v = 2.5e-5f;  // σ 5 mm: many returns fused
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  for (const double x : {3.65, 3.75})
    for (const double y : {0.15, 0.45, 0.85}) {
      EXPECT_NEAR(map.ground[map.at(x, y)], 0.0, 0.005) << x << ", " << y;
      EXPECT_EQ(map.cls[map.at(x, y)], CellClass::above) << x << ", " << y;
    }
  EXPECT_EQ(map.cls[map.at(3.45, 0.45)], CellClass::ground);
}
// where only pavement is seen, the ground steps up onto it.
TEST(GroundSegmentation, TheRoadBesideAKerbIsGroundWhereACarHidesTheRest) {
  GroundMap map([](const Eigen::Vector2d& c) {
    const bool car = c.x() > 1.5 && c.x() < 4.5 && c.y() > 1.2 && c.y() < 3.1;
    return car ? 1.5 : (c.y() > 3.3 ? 0.14 : 0.0);
  });
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  EXPECT_EQ(map.cls[map.at(2.55, 3.15)], CellClass::ground) << "the road between the car and the kerb";
  EXPECT_EQ(map.cls[map.at(2.55, 3.45)], CellClass::above) << "the kerb";
  EXPECT_EQ(map.cls[map.at(2.55, 4.55)], CellClass::ground) << "the pavement a tile on";
}

// The same from a car whose roof hides the road near it: the tile x in [3, 4), y in [3, 4) shows
// only four cells of the strip (fewer than min_support) beside twenty of the kerb's top, and
// nothing behind the kerb. The tile's median is the kerb, but most of what it shows stands above
// the road it does show: the strip is ground, and the kerb above it.
TEST(GroundSegmentation, AFewCellsOfTheRoadBesideAKerbKeepTheRoadLevel) {
  GroundMap map([](const Eigen::Vector2d& c) {
    if (c.x() > 1.5 && c.x() < 4.5 && c.y() > 1.2 && c.y() < 3.0) return 1.5;  // the car
    if (c.y() >= 3.0 && c.y() < 3.1) return c.x() < 3.4 ? 0.0 : NAN;           // the strip
    if (c.y() >= 3.1 && c.y() < 3.3) return 0.13;                             // the kerb
    return c.y() > 3.3 ? NAN : 0.0;
  });
  map.segment({{0, 0}, 0.0, Eigen::Vector3d::UnitZ()});
  for (double x : {3.05, 3.15, 3.25, 3.35}) {
    EXPECT_EQ(map.cls[map.at(x, 3.05)], CellClass::ground) << "the road at x = " << x;
    EXPECT_NEAR(map.ground[map.at(x, 3.05)], 0.0, 0.02) << "x = " << x;
  }
  EXPECT_EQ(map.cls[map.at(3.55, 3.15)], CellClass::above) << "the kerb";
}

// The tiles' residuals are sorted by buckets and an insertion pass; what the lowest point
// representative reads must be std::sort's order: crowded values, repeats, one outlier that
// leaves the rest in one bucket, spans so small that the scale overflows, and every size a tile has.
TEST(GroundSegmentation, TheResidualSortGivesStdSortsOrder) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> scratch;
  const auto check = [&](std::vector<double> values, const char* what) {
    std::vector<double> expected = values;
    std::sort(expected.begin(), expected.end());
    sort_residuals(values, scratch);
    ASSERT_EQ(values.size(), expected.size()) << what;
    for (std::size_t i = 0; i < values.size(); ++i) ASSERT_EQ(values[i], expected[i]) << what << ", index " << i;
  };
  for (std::size_t m : {0, 1, 2, 3, 17, 100, 400}) {
    std::vector<double> gaussian(m), repeats(m), outlier(m);
    for (std::size_t i = 0; i < m; ++i) {
      gaussian[i] = noise(rng);
      repeats[i] = std::round(noise(rng) * 200) / 200;  // a handful of distinct values
      outlier[i] = noise(rng) * 1e-3;
    }
    if (m > 0) outlier[m / 2] = 1e3;
    check(gaussian, "gaussian");
    check(repeats, "repeats");
    check(outlier, "one outlier");
  }
  check({1e-310, 0.0, 3e-310, 2e-310, 0.0}, "subnormal span");
  check({0.5, 0.5, 0.5}, "all equal");
  check({3, 2, 1, 0, -1, -2, -3}, "reversed");
}

TEST(PositiveObstacles, ARotatedBoxIsRecoveredWithSubCellAccuracy) {
  FrameLayers f = flat_frame();
  const double yaw = 0.4, length = 1.23, width = 0.57, top = 0.45;
  const Eigen::Vector2d centre(3.02, -0.71), e(std::cos(yaw), std::sin(yaw)), n(-e.y(), e.x());
  // Cells whose area the box covers, with the centroid of the covered part as the hits' mean
  // (sampled on a fine lattice), the way the mapper leaves them.
  std::vector<std::uint8_t> member(f.height.size(), 0);
  for_cells(f, [&](int i, const Eigen::Vector2d& c) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int inside = 0;
    for (int a = 0; a < 20; ++a)
      for (int b = 0; b < 20; ++b) {
        const Eigen::Vector2d p = c + Eigen::Vector2d((a + 0.5) / 20 - 0.5, (b + 0.5) / 20 - 0.5) * 0.1;
        if (std::abs((p - centre).dot(e)) <= length / 2 && std::abs((p - centre).dot(n)) <= width / 2) {
          sum += p - c;
          ++inside;
        }
      }
    if (!inside) return;
    f.height[i] = float(top);
    f.cls[i] = CellClass::above;
    f.offset_x[i] = float(sum.x() / inside);
    f.offset_y[i] = float(sum.y() / inside);
    member[i] = 1;
  });
  std::vector<std::int32_t> label;
  const auto roots = cluster_cells(f.grid, member, 0.15, 3, label);
  ASSERT_EQ(roots.size(), 1u);
  const auto boxes = fit_positive_obstacles(f, label, roots);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].length, length, 0.04);
  EXPECT_NEAR(boxes[0].width, width, 0.04);
  EXPECT_NEAR(boxes[0].height, top, 1e-6);
  EXPECT_NEAR(boxes[0].yaw, yaw, 0.05);
  EXPECT_NEAR((boxes[0].center.head<2>() - centre).norm(), 0.0, 0.03);
  EXPECT_NEAR(boxes[0].center.z(), top / 2, 1e-6);
}

// Points binned into a frame's cells with their offsets' first and second moments, as the map
// keeps them; `write` sets a cell's offsets and moments where at least `min_points` fell, and
// returns those cells.
struct CellMoments {
  std::vector<double> w, sx, sy, sxx, sxy, syy;
  explicit CellMoments(std::size_t cells) : w(cells), sx(cells), sy(cells), sxx(cells), sxy(cells), syy(cells) {}
  void add(const FrameLayers& f, const Eigen::Vector2d& p) {
    const Eigen::Vector2i cell = f.grid.cell_of(p);
    if (!f.grid.contains(cell.x(), cell.y())) return;
    const int i = f.grid.index(cell.x(), cell.y());
    const Eigen::Vector2d d = p - f.grid.center(i);
    w[i] += 1;
    sx[i] += d.x();
    sy[i] += d.y();
    sxx[i] += d.x() * d.x();
    sxy[i] += d.x() * d.y();
    syy[i] += d.y() * d.y();
  }
  std::vector<int> write(FrameLayers& f, double min_points) const {
    f.moment_xx.assign(w.size(), NAN);
    f.moment_xy.assign(w.size(), NAN);
    f.moment_yy.assign(w.size(), NAN);
    std::vector<int> written;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (w[i] < min_points) continue;
      f.offset_x[i] = float(sx[i] / w[i]);
      f.offset_y[i] = float(sy[i] / w[i]);
      f.moment_xx[i] = float(sxx[i] / w[i]);
      f.moment_xy[i] = float(sxy[i] / w[i]);
      f.moment_yy[i] = float(syy[i] / w[i]);
      written.push_back(int(i));
    }
    return written;
  }
  // write(), each written cell made an obstacle cell `top` high; returns them as members.
  std::vector<std::uint8_t> write_obstacle(FrameLayers& f, double min_points, double top) const {
    std::vector<std::uint8_t> member(f.height.size(), 0);
    for (const int i : write(f, min_points)) {
      f.height[i] = float(top);
      f.cls[i] = CellClass::above;
      member[i] = 1;
    }
    return member;
  }
};

// The box top seen with range noise, as a lidar at the origin sees it (issue 12): every point is
// displaced along its beam by N(0, sigma). Points near a side spill past it, and the cells just
// outside hold only that spill; the map keeps their mean and second moments, and the sides must
// come out where the box is, not a noise tail further out. Without the moments (the centroid
// alone) the faces towards and away from the sensor land out by up to 1.25 sigma each.
TEST(PositiveObstacles, FacesSeenWithRangeNoiseArePlacedWhereTheBoxIs) {
  for (const double sigma : {0.02, 0.03}) {
    FrameLayers f = flat_frame();
    const std::size_t cells = f.height.size();
    const double yaw = 0.4, length = 1.23, width = 0.57, top = 0.45;
    const Eigen::Vector2d centre(3.02, -0.71), e(std::cos(yaw), std::sin(yaw)), n(-e.y(), e.x());
    CellMoments moments(cells);
    std::mt19937 rng(12);
    std::normal_distribution<double> noise(0.0, sigma);
    constexpr int kLattice = 400;  // points per metre along each axis of the box
    for (int a = 0; a < int(length * kLattice); ++a)
      for (int b = 0; b < int(width * kLattice); ++b) {
        const Eigen::Vector2d truth = centre + e * ((a + 0.5) / kLattice - length / 2) + n * ((b + 0.5) / kLattice - width / 2);
        moments.add(f, truth + truth.normalized() * noise(rng));
      }
    // A cell the map would know from a handful of returns at least.
    const std::vector<std::uint8_t> member = moments.write_obstacle(f, 20, top);
    std::vector<std::int32_t> label;
    const auto roots = cluster_cells(f.grid, member, 0.15, 3, label);
    ASSERT_EQ(roots.size(), 1u);
    const auto boxes = fit_positive_obstacles(f, label, roots);
    ASSERT_EQ(boxes.size(), 1u);
    EXPECT_NEAR(boxes[0].length, length, 0.01) << "sigma " << sigma;
    EXPECT_NEAR(boxes[0].width, width, 0.01) << "sigma " << sigma;
    EXPECT_NEAR((boxes[0].center.head<2>() - centre).norm(), 0.0, 0.01) << "sigma " << sigma;
    // The same cells read by their centroids alone: the spill lengthens the box along the beams
    // (measured: 2.1 and 4.0 cm, against at most 0.7 cm from the moments).
    FrameLayers centroids_only = f;
    centroids_only.moment_xx.clear();
    centroids_only.moment_xy.clear();
    centroids_only.moment_yy.clear();
    const auto biased = fit_positive_obstacles(centroids_only, label, roots);
    ASSERT_EQ(biased.size(), 1u);
    EXPECT_GT(biased[0].length - length, 0.8 * sigma) << "sigma " << sigma;
  }
}

// A box's face towards the sensor (at the origin, below the top) is where its returns are: the
// face's points, many rings of them on the face, spread along their beams by N(0, sigma), with
// few of the top's. The cells along the face hold mostly that spike, which read as a cover
// (face_band negative: no side is a face) puts the face 2.8-4.2 cm out; read as a face it comes
// out within 0.5 cm of it. (A face within 0.03 m past a cell boundary spills a tail into the
// cell before, whose shape no longer tells how far inside the face is: 1.9-2.7 cm out, against
// 3.9-4.0 cm as a cover.)
TEST(PositiveObstacles, AFaceTowardsTheSensorIsPlacedWhereItsReturnsAre) {
  for (const double sigma : {0.02, 0.03}) {
    for (const double x0 : {2.56, 2.58}) {
      FrameLayers f = flat_frame();
      const std::size_t cells = f.height.size();
      const double x1 = 3.71, y0 = -0.33, y1 = 0.41, top = 0.6;
      CellMoments moments(cells);
      std::mt19937 rng(7);
      std::normal_distribution<double> noise(0.0, sigma);
      const auto seen = [&](const Eigen::Vector2d& truth) { moments.add(f, truth + truth.normalized() * noise(rng)); };
      for (int b = 0; b < int((y1 - y0) * 400); ++b)
        for (int ring = 0; ring < 10; ++ring) seen({x0, y0 + (b + 0.5) / 400});  // the face
      for (int a = 0; a < int((x1 - x0) * 100); ++a)
        for (int b = 0; b < int((y1 - y0) * 100); ++b) seen({x0 + (a + 0.5) / 100, y0 + (b + 0.5) / 100});  // the top
      const std::vector<std::uint8_t> member = moments.write_obstacle(f, 20, top);
      std::vector<std::int32_t> label;
      const auto roots = cluster_cells(f.grid, member, 0.15, 3, label);
      ASSERT_EQ(roots.size(), 1u);
      const auto near_side = [&](const FrameLayers& frame) {
        const auto boxes = fit_positive_obstacles(frame, label, roots);
        double near = 1e9;
        for (const Eigen::Vector2d& corner : boxes.at(0).footprint) near = std::min(near, corner.x());
        return near;
      };
      f.face_band = 0.1;
      EXPECT_NEAR(near_side(f), x0, 0.01) << "sigma " << sigma << ", face at " << x0;
      f.face_band = -1;
      EXPECT_LT(near_side(f), x0 - 0.8 * sigma) << "sigma " << sigma << ", face at " << x0;
    }
  }
}

// A rim seen with range noise (issue 12): ground points cover x <= rim and are seen displaced
// along x by N(0, sigma), so some land past the rim. With the rim just past a cell boundary the
// last cell the map knows holds little more than that spill; its mean and second moments must
// place the rim where it is, where its centroid alone puts it about 1.25 sigma too far.
TEST(HoleRims, ARimSeenWithRangeNoiseEndsWhereTheGroundDoes) {
  for (const double sigma : {0.02, 0.03})
    for (const double rim : {2.003, 2.012, 2.05}) {
      FrameLayers f = flat_frame();
      const std::size_t cells = f.height.size();
      CellMoments moments(cells);
      std::mt19937 rng(12);
      std::normal_distribution<double> noise(0.0, sigma);
      constexpr int kLattice = 400;  // points per metre along each axis
      for (int a = 0; a < kLattice; ++a)
        for (int b = 0; b < 40; ++b) moments.add(f, Eigen::Vector2d(rim - (a + 0.5) / kLattice + noise(rng), 0.0025 * (b + 0.5)));
      int last = -1;
      // A cell the map would know from a handful of returns at least.
      for (const int i : moments.write(f, 20))
        if (last < 0 || f.grid.center(i).x() > f.grid.center(last).x()) last = i;
      ASSERT_GE(last, 0);
      const Eigen::Vector2d u(1, 0);
      const std::string where = "sigma " + std::to_string(sigma) + ", rim " + std::to_string(rim);
      EXPECT_NEAR(f.surface_end(last, u).x(), rim, 0.01) << where;
      if (rim < 2.02) {
        FrameLayers centroids_only = f;
        centroids_only.moment_xx.clear();
        centroids_only.moment_xy.clear();
        centroids_only.moment_yy.clear();
        EXPECT_GT(centroids_only.surface_end(last, u).x() - rim, 0.75 * sigma) << where;
      }
    }
}

// The far rim of a trench, seen from the front (issue 12): rays into the trench hit its far wall
// near the top at close to normal incidence, ring after ring, while the ground beyond the rim is
// crossed at a grazing angle, a ring every few decimetres. The rim's cell holds the wall's top,
// spread along the beams by N(0, sigma), and a few ground points: read as a face (the boundary
// faces the sensor) it ends where the wall is. Read as a cover it came out 2.7-4.2 cm short of it,
// inside the trench, and so did every trench span of `relief eval`.
TEST(HoleRims, AFarRimFacingTheSensorEndsAtItsWall) {
  for (const double sigma : {0.02, 0.03})
    for (const double rim : {3.06, 3.08}) {
      FrameLayers f = flat_frame();
      CellMoments moments(f.height.size());
      std::mt19937 rng(9);
      std::normal_distribution<double> noise(0.0, sigma);
      constexpr int kAcross = 400;  // points per metre across the view
      for (int b = 0; b < 160; ++b) {
        const double y = -0.2 + (b + 0.5) / kAcross;
        for (int ring = 0; ring < 10; ++ring) moments.add(f, {rim + noise(rng), y});  // the wall's top
        for (double x = rim + 0.05; x < rim + 1; x += 0.3) moments.add(f, {x + noise(rng), y});  // the ground
      }
      moments.write(f, 20);
      const Eigen::Vector2i cell = f.grid.cell_of({rim, 0.0});
      const Eigen::Vector2d towards_sensor(-1, 0);
      EXPECT_NEAR(f.surface_end(f.grid.index(cell.x(), cell.y()), towards_sensor).x(), rim, 0.01)
          << "sigma " << sigma << ", rim " << rim;
    }
}

// Axis-aligned blocks of obstacle cells on flat ground, clustered and boxed as the pipeline
// does, then split where a box would cover open ground.
struct Blocks {
  FrameLayers frame = flat_frame();
  std::vector<std::uint8_t> member = std::vector<std::uint8_t>(frame.height.size(), 0);
  void add(double x0, double y0, double x1, double y1, double top) {
    for_cells(frame, [&](int i, const Eigen::Vector2d& c) {
      if (c.x() < x0 || c.x() >= x1 || c.y() < y0 || c.y() >= y1) return;
      frame.height[i] = float(top);
      frame.cls[i] = CellClass::above;
      member[i] = 1;
    });
  }
  std::vector<PositiveObstacle> boxes(std::vector<std::int32_t>& label, std::vector<std::int32_t>& roots) const {
    roots = cluster_cells(frame.grid, member, 0.25, 3, label);
    std::vector<PositiveObstacle> out = fit_positive_obstacles(frame, label, roots);
    split_non_convex(frame, 0.5, 3, 0.25, {}, label, roots, out);
    return out;
  }
};

// m² of ground cells whose centres a box covers.
double ground_under(const FrameLayers& f, const PositiveObstacle& box) {
  const Eigen::Vector2d e(std::cos(box.yaw), std::sin(box.yaw)), n(-e.y(), e.x());
  double area = 0;
  for_cells(f, [&](int i, const Eigen::Vector2d& c) {
    const Eigen::Vector2d d = c - box.center.head<2>();
    if (f.cls[i] == CellClass::ground && std::abs(d.dot(e)) <= box.length / 2 && std::abs(d.dot(n)) <= box.width / 2)
      area += 0.01;
  });
  return area;
}

TEST(PositiveObstacles, AnLShapedWallIsTwoBoxesThatCoverNoOpenGround) {
  Blocks blocks;
  blocks.add(1.0, -2.0, 5.0, -1.7, 0.8);  // along x
  blocks.add(4.7, -1.7, 5.0, 2.0, 0.8);   // along y, meeting it at the corner
  std::vector<std::int32_t> label, roots;
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  ASSERT_EQ(boxes.size(), 2u);
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_LT(roots[0], roots[1]);
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    EXPECT_LE(ground_under(blocks.frame, boxes[k]), 0.5) << k;
    EXPECT_NEAR(boxes[k].width, 0.3, 0.05) << k;
    // Each part's label is its smallest cell, and every cell of the wall keeps one.
    EXPECT_EQ(label[roots[k]], roots[k]);
  }
  int labelled = 0;
  for (std::size_t i = 0; i < label.size(); ++i) labelled += label[i] >= 0;
  EXPECT_EQ(labelled, boxes[0].cells + boxes[1].cells);
}

// A hedge planted in `blocks` is several boxes, none over more than 0.5 m² of open ground, that
// hold every one of its cells.
void expect_boxes_over_no_open_ground(const Blocks& blocks) {
  std::vector<std::int32_t> label, roots;
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  EXPECT_GE(boxes.size(), 2u);
  int cells = 0;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    EXPECT_LE(ground_under(blocks.frame, boxes[k]), 0.5) << k << ": " << boxes[k].length << " x " << boxes[k].width;
    cells += boxes[k].cells;
  }
  EXPECT_EQ(cells, std::count(blocks.member.begin(), blocks.member.end(), 1));
}

TEST(PositiveObstacles, AHedgeAlongABendIsSeveralBoxesThatCoverNoOpenGround) {
  // Planted as straight runs: five of 2 m, 0.6 m wide, each turned 0.2 rad from the last (0.8 rad
  // in all, as the street scenes' hedges); one box around it is 9 x 1.9 m over open ground.
  Blocks blocks;
  Eigen::Vector2d start(-4.5, -1.0);
  for (int run = 0; run < 5; ++run) {
    const double yaw = 0.2 * run;
    const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw)), across(-along.y(), along.x());
    for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
      const Eigen::Vector2d d = c - start;
      if (d.dot(along) < 0 || d.dot(along) >= 2.0 || std::abs(d.dot(across)) > 0.3) return;
      blocks.frame.height[i] = 1.0f;
      blocks.frame.cls[i] = CellClass::above;
      blocks.member[i] = 1;
    });
    start += 2.0 * along;
  }
  expect_boxes_over_no_open_ground(blocks);
}

TEST(PositiveObstacles, AHedgeAlongASmoothArcIsBoxesThatCoverNoOpenGround) {
  // An arc of 9 m radius over 60 degrees, 0.6 m wide: no straight run anywhere, so the halves of
  // its box are bent too and must be cut again, into parts whose boxes keep more than 0.7 of
  // their half's area (a bound on the cut once, which left 0.8 and 1.6 m² of road under them).
  Blocks blocks;
  const Eigen::Vector2d centre(0.0, -8.0);
  const double pi = std::acos(-1.0);
  for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
    const Eigen::Vector2d d = c - centre;
    const double bearing = std::atan2(d.x(), d.y());
    if (std::abs(d.norm() - 9.0) > 0.3 || std::abs(bearing) > pi / 6) return;
    blocks.frame.height[i] = 1.0f;
    blocks.frame.cls[i] = CellClass::above;
    blocks.member[i] = 1;
  });
  expect_boxes_over_no_open_ground(blocks);
}

// Two poles a cell in front of a wall (joined to it within cluster.radius), 1.4 m apart: the cut
// along the wall leaves them one part, whose cells joined only through the wall's. They are two
// boxes, not one 1.8 m box over the ground between them.
TEST(PositiveObstacles, TwoPolesCutFromTheWallBehindThemAreTwoBoxes) {
  Blocks blocks;
  blocks.add(1.0, 2.0, 5.0, 2.3, 2.0);  // the wall
  blocks.add(2.0, 1.7, 2.2, 1.9, 3.0);  // the poles, 0.1 m of ground between them and the wall
  blocks.add(3.6, 1.7, 3.8, 1.9, 3.0);
  std::vector<std::int32_t> label, roots;
  ASSERT_EQ(cluster_cells(blocks.frame.grid, blocks.member, 0.25, 3, label).size(), 1u);
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  ASSERT_EQ(boxes.size(), 3u);
  int poles = 0;
  for (const PositiveObstacle& b : boxes) {
    if (b.height > 2.5) {
      ++poles;
      EXPECT_NEAR(b.length, 0.2, 0.05);
      EXPECT_NEAR(b.width, 0.2, 0.05);
    } else {
      EXPECT_NEAR(b.length, 4.0, 0.1);
      EXPECT_NEAR(b.width, 0.3, 0.05);
    }
    EXPECT_LT(ground_under(blocks.frame, b), 0.05);
  }
  EXPECT_EQ(poles, 2);
  // Had the clustering joined them across a gap (join_across_gaps' links), they stay one.
  const Grid& grid = blocks.frame.grid;
  const auto cell = [&](double x, double y) {
    const Eigen::Vector2i c = grid.cell_of({x, y});
    return grid.index(c.x(), c.y());
  };
  const GapLinks links = {{cell(2.05, 1.75), cell(3.65, 1.75)}};
  roots = cluster_cells(grid, blocks.member, 0.25, 3, label);
  std::vector<PositiveObstacle> joined = fit_positive_obstacles(blocks.frame, label, roots);
  split_non_convex(blocks.frame, 0.5, 3, 0.25, links, label, roots, joined);
  ASSERT_EQ(joined.size(), 2u);
  EXPECT_NEAR(std::max(joined[0].length, joined[1].length), 4.0, 0.1);
  EXPECT_NEAR(std::min(joined[0].length, joined[1].length), 1.8, 0.05);
}

// A box 1.0 m tall, the sensor 0.8 m up at the origin, seen face-on: the map holds its near face,
// a row of cells as high as the box, and its depth behind the face is unseen. Seen from beyond its
// end, the end face would show the depth, but not from less than a cell beyond, where the face is
// seen edge-on if at all; a box whose top is in view shows it too, unless the beams are so far
// apart that they may all pass over it.
TEST(PositiveObstacles, ABoxTallerThanTheSensorSeenFaceOnHasItsDepthAsALowerBound) {
  const auto flags = [](double top, const Eigen::Vector2d& robot, bool with_pole, double vertical_resolution = 0) {
    Blocks blocks;
    blocks.frame.variance.assign(blocks.frame.height.size(), 1e-4f);
    blocks.frame.robot_xy = robot;
    blocks.add(3.0, -0.6, 3.2, 0.6, top);  // the near face of a box 1.2 m wide
    if (with_pole) blocks.add(2.8, 0.6, 2.9, 0.7, 2.0);  // a pole a cell before its corner
    std::vector<std::int32_t> label, roots;
    std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
    EXPECT_EQ(boxes.size(), 1u);
    SensorModel sensor;
    sensor.vertical_resolution = vertical_resolution;
    mark_unseen_extents(blocks.frame, 3.0, sensor, label, roots, boxes);
    // The highest beam (+16.6°) reaches 1.7 m at 3 m: over the box, under the 2 m pole.
    EXPECT_EQ(boxes.at(0).height_is_lower_bound, with_pole);
    return std::pair{boxes.at(0).length_is_lower_bound, boxes.at(0).width_is_lower_bound};
  };
  EXPECT_EQ(flags(1.0, {0, 0}, false), std::pair(false, true));   // face-on: its depth unseen
  EXPECT_EQ(flags(0.8, {0, 0}, false), std::pair(false, true));   // at the sensor's height
  EXPECT_EQ(flags(1.0, {0, 2.0}, false), std::pair(false, false));  // its end face in view
  EXPECT_EQ(flags(1.0, {0, 0.65}, false), std::pair(false, true));  // 0.05 m beyond its end
  EXPECT_EQ(flags(0.7, {0, 0}, false), std::pair(false, false));  // its top in view
  // 0.1 m under the sensor, 3.1 m away: beams 2° apart (a VLP-16's) may all pass over that top.
  EXPECT_EQ(flags(0.7, {0, 0}, false, 2 * std::numbers::pi / 180), std::pair(false, true));
  // A low box with a tall pole in its cluster: most of it is seen from above.
  EXPECT_EQ(flags(0.6, {0, 0}, true), std::pair(false, false));
}

// A pole 4 m ahead of a sensor 1.73 m up whose highest beam points 2° up (an HDL-64E's): that
// beam reaches 1.87 m there, and a pole whose cells stand that high may go on above it.
TEST(PositiveObstacles, AnObstacleThatReachesTheHighestBeamHasItsHeightAsALowerBound) {
  const auto flagged = [](float top, double top_elevation_deg) {
    Blocks blocks;
    blocks.frame.variance.assign(blocks.frame.height.size(), 1e-4f);
    blocks.frame.sensor_height = 1.73;
    blocks.add(4.0, -0.1, 4.2, 0.1, top);
    std::vector<std::int32_t> label, roots;
    std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
    EXPECT_EQ(boxes.size(), 1u);
    SensorModel sensor;
    sensor.top_elevation = top_elevation_deg * std::numbers::pi / 180;
    mark_unseen_extents(blocks.frame, 3.0, sensor, label, roots, boxes);
    return boxes.at(0).height_is_lower_bound;
  };
  EXPECT_TRUE(flagged(1.87f, 2.0));   // as high as the beam reaches
  EXPECT_TRUE(flagged(1.85f, 2.0));   // 2 cm under it: within 3 σ of the cells' height (σ = 1 cm)
  EXPECT_FALSE(flagged(1.70f, 2.0));  // under the beam: the beam passed over its top
  EXPECT_FALSE(flagged(1.87f, 16.6));  // an OS1-64's +16.6° reaches 2.9 m there
}

// A box 0.5 m tall 4 m ahead of the sensor (0.8 m up, at the origin), y from -0.7 m on, its part
// beyond y = -0.5 m unknown. Where a nearer wall 1.0 m tall hides that part, the box may go on
// there: its extent across is a lower bound. Without the wall the unknown cells are no shadow
// of anything: rays would have shown the box there, and it ends where it shows.
TEST(PositiveObstacles, AnEndThatANearerObstacleHidesIsALowerBound) {
  const auto flags = [](bool wall) {
    Blocks blocks;
    blocks.frame.variance.assign(blocks.frame.height.size(), 1e-4f);
    for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
      if (c.x() >= 3.5 && c.x() < 5.0 && c.y() >= -0.5 && c.y() < 0.7) {
        blocks.frame.height[i] = NAN;
        blocks.frame.cls[i] = CellClass::unknown;
      }
    });
    blocks.add(4.0, -0.7, 4.6, -0.5, 0.5);
    if (wall) blocks.add(2.0, -0.3, 2.3, 0.8, 1.0);
    std::vector<std::int32_t> label, roots;
    std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
    EXPECT_EQ(boxes.size(), wall ? 2u : 1u);
    mark_unseen_extents(blocks.frame, 3.0, SensorModel{}, label, roots, boxes);
    const PositiveObstacle& box = boxes.at(0).center.x() > 3 ? boxes.at(0) : boxes.at(1);
    EXPECT_NEAR(box.width, 0.2, 0.02);
    return std::pair{box.length_is_lower_bound, box.width_is_lower_bound};
  };
  EXPECT_EQ(flags(true), std::pair(false, true));
  EXPECT_EQ(flags(false), std::pair(false, false));
}

// A kerb that runs off the map (x up to 6 m, the map's edge) goes on past it, for all the map can
// tell: its length is a lower bound. One that ends 1 m before the edge is whole.
TEST(PositiveObstacles, AnObstacleCutByTheMapsEdgeHasThatExtentAsALowerBound) {
  for (const double end : {6.0, 5.0}) {
    Blocks blocks;
    blocks.frame.variance.assign(blocks.frame.height.size(), 1e-4f);
    blocks.add(1.0, 2.0, end, 2.2, 0.13);
    std::vector<std::int32_t> label, roots;
    std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
    ASSERT_EQ(boxes.size(), 1u);
    mark_unseen_extents(blocks.frame, 3.0, SensorModel{}, label, roots, boxes);
    EXPECT_EQ(boxes[0].length_is_lower_bound, end == 6.0) << end;
    EXPECT_FALSE(boxes[0].width_is_lower_bound) << end;
  }
}

TEST(PositiveObstacles, AKerbBesideAParkedCarIsAKerbAndACar) {
  Blocks blocks;
  blocks.add(-3.0, 2.0, 5.0, 2.2, 0.14);  // the kerb, 8 m
  blocks.add(0.0, 0.0, 4.5, 1.8, 1.5);    // the car, its side 0.2 m from the kerb (joined at 0.25 m)
  std::vector<std::int32_t> label, roots;
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  ASSERT_EQ(boxes.size(), 2u);
  const PositiveObstacle& car = boxes[0].height > boxes[1].height ? boxes[0] : boxes[1];
  const PositiveObstacle& kerb = boxes[0].height > boxes[1].height ? boxes[1] : boxes[0];
  EXPECT_NEAR(car.length, 4.5, 0.1);
  EXPECT_NEAR(car.width, 1.8, 0.1);
  EXPECT_NEAR(car.height, 1.5, 1e-6);
  EXPECT_NEAR(kerb.length, 8.0, 0.1);
  EXPECT_NEAR(kerb.height, 0.14, 1e-6);
}

// A car crossing in front of the sensor (0.8 m up, at the origin) shows only its near faces,
// an L; the road it drove onto was seen as ground before it came, by rays that crossed the cells
// its faces stand in now low down, and is in the shadow of those faces now. That ground may be
// under the car, so the L stays one box, of the whole car. A wall of the same L, which no ray
// crossed below its top, hides ground seen before from elsewhere: that is open ground, and the L
// is two walls.
TEST(PositiveObstacles, AnLOfFacesThatMovedOntoSeenGroundIsNotSplit) {
  Blocks blocks;
  blocks.add(2.0, 2.0, 6.5, 2.2, 1.5);  // the face towards the sensor, along x
  blocks.add(2.0, 2.2, 2.2, 3.8, 1.5);  // the end towards it, along y
  std::vector<std::int32_t> label, roots;
  const std::vector<PositiveObstacle> walls = blocks.boxes(label, roots);
  EXPECT_EQ(walls.size(), 2u);
  for (std::size_t i = 0; i < blocks.member.size(); ++i)
    if (blocks.member[i]) blocks.frame.free_height[i] = 0.2f;  // seen through before it came
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_GT(boxes[0].length, 3.9);  // the face along x (its far end, two cells, is fitted short)
  EXPECT_NEAR(boxes[0].width, 1.8, 0.1);
  EXPECT_GT(ground_under(blocks.frame, boxes[0]), 5.0);  // all of it hidden behind the faces
  // The same L seen from inside its corner, the ground behind it in view: two boxes.
  blocks.frame.robot_xy = {5.0, 4.5};
  EXPECT_EQ(blocks.boxes(label, roots).size(), 2u);
}

// Two faces of a 1.0 x 0.8 m box seen from their corner (the sensor at the origin), the box's
// inside unseen. A rectangle along their diagonal is as small as one along the faces and was the
// fit in the field: askew, over 0.15 m² of the ground seen in front of the faces, less than
// cluster.max_ground_area, so nothing refitted it. Any seen ground under a box now asks for the
// refit along its hull's edges, which puts the box on the faces.
TEST(PositiveObstacles, ABoxFittedAlongTheDiagonalOfTwoFacesIsRefittedOntoThem) {
  Blocks blocks;
  blocks.add(3.0, 1.0, 3.1, 1.8, 0.6);  // the face towards the sensor across x
  blocks.add(3.0, 1.0, 4.0, 1.1, 0.6);  // and across y
  for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
    if (c.x() > 3.1 && c.x() < 4.0 && c.y() > 1.1 && c.y() < 1.8) {  // behind the faces
      blocks.frame.height[i] = NAN;
      blocks.frame.cls[i] = CellClass::unknown;
    }
  });
  std::vector<std::int32_t> label, roots;
  const Grid& grid = blocks.frame.grid;
  roots = cluster_cells(grid, blocks.member, 0.25, 3, label);
  ASSERT_EQ(roots.size(), 1u);
  // The fit along the diagonal from (3.0, 1.8) to (4.0, 1.0): its length along it, its width
  // towards the corner, the corner of the faces on its far side.
  const double yaw = std::atan2(-0.8, 1.0), half_length = 0.5 * std::hypot(1.0, 0.8);
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw)), across(-along.y(), along.x());
  const double width = 0.8 * 1.0 / std::hypot(1.0, 0.8);
  PositiveObstacle askew;
  askew.yaw = yaw, askew.length = 2 * half_length, askew.width = width, askew.height = 0.6;
  const Eigen::Vector2d mid = Eigen::Vector2d(3.5, 1.4) - 0.5 * width * across;
  askew.center = {mid.x(), mid.y(), 0.3};
  askew.footprint = {mid - half_length * along - 0.5 * width * across, mid + half_length * along - 0.5 * width * across,
                     mid + half_length * along + 0.5 * width * across, mid - half_length * along + 0.5 * width * across};
  ASSERT_GT(ground_under(blocks.frame, askew), 0.1);
  ASSERT_LT(ground_under(blocks.frame, askew), 0.5);
  std::vector<PositiveObstacle> boxes = {askew};
  split_non_convex(blocks.frame, 0.5, 3, 0.25, {}, label, roots, boxes);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(std::abs(std::sin(2 * boxes[0].yaw)), 0.0, 0.05) << "yaw " << boxes[0].yaw;  // along the faces
  EXPECT_NEAR(boxes[0].length, 1.0, 0.1);
  EXPECT_NEAR(boxes[0].width, 0.8, 0.1);
  EXPECT_LT(ground_under(blocks.frame, boxes[0]), 0.05);
}

TEST(PositiveObstacles, ABoxAndAnUnseenFootprintAreNotSplit) {
  // A convex box is one box; so is a U whose inside was never seen (unknown, not ground).
  Blocks blocks;
  blocks.add(2.0, -1.0, 3.2, 0.2, 0.5);
  blocks.add(-4.0, 1.0, -1.0, 1.3, 0.6);
  blocks.add(-4.0, 3.0, -1.0, 3.3, 0.6);
  blocks.add(-4.0, 1.3, -3.7, 3.0, 0.6);
  for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
    if (c.x() >= -3.7 && c.x() < -1.0 && c.y() >= 1.3 && c.y() < 3.0) blocks.frame.cls[i] = CellClass::unknown;
  });
  std::vector<std::int32_t> label, roots;
  const std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_NEAR(boxes[0].length * boxes[0].width + boxes[1].length * boxes[1].width, 1.2 * 1.2 + 3.0 * 2.3, 0.3);
}

// A box 0.12 m tall at x 3.0-3.6, y 0-0.4 on `blocks`: how many boxes keep_standing_out keeps
// (threshold 0.1 m, grade 0.2 over a cell, gate 3 σ), and how many after `change` visits every
// cell.
template <typename Change>
std::pair<std::size_t, std::size_t> low_box_kept(Blocks& blocks, Change change) {
  blocks.add(3.0, 0.0, 3.6, 0.4, 0.12);
  std::vector<std::int32_t> label, roots;
  std::vector<PositiveObstacle> boxes = blocks.boxes(label, roots);
  if (boxes.size() != 1u) {
    ADD_FAILURE() << "the box is " << boxes.size() << " boxes";
    return {0, 0};
  }
  keep_standing_out(blocks.frame, 0.1, 0.02, 3.0, label, roots, boxes);
  const std::size_t before = boxes.size();
  for_cells(blocks.frame, change);
  keep_standing_out(blocks.frame, 0.1, 0.02, 3.0, label, roots, boxes);
  return {before, boxes.size()};
}

TEST(PositiveObstacles, ALowBoxStandsOutFromTheGroundBeyondItsEdgeCells) {
  // A box 0.12 m tall ringed by the cells its edge runs through, which hold its side and the
  // ground together (0.08 m, classed ground): it stands out from the ground beyond them.
  Blocks blocks;
  blocks.frame.variance.assign(blocks.frame.height.size(), 1e-4f);
  for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
    if (c.x() >= 2.9 && c.x() < 3.7 && c.y() >= -0.1 && c.y() < 0.5) blocks.frame.height[i] = 0.08f;
  });
  // The same box, 0.09 m over the ground beyond: not an obstacle.
  const auto [before, after] = low_box_kept(blocks, [&](int i, const Eigen::Vector2d&) {
    if (blocks.frame.cls[i] == CellClass::ground) blocks.frame.height[i] = std::min(blocks.frame.height[i] + 0.03f, 0.08f);
  });
  EXPECT_EQ(before, 1u);
  EXPECT_EQ(after, 0u);
}

TEST(PositiveObstacles, ALowBoxStandsOutFromTheGroundBesideItNotFromItsFace) {
  // small-low seed 15 (sensor 0.5 m up): a box 0.12 m tall seen over its face, which fills two
  // rows of cells at 0.06-0.08 m (classed ground) and spills past its corners, with its sides and
  // back in its own shadow. The ring two cells out is mostly the face's outer row; the road shows
  // only beyond the corners. The face's cells stand on a step over the road in front, so they are
  // no ground beside the box, and the box stands out from the road.
  Blocks blocks;
  blocks.frame.variance.assign(blocks.frame.height.size(), 2.5e-5f);
  for_cells(blocks.frame, [&](int i, const Eigen::Vector2d& c) {
    const bool face = c.x() >= 2.8 && c.x() < 3.0 && c.y() >= -0.1 && c.y() < 0.5;
    const bool shadow = c.x() >= 3.0 && c.x() < 4.2 && c.y() >= -0.3 && c.y() < 0.7;
    if (face) blocks.frame.height[i] = float(0.06 + 0.01 * (i % 3));
    if (shadow) blocks.frame.height[i] = NAN, blocks.frame.cls[i] = CellClass::unknown;
  });
  // The same with the road 0.03 m higher, the face as it was: 0.09 m over the road, no obstacle.
  const auto [before, after] = low_box_kept(blocks, [&](int i, const Eigen::Vector2d&) {
    if (blocks.frame.height[i] == 0.f) blocks.frame.height[i] = 0.03f;
  });
  EXPECT_EQ(before, 1u);
  EXPECT_EQ(after, 0u);
}

TEST(Holes, APitWithItsFloorSeenIsANegativeObstacleWithItsDepth) {
  FrameLayers f = flat_frame();
  cut_hole(f, 3.0, 4.2, 0.5, 0.4, 3.8);
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  ASSERT_EQ(negatives.size(), 1u);
  EXPECT_TRUE(trenches.empty());
  const NegativeObstacle& hole = negatives[0];
  EXPECT_NEAR(hole.edge.center.x(), 3.0, 0.06);
  EXPECT_NEAR(hole.edge.center.y(), 0.0, 0.06);
  EXPECT_NEAR(hole.edge.width, 1.0, 0.12);
  EXPECT_NEAR(hole.edge.normal_yaw, 0.0, 0.05);
  EXPECT_NEAR(hole.depth, 0.4, 1e-5);
  EXPECT_FALSE(hole.depth_is_lower_bound);
}

TEST(Holes, ADropOffWhoseFloorIsNeverSeenReportsAProvenLowerBound) {
  FrameLayers f = flat_frame();
  cut_hole(f, 2.5, 100, 10, 0.0, 100);
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  ASSERT_EQ(negatives.size(), 1u);
  EXPECT_TRUE(negatives[0].depth_is_lower_bound);
  EXPECT_GT(negatives[0].depth, 0.3);
  EXPECT_NEAR(negatives[0].edge.center.x(), 2.5, 0.06);
}

TEST(Holes, ALongDitchWithItsFarSideWithinReachIsATrenchWithItsSpan) {
  FrameLayers f = flat_frame();
  cut_hole(f, 3.0, 3.8, 100, 0.5, 100);  // spans the whole map sideways
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  ASSERT_EQ(trenches.size(), 1u);
  EXPECT_TRUE(negatives.empty());
  EXPECT_NEAR(trenches[0].span, 0.8, 0.06);
  EXPECT_NEAR(trenches[0].edge.center.x(), 3.0, 0.06);
  EXPECT_GT(trenches[0].edge.width, 5.0);
}

// Under pose noise a proof of free space carries the gate in σ of what the pose may have done to
// its ray (kernels/ray_walk.cl): 0.12 m here, as 2 cm / 0.2° give 4 m out. The cells a grazing ray
// crossed just below the ground then prove nothing, and the edge joined by the proofs would lie
// 0.5 m inside the pit; joined where the rays went (free_crossing), it lies on the rim.
TEST(Holes, AnEdgeLiesWhereTheRaysWentNotWhereTheirProofsAllowForThePosesNoise) {
  FrameLayers f = flat_frame();
  cut_hole(f, 3.0, 4.2, 0.5, 0.4, 3.8);
  f.free_crossing = f.free_height;
  for (float& proof : f.free_height)
    if (proof == proof) proof += 0.12f;
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  ASSERT_EQ(negatives.size(), 1u);
  EXPECT_NEAR(negatives[0].edge.center.x(), 3.0, 0.06);
  EXPECT_NEAR(negatives[0].depth, 0.4, 1e-5);  // the floor seen: the proofs do not reach it
  f.free_crossing.clear();  // a frame without the layer reads the proofs
  negatives.clear();
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  ASSERT_EQ(negatives.size(), 1u);
  EXPECT_GT(negatives[0].edge.center.x(), 3.4);
}

// A narrow trench seen from 0.8 m shows no floor: the "floor" its cells hold is the far wall's top,
// a few centimetres down, within the heights' noise under pose noise. The rays' proofs (each with
// its allowance for that noise) still prove it in many cells, and it is kept; the same dip that
// no ray proves is dropped.
TEST(Holes, AHoleThatRaysProveIsKeptThoughItsFloorIsWithinTheHeightsNoise) {
  for (const bool proven : {true, false}) {
    FrameLayers f = flat_frame();
    cut_hole(f, 3.0, 3.8, 100, 0.09, 3.5);  // spans the map sideways: a trench
    f.variance.assign(f.height.size(), 0.035f * 0.035f);  // gate σ √2 = 0.15 m
    if (!proven)
      for (float& proof : f.free_height)
        if (proof == proof) proof = std::max(proof, -0.07f);  // never hole_depth (0.08) below
    FrameResult result;
    HoleCells cells;
    detect_holes(f, NegativeConfig{}, RobotConfig{}, result.negatives, result.trenches, &cells);
    ASSERT_EQ(result.trenches.size(), 1u) << proven;
    ASSERT_TRUE(result.trenches[0].depth.has_value());
    keep_deeper_than_noise(f, 3.0, NegativeConfig{}, result.negatives, result.trenches, cells);
    EXPECT_EQ(result.trenches.size(), proven ? 1u : 0u);
    EXPECT_EQ(cells.trenches.size(), result.trenches.size());
  }
}

TEST(Holes, UnknownSpaceWithoutProofIsNeverAHole) {
  FrameLayers f = flat_frame();
  // A shadow behind something tall and the blind zone: unknown, no ray crossed below.
  for_cells(f, [&](int i, const Eigen::Vector2d& c) {
    if (c.norm() < 2.5 || (c.x() > 4 && c.x() < 8 && std::abs(c.y()) < 1)) {
      f.height[i] = NAN;
      f.cls[i] = CellClass::unknown;
      f.free_height[i] = c.norm() < 2.5 ? NAN : 0.3f;  // rays passed above the ground
    }
  });
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, negatives, trenches);
  EXPECT_TRUE(negatives.empty());
  EXPECT_TRUE(trenches.empty());
}

TEST(Crossing, RulesAtTheirThresholds) {
  RobotConfig robot;
  FrameResult r;
  r.positives.resize(2);
  r.positives[0].height = robot.max_step_height;
  r.positives[1].height = robot.max_step_height + 1e-3;
  r.negatives.resize(2);
  r.negatives[0].depth = robot.max_drop;
  r.negatives[1].depth = robot.max_drop;
  r.negatives[1].depth_is_lower_bound = true;
  r.trenches.resize(3);
  r.trenches[0].span = robot.max_gap;
  r.trenches[1].span = robot.max_gap + 0.01;
  r.trenches[2].span = 1.0;
  r.trenches[2].depth = 0.1;
  assess_crossing(robot, r);
  EXPECT_TRUE(r.positives[0].crossing.crossable);
  EXPECT_FALSE(r.positives[1].crossing.crossable);
  EXPECT_NE(r.positives[1].crossing.reason.find("max_step_height"), std::string::npos);
  EXPECT_TRUE(r.negatives[0].crossing.crossable);
  EXPECT_FALSE(r.negatives[1].crossing.crossable);
  EXPECT_TRUE(r.trenches[0].crossing.crossable);
  EXPECT_FALSE(r.trenches[1].crossing.crossable);
  EXPECT_TRUE(r.trenches[2].crossing.crossable);  // shallow enough to drive through
}

TEST(Crossing, ATrenchNarrowerThanAWheelIsCrossedOnItsRims) {
  RobotConfig robot;
  robot.wheel_radius = 0.3;
  robot.max_gap = 0.2;
  FrameResult r;
  r.trenches.resize(3);
  r.trenches[0].span = 0.4;   // sag 0.3 - sqrt(0.09 - 0.04) = 0.076 m
  r.trenches[1].span = 0.59;  // sag 0.245 m > max_drop
  r.trenches[2].span = 0.59;
  r.trenches[2].depth = 0.1;  // the wheel reaches the floor first
  assess_crossing(robot, r);
  EXPECT_TRUE(r.trenches[0].crossing.crossable);
  EXPECT_NE(r.trenches[0].crossing.reason.find("wheel sag 0.076"), std::string::npos) << r.trenches[0].crossing.reason;
  EXPECT_FALSE(r.trenches[1].crossing.crossable);
  EXPECT_TRUE(r.trenches[2].crossing.crossable);
  EXPECT_NE(r.trenches[2].crossing.reason.find("depth 0.100"), std::string::npos) << r.trenches[2].crossing.reason;
}

// A depth measured from heights (a floor seen) must exceed the heights' noise at the edge; one
// that rays prove (a floor never seen) already allows for the pose's noise in every proof
// (kernels/ray_walk.cl), and is not tested against it a second time: with 2 cm / 0.2° of pose
// noise that second test dropped 9 of 20 trenches (`relief eval --types trenches-pose-noise`).
TEST(Holes, OnlyADepthSeenIsTestedAgainstTheHeightsNoise) {
  FrameLayers f = flat_frame();
  f.variance.assign(f.height.size(), 0.035f * 0.035f);  // one frame's cells 4 m out: gate σ √2 = 0.15 m
  HoleEdge edge;
  edge.ends = {Eigen::Vector2d(4.0, -0.5), Eigen::Vector2d(4.0, 0.5)};
  edge.center = {4.0, 0.0};
  edge.width = 1.0;
  std::vector<NegativeObstacle> negatives(2);
  negatives[0].edge = negatives[1].edge = edge;
  negatives[0].depth = negatives[1].depth = 0.09;
  negatives[0].depth_is_lower_bound = true;  // what the rays prove
  std::vector<Trench> trenches(2);
  trenches[0].edge = trenches[1].edge = edge;
  trenches[1].depth = 0.09;  // its floor seen
  HoleCells cells;  // no cell of any record is proven by rays
  cells.negatives.resize(2);
  cells.trenches.resize(2);
  keep_deeper_than_noise(f, 3.0, NegativeConfig{}, negatives, trenches, cells);
  ASSERT_EQ(negatives.size(), 1u);
  EXPECT_TRUE(negatives[0].depth_is_lower_bound);
  ASSERT_EQ(trenches.size(), 1u);
  EXPECT_FALSE(trenches[0].depth.has_value());
}

// The planner grid marks what was reported: a box's footprint, a hole's own cells (most of them
// never seen), each lethal or at the crossable cost by its crossing; the rest of what was seen is
// free and what was never seen is unknown.
TEST(PlannerGrid, CellsTakeTheCostOfTheObstacleOrHoleOverThem) {
  FrameLayers f = flat_frame();
  cut_hole(f, 3.0, 4.2, 0.5, 0.4, 3.8);
  // A dip 2 cm deep behind the robot, seen all over: a record that keep_deeper_than_noise drops,
  // before the pit in the lists, so that the pit's cells must follow it to its new index.
  cut_hole(f, -4.2, -3.0, 0.5, 0.02, -4.2);
  for_cells(f, [&](int i, const Eigen::Vector2d& c) {
    if (c.x() < -5) f.cls[i] = CellClass::unknown;  // never seen
  });
  f.variance.assign(f.height.size(), 1e-4f);
  FrameResult result;
  HoleCells holes;
  detect_holes(f, NegativeConfig{}, RobotConfig{}, result.negatives, result.trenches, &holes);
  ASSERT_EQ(result.negatives.size(), 2u);
  EXPECT_LT(result.negatives[0].edge.center.x(), 0);
  keep_deeper_than_noise(f, 3.0, NegativeConfig{}, result.negatives, result.trenches, holes);
  ASSERT_EQ(result.negatives.size(), 1u);
  EXPECT_GT(result.negatives[0].edge.center.x(), 0);
  ASSERT_EQ(holes.negatives.size(), 1u);
  EXPECT_EQ(int(holes.negatives[0].size()), result.negatives[0].cells);
  PositiveObstacle box;  // 1 x 0.6 m at (0, 3), turned by 0.3 rad
  box.center = {0, 3, 0.2};
  const Eigen::Rotation2Dd turn(0.3);
  const Eigen::Vector2d half_l = turn * Eigen::Vector2d(0.5, 0), half_w = turn * Eigen::Vector2d(0, 0.3);
  const Eigen::Vector2d c = box.center.head<2>();
  box.footprint = {c - half_l - half_w, c + half_l - half_w, c + half_l + half_w, c - half_l + half_w};
  result.positives.push_back(box);
  result.positives[0].crossing.crossable = false;
  result.negatives[0].crossing.crossable = true;

  GridConfig config;
  config.crossable_cost = 30;
  std::vector<std::int8_t> cost;
  planner_grid(f, result, holes, config, cost);
  const auto at = [&](double x, double y) { return int(cost[f.grid.index(f.grid.cell_of({x, y}).x(), f.grid.cell_of({x, y}).y())]); };
  EXPECT_EQ(at(0.0, 3.0), 100);   // the box's centre
  EXPECT_EQ(at(0.4, 3.1), 100);   // inside its turned footprint
  EXPECT_EQ(at(0.45, 2.65), 0);   // outside it, inside its axis-aligned bounds
  EXPECT_EQ(at(3.4, 0.0), 30);    // the hole's unseen part
  EXPECT_EQ(at(4.0, 0.2), 30);    // its seen floor
  EXPECT_EQ(at(2.0, 0.0), 0);     // ground before it
  EXPECT_EQ(at(-5.5, 0.0), -1);   // never seen
  EXPECT_EQ(at(-3.6, 0.0), 0);    // the dropped dip: seen, no obstacle
  int lethal = 0, crossable = 0;
  for (std::int8_t v : cost) lethal += v == 100, crossable += v == 30;
  EXPECT_EQ(crossable, result.negatives[0].cells);
  EXPECT_GE(lethal, 50);  // 0.6 m² of 0.01 m² cells, less the edges
  EXPECT_LE(lethal, 70);

  config.unknown_cost = 100;  // a planner that will not enter what it has not seen
  planner_grid(f, result, holes, config, cost);
  EXPECT_EQ(at(-5.5, 0.0), 100);
  EXPECT_EQ(at(3.4, 0.0), 30);  // the hole's cost, not the unknown's
}

namespace {
// A box of length x width on the ground (z 0), turned by yaw.
PositiveObstacle ground_box(double x, double y, double length, double width, double height, double yaw) {
  PositiveObstacle box;
  box.center = {x, y, 0.5 * height};
  box.length = length, box.width = width, box.height = height, box.yaw = yaw;
  const Eigen::Rotation2Dd turn(yaw);
  const Eigen::Vector2d l = turn * Eigen::Vector2d(0.5 * length, 0), w = turn * Eigen::Vector2d(0, 0.5 * width);
  const Eigen::Vector2d c(x, y);
  box.footprint = {c - l - w, c + l - w, c + l + w, c - l + w};
  return box;
}
}  // namespace

// The pieces of a crossing car's trailing face inside its box join it; a pole on a kerb stands
// out of the kerb's box and stays; a box that reaches past another's stays.
TEST(PositiveObstacles, APieceInsideAnotherBoxJoinsIt) {
  std::vector<PositiveObstacle> boxes = {
      ground_box(8, 3.8, 4.6, 1.9, 1.5, 1.57),     // root 10: a car along y
      ground_box(8.7, 1.75, 0.4, 0.05, 0.8, 0.1),  // root 20: its trailing face, inside
      ground_box(5, 0, 24, 0.15, 0.14, 0),         // root 30: a kerb
      ground_box(6, 0.02, 0.1, 0.1, 3.5, 0),       // root 40: a pole on it
      ground_box(9.5, 3.8, 1.0, 0.3, 0.6, 0)};     // root 50: past the car's side
  std::vector<std::int32_t> roots = {10, 20, 30, 40, 50};
  std::vector<std::int32_t> label(60, -1);
  for (int root : roots) label[std::size_t(root)] = label[std::size_t(root) + 1] = root;
  merge_covered_boxes(0.1, label, roots, boxes);
  EXPECT_EQ(roots, (std::vector<std::int32_t>{10, 30, 40, 50}));
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_DOUBLE_EQ(boxes[0].length, 4.6);  // the car's box as it was
  EXPECT_DOUBLE_EQ(boxes[2].height, 3.5);  // the pole
  EXPECT_EQ(label[20], 10);
  EXPECT_EQ(label[21], 10);
  EXPECT_EQ(label[40], 40);
}
