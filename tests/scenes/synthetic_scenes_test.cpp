// The paper's tables on a fixed-seed subset of synthetic scenes: every obstacle found with the
// right type, sizes within the errors docs/evaluation.md reports, no false obstacles.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "cli/eval.hpp"
#include "relief/relief.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

using namespace relief;

namespace {

cli::SceneScore run_scene(const std::string& preset, std::uint64_t seed) {
  const sim::Scene scene = sim::Scene::preset(preset, seed);
  const sim::LidarModel lidar = sim::LidarModel::preset("os1-64");
  const sim::Scanner scanner(scene, lidar);
  sim::TrajectoryOptions drive;
  drive.frames = 20;
  drive.speed = 3.0;
  const sim::Trajectory trajectory = sim::make_trajectory(scene, drive);
  Config config;
  config.sensor = lidar.sensor_model();
  config.robot.sensor_height = drive.sensor_height;
  Pipeline pipeline(config);
  FrameResult result;
  for (std::size_t f = 0; f < trajectory.poses.size(); ++f)
    result = pipeline.process(scanner.scan(trajectory.true_poses[f], seed, f).view(), trajectory.poses[f]);
  return cli::score(preset, scene.truth(), result, trajectory.poses.back().T_world_sensor.translation().head<2>(),
                    config.negative.detection_radius, config.ground.above_threshold);
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }

struct Totals {
  cli::SceneScore all;
  void add(const cli::SceneScore& s) {
    all.truths += s.truths;
    all.found += s.found;
    all.false_obstacles += s.false_obstacles;
    for (auto [to, from] : {std::pair{&all.length_err, &s.length_err}, std::pair{&all.width_err, &s.width_err},
                            std::pair{&all.height_err, &s.height_err}, std::pair{&all.depth_err, &s.depth_err},
                            std::pair{&all.span_err, &s.span_err},
                            std::pair{&all.depth_bound_excess, &s.depth_bound_excess},
                            std::pair{&all.edge_err, &s.edge_err}})
      to->insert(to->end(), from->begin(), from->end());
  }
};

Totals run(const std::string& preset, int scenes) {
  Totals t;
  for (int seed = 1; seed <= scenes; ++seed) t.add(run_scene(preset, std::uint64_t(seed)));
  return t;
}

}  // namespace

TEST(SyntheticScenes, BoxesAreFoundWithTheirSizes) {
  const Totals t = run("boxes", 3);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_GT(t.all.truths, 0);
  EXPECT_EQ(t.all.false_obstacles, 0);
  EXPECT_LT(mean(t.all.length_err), 0.08);
  EXPECT_LT(mean(t.all.width_err), 0.08);
  EXPECT_LT(mean(t.all.height_err), 0.02);
}

TEST(SyntheticScenes, InclinedArrangementsAreFound) {
  const Totals t = run("inclined", 2);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_EQ(t.all.false_obstacles, 0);
  EXPECT_LT(mean(t.all.height_err), 0.02);
}

// Inclined seed 10: a 1.48 x 1.43 m box 4.5 m ahead of the last pose stands behind a 0.89 m one,
// taller than the sensor, whose shadow leaves two pieces of its faces on either side (1.48 m and
// 0.22 m long).
// They are one box across the shadow (src/cluster/gaps.cpp), not a box and a false one.
TEST(SyntheticScenes, ABoxSeenOnEitherSideOfANearerOnesShadowIsOneBox) {
  const cli::SceneScore s = run_scene("inclined", 10);
  EXPECT_EQ(s.found, s.truths);
  EXPECT_EQ(s.false_obstacles, 0);
  ASSERT_FALSE(s.width_err.empty());
  EXPECT_LT(*std::max_element(s.width_err.begin(), s.width_err.end()), 0.5);  // 1.4 m as two pieces
}

TEST(SyntheticScenes, DropOffsAreNegativeObstaclesWithTheirDepth) {
  const Totals t = run("dropoff", 3);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_EQ(t.all.false_obstacles, 0);
  EXPECT_LT(mean(t.all.depth_err), 0.03);
}

TEST(SyntheticScenes, PitsAreNegativeObstacles) {
  const Totals t = run("pit", 3);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_EQ(t.all.false_obstacles, 0);
  // A depth is measured where the floor is seen, else a lower bound the rays prove: never deeper
  // than the pit (range noise allowed).
  if (!t.all.depth_err.empty()) {
    EXPECT_LT(mean(t.all.depth_err), 0.03);
  }
  for (double excess : t.all.depth_bound_excess) EXPECT_LT(excess, 0.02);
}

TEST(SyntheticScenes, TrenchesAreFoundWithTheirSpan) {
  const Totals t = run("trench", 3);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_EQ(t.all.false_obstacles, 0);
  // The goal is 0.05 m. With the far rim read as the top of a wall seen from the front, these
  // seeds' spans are 1-2 cm short; read as a cover they were 4-5 cm short.
  EXPECT_LT(mean(t.all.span_err), 0.03);
}

TEST(SyntheticScenes, NoFalseObstaclesOnFreeGroundOrInShadows) {
  for (const char* preset : {"flat", "slope", "rough", "tall"}) {
    const Totals t = run(preset, 2);
    EXPECT_EQ(t.all.false_obstacles, 0) << preset;
    EXPECT_EQ(t.all.found, t.all.truths) << preset;
  }
}

// Issue 12: on a 0.1 rad slope up or down, holes are proven and their edges placed as on level
// ground. Before free space was traced along the slope, an uphill pit's edge came out where
// the far wall's returns were, metres beyond the true edge (so not matched at all).
TEST(SyntheticScenes, BoxesJustOverTheThresholdAreFoundAndBumpsStayGround) {
  // Boxes 0.12 m tall (1.2 times above_threshold) beside bumps 0.06 m tall; before the ground's
  // seeds kept to the ground around a tile, seeds 1 and 2 lost three of their four boxes.
  const Totals t = run("small", 3);
  EXPECT_EQ(t.all.found, t.all.truths);
  EXPECT_EQ(t.all.truths, 6);
  EXPECT_EQ(t.all.false_obstacles, 0);
  EXPECT_LT(*std::max_element(t.all.height_err.begin(), t.all.height_err.end()), 0.02);
}

TEST(SyntheticScenes, PitsOnSlopesAreFoundAtTheirEdges) {
  for (const char* preset : {"pit-uphill", "pit-downhill"}) {
    const Totals t = run(preset, 2);
    EXPECT_EQ(t.all.found, t.all.truths) << preset;
    EXPECT_EQ(t.all.false_obstacles, 0) << preset;
    ASSERT_FALSE(t.all.edge_err.empty()) << preset;
    EXPECT_LT(*std::max_element(t.all.edge_err.begin(), t.all.edge_err.end()), 0.1) << preset;
  }
}

// A pit in a slope that falls away ahead: its floor falls with the slope, and its depth is
// measured from the ground over each of its cells, not from the edge's base height alone (which
// put the depth 0.10-0.13 m off). Seed 4's pit is seen at its corner, both near sides facing the
// robot: the near edge is the side most of the front lies on, not a line between the two.
TEST(SyntheticScenes, PitsInADownhillSlopeKeepTheirDepthAndTheirNearSide) {
  Totals t;
  for (std::uint64_t seed : {1, 4}) t.add(run_scene("pit-downhill", seed));
  EXPECT_EQ(t.all.found, 2);
  EXPECT_EQ(t.all.false_obstacles, 0);
  for (double e : t.all.depth_err) EXPECT_LT(e, 0.03);
  for (double excess : t.all.depth_bound_excess) EXPECT_LT(excess, 0.01);
  EXPECT_EQ(t.all.depth_err.size() + t.all.depth_bound_excess.size(), 2u);
}
