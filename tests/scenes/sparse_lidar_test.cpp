// Sparse lidars (issue 12): a 16- or 32-beam lidar leaves unknown cells between its rings on one
// box, at any range the map covers; clustering joins across them (src/cluster/gaps.cpp), so
// each box is reported once: a box seen from far, in its first frame and after ten, and the
// boxes scenes of `relief eval --types boxes-vlp16,boxes-hdl32` on fixed seeds.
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

Config config_for(const sim::LidarModel& lidar) {
  Config config;
  config.sensor = lidar.sensor_model();
  config.robot.sensor_height = 0.8;
  return config;
}

// The boxes reported within 1.5 m of a 0.8 x 0.78 m box `height` m tall whose near face is
// `range` m ahead, after `frames` frames of a drive towards it at 0.3 m a frame (sensor 0.8 m up).
int boxes_at_range(const std::string& sensor, double range, double height, int frames) {
  sim::SceneSpec spec;
  sim::BoxSpec box;
  box.length = 0.8;
  box.width = 0.78;
  box.height = height;
  box.center = Eigen::Vector2d(range + 0.4, 0.0);
  spec.boxes.push_back(box);
  const sim::Scene scene(spec);
  const sim::LidarModel lidar = sim::LidarModel::preset(sensor);
  const sim::Scanner scanner(scene, lidar);
  sim::TrajectoryOptions drive;
  drive.frames = frames;
  drive.speed = 3.0;
  drive.start = Eigen::Vector2d(-0.3 * (frames - 1), 0.0);
  const sim::Trajectory trajectory = sim::make_trajectory(scene, drive);
  Pipeline pipeline(config_for(lidar));
  FrameResult result;
  for (std::size_t f = 0; f < trajectory.poses.size(); ++f)
    result =
        pipeline.process(scanner.scan(trajectory.true_poses[f], 1, f).view(), trajectory.poses[f]);
  int near = 0;
  for (const PositiveObstacle& p : result.positives)
    near += (p.center.head<2>() - box.center).norm() < 1.5;
  return near;
}

// The boxes preset as `relief eval` drives it: 20 frames at 0.3 m a frame, scored on the last.
cli::SceneScore boxes_scene(const std::string& sensor, std::uint64_t seed) {
  const sim::Scene scene = sim::Scene::preset("boxes", seed);
  const sim::LidarModel lidar = sim::LidarModel::preset(sensor);
  const sim::Scanner scanner(scene, lidar);
  sim::TrajectoryOptions drive;
  drive.frames = 20;
  drive.speed = 3.0;
  drive.noise_seed = seed;
  const sim::Trajectory trajectory = sim::make_trajectory(scene, drive);
  const Config config = config_for(lidar);
  Pipeline pipeline(config);
  FrameResult result;
  for (std::size_t f = 0; f < trajectory.poses.size(); ++f)
    result = pipeline.process(scanner.scan(trajectory.true_poses[f], seed, f).view(),
                              trajectory.poses[f]);
  return cli::score("boxes", scene.truth(), result,
                    trajectory.poses.back().T_world_sensor.translation().head<2>(),
                    config.negative.detection_radius);
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}

class SparseLidar : public ::testing::TestWithParam<std::string> {};

// 3 to 9.5 m, every half metre, at three heights. Without the bridges the face and the top's
// ring were two boxes in about one first frame in eight; after ten frames, the ring that swept
// the top in 0.3 m steps left stripes 0.2 m apart, two to four boxes.
TEST_P(SparseLidar, ABoxIsOneBoxAtEveryRange) {
  for (int frames : {1, 10})
    for (double height : {0.3, 0.45, 0.6})
      for (double range = 3.0; range <= 9.5; range += 0.5) {
        const int boxes = boxes_at_range(GetParam(), range, height, frames);
        const std::string where = std::to_string(height) + " m tall, " + std::to_string(range) +
                                  " m ahead, " + std::to_string(frames) + " frames";
        // A 0.3 m box far away can fall between two rings altogether (no return more than 0.1 m
        // above the ground): it may be missed, but is never split.
        if (height < 0.4) {
          EXPECT_LE(boxes, 1) << where;
        } else {
          EXPECT_EQ(boxes, 1) << where;
        }
      }
}

TEST_P(SparseLidar, BoxesScenesAreFoundWholeWithTheirSizes) {
  cli::SceneScore all;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const cli::SceneScore s = boxes_scene(GetParam(), seed);
    all.truths += s.truths;
    all.found += s.found;
    all.false_obstacles += s.false_obstacles;
    for (auto [to, from] :
         {std::pair{&all.length_err, &s.length_err}, std::pair{&all.width_err, &s.width_err},
          std::pair{&all.height_err, &s.height_err}})
      to->insert(to->end(), from->begin(), from->end());
  }
  EXPECT_GT(all.truths, 0);
  EXPECT_EQ(all.found, all.truths);
  EXPECT_EQ(all.false_obstacles, 0);
  EXPECT_LT(mean(all.length_err), 0.08);
  EXPECT_LT(mean(all.height_err), 0.02);
  // The median: in seed 2 a box's second face lies along the VLP-16's line of sight in every
  // frame, and its width (1.15 m off) is never seen (docs/evaluation.md, "Sparse sensors").
  EXPECT_LT(median(all.width_err), 0.08);
}

INSTANTIATE_TEST_SUITE_P(Lidars, SparseLidar, ::testing::Values("vlp16", "hdl32"));

}  // namespace
