// Both backends on simulated drives (relief::sim): every stage's output frame by frame, and whole
// sequences through relief::Pipeline with backend "cpu" and "opencl".
#include <gtest/gtest.h>

#if RELIEF_TEST_WITH_SIM

#include <cmath>

#include "opencl_test_support.hpp"
#include "relief/pipeline.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"

using namespace relief;
using namespace relief::test;

namespace {

struct Drive {
  sim::Scene scene;
  sim::LidarModel lidar;
  sim::Trajectory trajectory;
  Config config;
};

Drive make_drive(const std::string& preset, std::uint64_t seed, int frames, const std::string& lidar = "os1-64",
                 double position_sigma = 0.01, double angle_sigma = 0.002) {
  Drive d{sim::Scene::preset(preset, seed), sim::LidarModel::preset(lidar), {}, {}};
  d.config.sensor = d.lidar.sensor_model();
  sim::TrajectoryOptions options;
  options.frames = frames;
  options.speed = 3.0;
  options.sensor_height = d.config.robot.sensor_height;
  options.position_sigma = position_sigma;
  options.angle_sigma = angle_sigma;
  options.noise_seed = seed;
  d.trajectory = sim::make_trajectory(d.scene, options);
  return d;
}

void expect_near_edge(const HoleEdge& a, const HoleEdge& b) {
  EXPECT_LE((a.center - b.center).norm(), kBoxTolerance);
  EXPECT_LE((a.ends[0] - b.ends[0]).norm(), kBoxTolerance);
  EXPECT_LE((a.ends[1] - b.ends[1]).norm(), kBoxTolerance);
  EXPECT_NEAR(a.normal_yaw, b.normal_yaw, kBoxTolerance);
  EXPECT_NEAR(a.width, b.width, kBoxTolerance);
  EXPECT_NEAR(a.base_height, b.base_height, kBoxTolerance);
}

void expect_same_results(const FrameResult& a, const FrameResult& b) {
  ASSERT_EQ(a.positives.size(), b.positives.size());
  for (std::size_t k = 0; k < a.positives.size(); ++k) {
    const PositiveObstacle &p = a.positives[k], &q = b.positives[k];
    EXPECT_LE((p.center - q.center).norm(), kBoxTolerance) << "positive " << k;
    EXPECT_NEAR(p.length, q.length, kBoxTolerance);
    EXPECT_NEAR(p.width, q.width, kBoxTolerance);
    EXPECT_NEAR(p.height, q.height, kBoxTolerance);
    EXPECT_NEAR(p.yaw, q.yaw, kBoxTolerance);
    EXPECT_NEAR(p.ground_height, q.ground_height, kBoxTolerance);
    EXPECT_EQ(p.cells, q.cells);
    EXPECT_EQ(p.length_is_lower_bound, q.length_is_lower_bound);
    EXPECT_EQ(p.width_is_lower_bound, q.width_is_lower_bound);
    EXPECT_EQ(p.height_is_lower_bound, q.height_is_lower_bound);
    EXPECT_EQ(p.crossing.crossable, q.crossing.crossable);
  }
  ASSERT_EQ(a.negatives.size(), b.negatives.size());
  for (std::size_t k = 0; k < a.negatives.size(); ++k) {
    expect_near_edge(a.negatives[k].edge, b.negatives[k].edge);
    EXPECT_NEAR(a.negatives[k].depth, b.negatives[k].depth, kBoxTolerance);
    EXPECT_EQ(a.negatives[k].depth_is_lower_bound, b.negatives[k].depth_is_lower_bound);
    EXPECT_EQ(a.negatives[k].cells, b.negatives[k].cells);
    EXPECT_EQ(a.negatives[k].crossing.crossable, b.negatives[k].crossing.crossable);
  }
  ASSERT_EQ(a.trenches.size(), b.trenches.size());
  for (std::size_t k = 0; k < a.trenches.size(); ++k) {
    expect_near_edge(a.trenches[k].edge, b.trenches[k].edge);
    EXPECT_NEAR(a.trenches[k].span, b.trenches[k].span, kBoxTolerance);
    EXPECT_EQ(a.trenches[k].depth.has_value(), b.trenches[k].depth.has_value());
    if (a.trenches[k].depth && b.trenches[k].depth) {
      EXPECT_NEAR(*a.trenches[k].depth, *b.trenches[k].depth, kBoxTolerance);
    }
    EXPECT_EQ(a.trenches[k].cells, b.trenches[k].cells);
  }
  EXPECT_EQ(a.counters, b.counters);
}

}  // namespace

namespace {

// Stage by stage: each backend works on its own map, and every stage's output is compared.
void expect_every_stage_matches(const Drive& d) {
  const sim::Scanner scanner(d.scene, d.lidar);
  auto cpu = make_cpu_backend(d.config);
  auto dev = make_device_backend(d.config);
  std::size_t boxes = 0;
  for (std::size_t f = 0; f < d.trajectory.poses.size(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const Pose& pose = d.trajectory.poses[f];
    const sim::Scan scan = scanner.scan(d.trajectory.true_poses[f], 3, f);
    const IntegrateStats a = cpu->integrate(scan.view(), pose), b = dev->integrate(scan.view(), pose);
    EXPECT_EQ(a.points_used, b.points_used);
    EXPECT_EQ(a.cells_fused, b.cells_fused);
    EXPECT_EQ(a.cells_reset, b.cells_reset);
    EXPECT_EQ(a.cells_ignored_below, b.cells_ignored_below);
    EXPECT_EQ(a.rays_traced, b.rays_traced);
    EXPECT_EQ(a.cells_cleared, b.cells_cleared);
    EXPECT_LAYERS_NEAR(cpu->map().layer(Layer::variance), dev->map().layer(Layer::variance), kVarianceTolerance);

    FrameLayers fa, fb;
    cpu->load_frame(fa);
    dev->load_frame(fb);
    const Eigen::Vector3d sensor = pose.T_world_sensor.translation();
    for (FrameLayers* f : {&fa, &fb}) {
      f->robot_xy = sensor.head<2>();
      f->sensor_height = d.config.robot.sensor_height;
      f->base_height = sensor.z() - f->sensor_height;
    }
    EXPECT_EQ(fa.grid.origin, fb.grid.origin);
    EXPECT_LAYERS_NEAR(fa.height, fb.height, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.free_height, fb.free_height, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.free_crossing, fb.free_crossing, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.offset_x, fb.offset_x, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.offset_y, fb.offset_y, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.moment_xx, fb.moment_xx, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.moment_xy, fb.moment_xy, kHeightTolerance);
    EXPECT_LAYERS_NEAR(fa.moment_yy, fb.moment_yy, kHeightTolerance);

    const GroundPrior prior{sensor.head<2>(), sensor.z() - d.config.robot.sensor_height,
                            pose.T_world_sensor.linear().col(2)};
    cpu->segment_ground(d.config.ground, d.config.mapper.mahalanobis_gate, prior, fa);
    dev->segment_ground(d.config.ground, d.config.mapper.mahalanobis_gate, prior, fb);
    EXPECT_LAYERS_NEAR(fa.ground, fb.ground, kHeightTolerance);
    EXPECT_EQ(fa.cls, fb.cls);

    // As the pipeline clusters: every cluster on the backend, then the joins across ring gaps and
    // shadows and the size filter on the host.
    std::vector<std::int32_t> la, lb;
    ClusterConfig every = d.config.cluster;
    every.min_cells = 1;
    EXPECT_EQ(cpu->cluster_above(fa, every, la), dev->cluster_above(fb, every, lb));
    EXPECT_EQ(la, lb);
    const double spacing = d.config.sensor.vertical_resolution, gate = d.config.mapper.mahalanobis_gate;
    const int min_cells = d.config.cluster.min_cells;
    const double ratio = d.config.cluster.step_ratio;
    const std::vector<std::int32_t> ra = join_across_gaps(fa, spacing, gate, ratio, min_cells, la);
    const std::vector<std::int32_t> rb = join_across_gaps(fb, spacing, gate, ratio, min_cells, lb);
    EXPECT_EQ(la, lb);
    EXPECT_EQ(ra, rb);

    const std::vector<PositiveObstacle> pa = cpu->fit_positive(fa, la, ra), pb = dev->fit_positive(fb, lb, rb);
    FrameResult x, y;
    x.positives = pa;
    y.positives = pb;
    expect_same_results(x, y);
    boxes += pa.size();
  }
  EXPECT_GT(boxes, 10u) << "the drive sees the scene's obstacles";
}

}  // namespace

TEST(OpenClScenes, EveryStageMatchesTheCpuAlongADriveThroughTheComplexScene) {
  expect_every_stage_matches(make_drive("complex", 3, 10));
}

// A VLP-16's rings leave unknown cells between the returns of one box: both backends' maps and
// clusters give the same joins across them (src/cluster/gaps.cpp).
TEST(OpenClScenes, EveryStageMatchesTheCpuAlongADriveWithASixteenBeamLidar) {
  expect_every_stage_matches(make_drive("boxes", 4, 10, "vlp16"));
}

// The whole pipeline along a drive (scanned with `seed`) through both backends, frame by frame:
// the same detections, then check(cpu result, device result, cpu pipeline, device pipeline).
template <class Check>
void run_both_backends(const Drive& d, std::uint64_t seed, Check check) {
  const sim::Scanner scanner(d.scene, d.lidar);
  Config cpu_config = d.config, dev_config = d.config;
  cpu_config.backend = "cpu";
  dev_config.backend = "opencl";
  Pipeline cpu(cpu_config), dev(dev_config);
  for (std::size_t f = 0; f < d.trajectory.poses.size(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const sim::Scan scan = scanner.scan(d.trajectory.true_poses[f], seed, f);
    const FrameResult a = cpu.process(scan.view(), d.trajectory.poses[f]);
    const FrameResult b = dev.process(scan.view(), d.trajectory.poses[f]);
    expect_same_results(a, b);
    EXPECT_EQ(cpu.layers().label, dev.layers().label);
    check(a, b, cpu, dev, f + 1 == d.trajectory.poses.size());
  }
}

class OpenClSequence : public ::testing::TestWithParam<std::string> {};

// The whole pipeline, ten frames, through both backends: the same detections.
TEST_P(OpenClSequence, GivesTheSameDetectionsAsTheCpu) {
  std::size_t obstacles = 0;
  run_both_backends(make_drive(GetParam(), 5, 10), 5,
                    [&](const FrameResult& a, const FrameResult& b, const Pipeline& cpu, const Pipeline& dev, bool last) {
                      EXPECT_EQ(a.counters, b.counters);  // the same cells seen through, the same rays walked
                      EXPECT_EQ(cpu.layers().cls, dev.layers().cls);
                      obstacles += a.positives.size() + a.negatives.size() + a.trenches.size();
                      if (last)
                        EXPECT_LAYERS_NEAR(cpu.map().layer(Layer::height), dev.map().layer(Layer::height),
                                           kHeightTolerance);
                    });
  if (GetParam() != "slope") {
    EXPECT_GT(obstacles, 0u) << "the drive sees the scene's obstacles";
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, OpenClSequence,
                         ::testing::Values("complex", "trench", "irregular", "inclined", "slope", "tall",
                                           "moving", "cars"));

class OpenClSparseSequence : public ::testing::TestWithParam<std::string> {};

// Boxes scanned by the 16- and 32-beam lidars, whose ring gaps clustering joins: the same
// detections and labels on both backends.
TEST_P(OpenClSparseSequence, GivesTheSameDetectionsAsTheCpu) {
  std::size_t boxes = 0;
  run_both_backends(make_drive("boxes", 2, 10, GetParam()), 2,
                    [&](const FrameResult& a, const FrameResult&, const Pipeline&, const Pipeline&, bool) {
                      boxes += a.positives.size();
                    });
  EXPECT_GT(boxes, 0u) << "the drive sees the scene's boxes";
}

INSTANTIATE_TEST_SUITE_P(Lidars, OpenClSparseSequence, ::testing::Values("vlp16", "hdl32"));

#endif  // RELIEF_TEST_WITH_SIM
