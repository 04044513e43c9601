// Field conditions on fixed seeds (issue: the robot's own body, moving objects, cars that hide
// the road, pose noise, a pose glitch): what `relief eval` measures on 20 seeds, asserted on a
// few in CI.
#include <gtest/gtest.h>

#include <numbers>

#include <Eigen/Geometry>

#include "cli/eval.hpp"
#include "relief/relief.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

using namespace relief;

namespace {

struct FieldRun {
  sim::Scene scene;
  sim::Trajectory trajectory;
  std::vector<FrameResult> frames;
  Config config;
};

// A drive of 20 frames at 0.3 m a frame through `preset`, as `relief eval` drives.
FieldRun drive(const std::string& preset, std::uint64_t seed, const std::string& sensor, double sensor_height,
          bool ego_body = false, bool body_filter = true, double position_sigma = 0, double angle_sigma = 0,
          int glitch_frame = -1) {
  FieldRun run{sim::Scene::preset(preset, seed), {}, {}, {}};
  sim::LidarModel lidar = sim::LidarModel::preset(sensor);
  run.config.sensor = lidar.sensor_model();
  run.config.robot.sensor_height = sensor_height;
  if (ego_body) {
    lidar.body = sim::vehicle_body(sensor_height);
    if (body_filter) run.config.robot.body = sim::body_filter_box(lidar.body, 4 * lidar.range_sigma);
  }
  const sim::Scanner scanner(run.scene, lidar);
  sim::TrajectoryOptions options;
  options.frames = 20;
  options.speed = 3.0;
  options.sensor_height = sensor_height;
  options.position_sigma = position_sigma;
  options.angle_sigma = angle_sigma;
  options.noise_seed = seed;
  options.glitch_frame = glitch_frame;
  run.trajectory = sim::make_trajectory(run.scene, options);
  Pipeline pipeline(run.config);
  for (std::size_t f = 0; f < run.trajectory.poses.size(); ++f)
    run.frames.push_back(pipeline.process(scanner.scan(run.trajectory.true_poses[f], seed, f).view(),
                                          run.trajectory.poses[f]));
  return run;
}

cli::SceneScore last_score(const FieldRun& run) {
  const double t = double(run.trajectory.poses.size() - 1) / 10.0;
  return cli::score("field", run.scene.truth_at(t), run.frames.back(),
                    run.trajectory.poses.back().T_world_sensor.translation().head<2>(),
                    run.config.negative.detection_radius);
}

// Boxes whose centre lies within `radius` of the sensor at that frame.
int boxes_near_robot(const FieldRun& run, double radius) {
  int n = 0;
  for (std::size_t f = 0; f < run.frames.size(); ++f)
    for (const PositiveObstacle& b : run.frames[f].positives)
      n += (b.center.head<2>() - run.trajectory.true_poses[f].translation().head<2>()).norm() < radius;
  return n;
}

// Holes and trenches reported in any frame of the run.
void expect_no_hole_or_trench(const FieldRun& run) {
  for (std::size_t f = 0; f < run.frames.size(); ++f) {
    for (const NegativeObstacle& n : run.frames[f].negatives)
      ADD_FAILURE() << "frame " << f << ": a hole at " << n.edge.center.transpose() << ", " << n.depth
                    << " m deep";
    for (const Trench& t : run.frames[f].trenches)
      ADD_FAILURE() << "frame " << f << ": a trench at " << t.edge.center.transpose();
  }
}

}  // namespace

// The robot's own mast (0.8-1.1 m up, 1.2-1.5 m ahead of a sensor 0.8 m up) is in every scan.
// robot.body removes it: no box near the robot in any frame, the returns counted. Without the
// box the mast is a box in every frame, which is what the test would see if the filter failed.
TEST(FieldConditions, TheBodyBoxLeavesNoBox) {
  const FieldRun filtered = drive("body", 1, "os1-64", 0.8, true, true);
  EXPECT_EQ(boxes_near_robot(filtered, 2.0), 0);
  EXPECT_GT(filtered.frames.back().counters.rejected_body, 100);
  EXPECT_EQ(last_score(filtered).false_obstacles, 0);
  const FieldRun unfiltered = drive("body", 1, "os1-64", 0.8, true, false);
  EXPECT_GE(boxes_near_robot(unfiltered, 2.0), 10) << "the mast is in the scans";
}

// On a road seen from a car (HDL-64E 1.73 m up, the car's roof and hood in the scan, robot.body
// set), the parked cars are found with their heights, and no hole or trench appears in any
// frame: not on the open road, and not in the 0.3 m slot between a car and its kerb, whose road
// is seen at the road's height (seed 1 made one there, 0.7 m deep from the car's top beside it,
// in frames 16-18 while the ground plane of a tile that the car hides followed the kerb top; seed
// 16 one 0.12 m deep in frames 1-2, where the car and the ego car's roof left a tile a few cells
// of that road beside a dozen of the kerb's top, and the tile took the kerb for its ground).
TEST(FieldConditions, CarsAreFoundWithTheirHeightsAndMakeNoHoles) {
  for (std::uint64_t seed : {1, 2, 16}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FieldRun run = drive("cars", seed, "hdl64", 1.73, true, true);
    EXPECT_EQ(boxes_near_robot(run, 2.5), 0) << "the ego car's roof";
    expect_no_hole_or_trench(run);
    // Every car within 20 m is reported, none more than 0.15 m too low or high.
    const Eigen::Vector2d robot = run.trajectory.poses.back().T_world_sensor.translation().head<2>();
    const sim::GroundTruth truth = run.scene.truth();
    int cars = 0;
    for (const sim::CarSpec& car : run.scene.spec().cars) {
      if ((car.center - robot).norm() > 20) continue;
      ++cars;
      double best = 1e9, height = 0;
      for (const PositiveObstacle& b : run.frames.back().positives) {
        const double d = (b.center.head<2>() - car.center).norm();
        if (d < best) best = d, height = b.height;
      }
      EXPECT_LT(best, 0.5 * car.length) << "car at " << car.center.transpose();
      EXPECT_NEAR(height, car.height, 0.15) << "car at " << car.center.transpose();
    }
    EXPECT_GE(cars, 3);
  }
}

// A street (walls, hedges, poles and kerbs, HDL-64E 1.73 m up): near the robot the road is in the
// lidar's blind zone, and a tile holds the kerb's top and only a strip of the road beside it. The
// road is the ground there, not a hole under the kerb's level (seeds 1 and 10 reported one at the
// kerb in frames 2-3 and 8-18 while such tiles took the kerb top for their ground).
TEST(FieldConditions, KerbsMakeNoHoleWhereTheRoadBesideThemIsHidden) {
  for (std::uint64_t seed : {1, 10}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_no_hole_or_trench(drive("street", seed, "hdl64", 1.73));
  }
}

// A pole 0.2 m beyond a kerb and a car parked 0.3 m from one come within cluster.radius of the
// kerb, and were one obstacle with it (street seed 1: a 19.5 m kerb 2 m tall, its poles lost;
// road-body seed 3: a car and its kerb as one 4.7 x 2.2 m box). Split at the height step, each
// pole and car is found, and each kerb with its own height.
TEST(FieldConditions, APoleOrACarBesideAKerbIsAnObstacleOfItsOwn) {
  // The kind's score, every truth of it found.
  const auto expect_found = [](const cli::SceneScore& score, const std::string& kind) {
    const auto k = score.by_kind.find(kind);
    if (k == score.by_kind.end()) {
      ADD_FAILURE() << "no " << kind << " in the scene";
      return cli::KindScore{};
    }
    EXPECT_GT(k->second.truths, 0) << kind;
    EXPECT_EQ(k->second.found, k->second.truths) << kind;
    return k->second;
  };
  for (std::uint64_t seed : {1, 3}) {
    SCOPED_TRACE("street seed " + std::to_string(seed));
    const cli::SceneScore score = last_score(drive("street", seed, "hdl64", 1.73));
    expect_found(score, "pole");
    for (const double e : expect_found(score, "kerb").height_err) EXPECT_LT(e, 0.05);
  }
  SCOPED_TRACE("road-body seed 3");
  const cli::SceneScore score = last_score(drive("cars", 3, "hdl64", 1.73, true, true));
  expect_found(score, "car");
  for (const double e : expect_found(score, "kerb").height_err) EXPECT_LT(e, 0.05);
}

// A pedestrian and a car cross the path. Where they were and are not any more, rays pass through
// their old cells: no box stays on a mover's track once it has moved on (the last two seconds),
// none is as tall as a person or a car's body anywhere off their final footprints, and none is
// as low as a car's sill or the foot of its wheels anywhere (the scene holds nothing that low).
// Such strips, 0.1-0.15 m high where the car was 8-14 m off, are crossed by rays that end a few
// centimetres behind them on the ground (seeds 1 and 3 kept them before the walk judged a ray
// where it passes the surface's centroid, with its own height noise there).
TEST(FieldConditions, MovedObjectsLeaveNoBox) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FieldRun run = drive("moving", seed, "os1-64", 0.8);
    const double t_end = 1.9;
    const sim::GroundTruth now = run.scene.truth_at(t_end);
    for (const PositiveObstacle& b : run.frames.back().positives) {
      EXPECT_GT(b.height, 0.3) << "a strip " << b.height << " m high left at " << b.center.head<2>().transpose();
      bool on_a_mover = false;
      for (const PositiveObstacle& m : now.positives)
        on_a_mover |= (b.center.head<2>() - m.center.head<2>()).norm() < 0.5 * m.length + 0.5;
      if (on_a_mover) continue;
      EXPECT_LT(b.height, 0.3) << "a box left at " << b.center.transpose();
    }
    // The pedestrian's own track is clear.
    const sim::MoverSpec& walker = run.scene.spec().movers[0];
    ASSERT_EQ(walker.kind, sim::MoverKind::pedestrian);
    const Eigen::Vector2d here = sim::position_at(walker, t_end);
    for (double t = 0; t < t_end - 0.8; t += 0.1) {
      const Eigen::Vector2d was = sim::position_at(walker, t);
      for (const PositiveObstacle& b : run.frames.back().positives)
        if ((b.center.head<2>() - here).norm() > 1.0) {
          EXPECT_GT((b.center.head<2>() - was).norm(), 0.5) << "a box on the track at t = " << t;
        }
    }
    EXPECT_GT(run.frames.back().counters.cells_seen_through, 0);
  }
}

// A car crossing 8 m ahead (seed 13), seen from its rear corner: the road it drove onto was seen
// before it came, and its side's hits, fitted 5 degrees askew, gave a box over 0.5 m² of the road
// in front of the side. The refit along the side held all but three cells of the side's noise
// tail, a few centimetres outside it, and was refused; the car was then cut into its side and its
// rear. Now it is one box of the car's size.
TEST(FieldConditions, ACrossingCarSeenFromItsCornerIsOneBox) {
  const FieldRun run = drive("moving", 13, "os1-64", 0.8);
  const sim::MoverSpec& car = run.scene.spec().movers[1];
  ASSERT_EQ(car.kind, sim::MoverKind::car);
  const Eigen::Vector2d centre = sim::position_at(car, 1.9);
  std::vector<PositiveObstacle> on_car;
  for (const PositiveObstacle& b : run.frames.back().positives)
    if ((b.center.head<2>() - centre).norm() < 0.5 * car.car.length + 0.5) on_car.push_back(b);
  ASSERT_EQ(on_car.size(), 1u) << "the car is in " << on_car.size() << " pieces";
  EXPECT_NEAR(on_car[0].length, car.car.length, 0.2);
  EXPECT_NEAR(on_car[0].width, car.car.width, 0.15);
  EXPECT_EQ(last_score(run).false_obstacles, 0);
}

// Seed 16: the crossing car's trailing face, hit once per lidar column at a grazing angle with
// the road under its raised body seen between the hits, clustered into two pieces inside the
// car's box (1.36 x 0.04 m and 0.38 x 0.09 m). They are part of the car's box now.
TEST(FieldConditions, PiecesOfACrossingCarInsideItsBoxAreTheCar) {
  const FieldRun run = drive("moving", 16, "os1-64", 0.8);
  EXPECT_EQ(last_score(run).false_obstacles, 0);
  EXPECT_EQ(last_score(run).found, last_score(run).truths);
}

// 2 cm and 0.2 deg of pose noise per frame, with the matching covariance: no hole or trench in
// any frame, and no box on free ground in the last ten. Seed 2 made holes 0.1 m deep and 4-5 m
// wide 6 m to the side in frames 2-5, proven by the rays of the frame whose pose erred lowest,
// before a ray's proof allowed for the pose's noise (kernels/ray_walk.cl, walk_cell). In the
// first frames the map's far corners, 13 m off and seen by a ring or two, still hold boxes there
// (docs/evaluation.md).
TEST(FieldConditions, PoseNoiseMakesNoObstacle) {
  for (std::uint64_t seed : {1, 2, 3, 14, 17}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const FieldRun run = drive("flat", seed, "os1-64", 0.8, false, false, 0.02, 0.2 * std::numbers::pi / 180);
    expect_no_hole_or_trench(run);
    for (std::size_t f = 0; f < run.frames.size(); ++f)
      EXPECT_EQ(run.frames[f].positives.size(), 0u) << "frame " << f;
  }
}

// One frame whose pose is 5 m too high is refused with a warning and leaves nothing behind: the
// frame after it and the last frame hold no phantom, and every box is still found.
TEST(FieldConditions, AGlitchedPoseIsRefusedAndLeavesNoPhantom) {
  const FieldRun run = drive("boxes", 1, "os1-64", 0.8, false, false, 0, 0, 10);
  EXPECT_EQ(run.frames[10].counters.poses_refused, 1);
  ASSERT_EQ(run.frames[10].warnings.size(), 1u);
  EXPECT_NE(run.frames[10].warnings[0].find("pose.max_vertical_speed"), std::string::npos);
  for (std::size_t f = 0; f < run.frames.size(); ++f)
    if (f != 10) {
      EXPECT_EQ(run.frames[f].counters.poses_refused, 0) << f;
    }
  const cli::SceneScore s = last_score(run);
  EXPECT_EQ(s.false_obstacles, 0);
  EXPECT_EQ(s.found, s.truths);
  const FieldRun clean = drive("boxes", 1, "os1-64", 0.8);
  EXPECT_EQ(run.frames[11].positives.size(), clean.frames[11].positives.size());
}
