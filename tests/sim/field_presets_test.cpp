// The field scenes: what each holds, that the same seed builds the same scene and scan bit for
// bit, how the drive stops in them, and the movers in truth.json.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "relief/error.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/sequence.hpp"

namespace relief::sim {
namespace {

const char* const kFieldScenes[] = {"cars", "street", "moving", "body"};

// How far the footprint stays from the robot's path (|y| <= half_width), negative if on it.
double clearance_from_path(const PositiveObstacle& box, double half_width) {
  double lo = 1e9, hi = -1e9;
  for (const auto& c : box.footprint) lo = std::min(lo, c.y()), hi = std::max(hi, c.y());
  if (lo > half_width) return lo - half_width;
  if (hi < -half_width) return -half_width - hi;
  return -1;
}

TEST(FieldPresets, SameSeedSameSceneAndScanOtherSeedOtherScene) {
  const auto names = preset_names();
  LidarModel model = LidarModel::preset("os1-64-512");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0, 0, 0.8;
  for (const char* name : kFieldScenes) {
    SCOPED_TRACE(name);
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end());
    const Scene a = Scene::preset(name, 11), b = Scene::preset(name, 11), c = Scene::preset(name, 12);
    EXPECT_TRUE(a.terrain().vertices == b.terrain().vertices);
    EXPECT_TRUE(a.obstacles().vertices == b.obstacles().vertices);
    EXPECT_TRUE(a.obstacles().triangles == b.obstacles().triangles);
    TruthRecord ra, rb, rc;
    ra.truth = a.truth_at(1.0), rb.truth = b.truth_at(1.0), rc.truth = c.truth_at(1.0);
    EXPECT_EQ(truth_to_json(ra), truth_to_json(rb));
    EXPECT_NE(truth_to_json(ra), truth_to_json(rc));
    const Scan sa = Scanner(a, model).scan(T, 5, 7), sb = Scanner(b, model).scan(T, 5, 7);
    EXPECT_TRUE(sa.xyzi == sb.xyzi && sa.surface == sb.surface);
    EXPECT_FALSE(sa.xyzi == Scanner(c, model).scan(T, 5, 7).xyzi);
  }
}

TEST(FieldPresets, CarsParkOnARoadBetweenKerbs) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    SCOPED_TRACE(seed);
    const SceneSpec spec = preset_spec("cars", seed);
    ASSERT_GE(spec.cars.size(), 3u);
    ASSERT_LE(spec.cars.size(), 5u);
    ASSERT_EQ(spec.curbs.size(), 2u);
    for (const CurbSpec& curb : spec.curbs) {
      EXPECT_GE(curb.height, 0.12);
      EXPECT_LE(curb.height, 0.15);
      EXPECT_DOUBLE_EQ(curb.start.y(), curb.end.y()) << "along the road";
    }
    // One 7-10 m straight ahead, on the path or beside it.
    EXPECT_GE(spec.cars[0].center.x(), 7.0);
    EXPECT_LE(spec.cars[0].center.x(), 10.0);
    EXPECT_LE(std::abs(spec.cars[0].center.y()), 2.0);
    const double road_half = std::abs(spec.curbs[0].start.y()) - 0.5 * spec.curbs[0].width;
    const Scene scene(spec);
    ASSERT_EQ(scene.truth().positives.size(), spec.cars.size() + 2);
    for (std::size_t i = 0; i < spec.cars.size(); ++i) {
      const PositiveObstacle& car = scene.truth().positives[i];
      for (const auto& corner : car.footprint) {
        EXPECT_GT(corner.x(), 4.0 - 1e-9);
        EXPECT_LT(corner.x(), 18.0 + 0.5);
        EXPECT_LT(std::abs(corner.y()), road_half) << "on the road";
      }
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GT((car.center - scene.truth().positives[j].center).head<2>().norm(), 1.8);
    }
    // The drive stops before the car ahead when it blocks the path, and kerbs never stop it.
    const double free = free_distance(scene, {0, 0}, 0, 0.4);
    const PositiveObstacle& ahead = scene.truth().positives[0];
    if (clearance_from_path(ahead, 0.4) < 0) {
      double near_x = 1e9, far_x = -1e9;
      for (const auto& c : ahead.footprint)
        near_x = std::min(near_x, c.x()), far_x = std::max(far_x, c.x());
      EXPECT_GE(free, near_x - 1e-9);
      EXPECT_LE(free, far_x);
    }
    EXPECT_GT(free, 4.0);
  }
}

TEST(FieldPresets, StreetHasWallsAHedgeCurvePolesAndKerbs) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    SCOPED_TRACE(seed);
    const SceneSpec spec = preset_spec("street", seed);
    EXPECT_TRUE(spec.cars.empty());
    ASSERT_EQ(spec.walls.size(), 2u);
    ASSERT_GE(spec.hedges.size(), 4u);
    EXPECT_GE(spec.poles.size(), 2u);
    EXPECT_LE(spec.poles.size(), 4u);
    EXPECT_EQ(spec.curbs.size(), 2u);
    // The L: two legs meeting at a right angle, neither along the road.
    const Eigen::Vector2d u = (spec.walls[0].end - spec.walls[0].start).normalized();
    const Eigen::Vector2d v = (spec.walls[1].end - spec.walls[1].start).normalized();
    EXPECT_NEAR(u.dot(v), 0, 1e-9);
    EXPECT_GT(std::abs(u.y()), 0.15);
    EXPECT_GT(std::abs(v.y()), 0.15);
    // The hedge turns: consecutive segments at an angle, the pieces joined.
    for (std::size_t i = 1; i < spec.hedges.size(); ++i) {
      const Eigen::Vector2d a = (spec.hedges[i - 1].end - spec.hedges[i - 1].start).normalized();
      const Eigen::Vector2d b = (spec.hedges[i].end - spec.hedges[i].start).normalized();
      EXPECT_LT(a.dot(b), std::cos(7.9 * 3.14159265 / 180));
      EXPECT_LT((spec.hedges[i].start - spec.hedges[i - 1].end).norm(), 0.5);
    }
    for (const PoleSpec& pole : spec.poles) {
      EXPECT_GE(pole.radius, 0.05);
      EXPECT_LE(pole.radius, 0.15);
    }
    const Scene scene(spec);
    EXPECT_EQ(scene.truth().positives.size(),
              spec.walls.size() + spec.poles.size() + spec.curbs.size() + spec.hedges.size());
    // Nothing of the street stands in the robot's path down the road.
    EXPECT_GT(free_distance(scene, {0, 0}, 0, 0.4), 20.0);
  }
}

TEST(FieldPresets, MoversCrossThePathWithinTwoSecondsAndAreInTruthAt) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    SCOPED_TRACE(seed);
    const Scene scene = Scene::preset("moving", seed);
    const SceneSpec& spec = scene.spec();
    ASSERT_EQ(spec.movers.size(), 2u);
    EXPECT_TRUE(scene.truth().positives.empty());
    EXPECT_TRUE(std::isinf(free_distance(scene, {0, 0}, 0, 0.4))) << "movers are not in the way";
    const MoverSpec& walker = spec.movers[0];
    const MoverSpec& car = spec.movers[1];
    EXPECT_EQ(walker.kind, MoverKind::pedestrian);
    EXPECT_EQ(car.kind, MoverKind::car);
    EXPECT_GE(walker.speed, 1.2);
    EXPECT_LE(walker.speed, 1.6);
    EXPECT_GE(car.speed, 3.0);
    EXPECT_LE(car.speed, 8.0);
    EXPECT_GE(walker.start.x(), 4.0);
    EXPECT_LE(walker.start.x(), 7.0);
    EXPECT_GE(car.start.x(), 8.0);
    EXPECT_LE(car.start.x(), 14.0);
    for (int m = 0; m < 2; ++m) {
      bool on_path = false;
      for (int frame = 0; frame < 20; ++frame) {
        const GroundTruth truth = scene.truth_at(frame / 10.0);
        ASSERT_EQ(truth.positives.size(), 2u);
        const double clear = clearance_from_path(truth.positives[m], 0.4);
        on_path |= clear < 0;
        if (frame == 19) {
          EXPECT_GT(clear, 0) << "mover " << m << " still on the path";
        }
      }
      EXPECT_TRUE(on_path) << "mover " << m << " never crosses";
      // Keep each truth alive while its footprint is read (a range-for over a member of a
      // temporary would read freed memory).
      for (const double t : {0.0, 1.9}) {
        const GroundTruth truth = scene.truth_at(t);
        for (const auto& c : truth.positives[m].footprint) EXPECT_LE(std::abs(c.y()), 10.5);
      }
    }
  }
}

TEST(FieldPresets, BodyIsFlatWithABoxOrTwoAhead) {
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    const Scene scene = Scene::preset("body", seed);
    EXPECT_GE(scene.truth().positives.size(), 1u);
    EXPECT_LE(scene.truth().positives.size(), 2u);
    EXPECT_DOUBLE_EQ(scene.ground_height({5, 1}), 0);
  }
}

#if RELIEF_SIM_WITH_IO
TEST(FieldPresets, TruthJsonHoldsTheMoversWhereTheLastScanSawThem) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("relief_sim_moving_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SimulateOptions options;
  options.scene = "moving";
  options.seed = 4;
  options.sensor = "os1-64-512";
  options.trajectory.frames = 6;
  simulate_sequence(dir, options);
  const SequenceData data = read_sequence(dir);
  const Scene scene = Scene::preset("moving", 4);
  const GroundTruth expected = scene.truth_at(5 / 10.0);
  ASSERT_EQ(data.truth.truth.positives.size(), 2u);
  for (int m = 0; m < 2; ++m)
    EXPECT_EQ(data.truth.truth.positives[m].center, expected.positives[m].center);
  EXPECT_NE(data.truth.truth.positives[0].center, scene.truth_at(0).positives[0].center);
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace relief::sim
