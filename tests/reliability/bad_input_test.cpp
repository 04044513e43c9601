// Bad data inside valid calls: every case is either rejected with a relief::Error that says what
// was wrong, leaving the map and the detection layers exactly as they were, or skipped and counted.
// docs/reliability.md lists the decision for each case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Boxes, a rock and a pit ahead of the robot: every detection stage has something to work on.
const Drive& complex_drive() {
  static const Drive drive = simulate_drive("complex", 2, 8);
  return drive;
}

FrameRecord without_counters(FrameRecord r) {
  r.counters = {};
  return r;
}

// `cloud` with `bad` points spread through it at random places.
std::vector<float> mixed_in(const std::vector<float>& cloud, const std::vector<Eigen::Vector3f>& bad,
                            std::uint32_t seed) {
  std::vector<float> out = cloud;
  std::mt19937 rng(seed);
  for (const Eigen::Vector3f& p : bad) {
    const std::size_t at = 4 * std::uniform_int_distribution<std::size_t>(0, out.size() / 4)(rng);
    out.insert(out.begin() + std::ptrdiff_t(at), {p.x(), p.y(), p.z(), 0.5f});
  }
  return out;
}

}  // namespace

TEST(BadPoints, NonFiniteAndHugeCoordinatesAreSkippedCountedAndChangeNothingElse) {
  const Drive& drive = complex_drive();
  const float huge = 1e30f, max = std::numeric_limits<float>::max();
  const std::vector<Eigen::Vector3f> nonfinite = {
      {kNaN, 1, 0}, {1, kNaN, 0}, {1, 1, kNaN}, {kNaN, kNaN, kNaN}, {kInf, 0, 0}, {0, -kInf, 0}, {2, 0, kInf}};
  const std::vector<Eigen::Vector3f> too_far = {
      {huge, 0, 0}, {0, -huge, 0}, {3, 0, huge}, {max, max, max}, {-max, 0, -max}, {1e6f, 1e6f, -1e6f}};
  std::vector<Eigen::Vector3f> bad = nonfinite;
  bad.insert(bad.end(), too_far.begin(), too_far.end());

  Pipeline clean(drive.config), dirty(drive.config);
  for (std::size_t f = 0; f < drive.poses.size(); ++f) {
    const FrameResult a = clean.process(view(drive.clouds[f]), drive.poses[f]);
    const FrameResult b = dirty.process(view(mixed_in(drive.clouds[f], bad, std::uint32_t(f))), drive.poses[f]);
    ASSERT_EQ(without_counters(record_frame(clean, a)), without_counters(record_frame(dirty, b))) << "frame " << f;
    EXPECT_EQ(b.counters.points_in, a.counters.points_in + std::int64_t(bad.size()));
    EXPECT_EQ(b.counters.points_used, a.counters.points_used);
    EXPECT_EQ(b.counters.rejected_nonfinite, a.counters.rejected_nonfinite + std::int64_t(nonfinite.size()));
    EXPECT_EQ(b.counters.rejected_range, a.counters.rejected_range + std::int64_t(too_far.size()));
  }
  EXPECT_FALSE(clean.layers().ground.empty());
}

TEST(BadPoints, DuplicatesAreFusedAsSeparateMeasurements) {
  // Three copies of a scan weigh three times in the sensor's noise: the same height, a third of
  // the sensor's part of the variance. Not in the pose's part: the scan's one pose error is shared
  // by all of its returns, copies or not (kernels/cell_fusion.cl).
  const Drive& drive = complex_drive();
  std::vector<float> tripled;
  for (int copy = 0; copy < 3; ++copy) tripled.insert(tripled.end(), drive.clouds[0].begin(), drive.clouds[0].end());
  Pose certain = drive.poses[0];
  certain.covariance.setZero();
  Mapper once(drive.config), thrice(drive.config), once_certain(drive.config), thrice_certain(drive.config);
  once.integrate(view(drive.clouds[0]), drive.poses[0]);
  thrice.integrate(view(tripled), drive.poses[0]);
  once_certain.integrate(view(drive.clouds[0]), certain);
  thrice_certain.integrate(view(tripled), certain);
  const ElevationMap &a = once.map(), &b = thrice.map(), &a0 = once_certain.map(), &b0 = thrice_certain.map();
  ASSERT_GT(a.known_cells(), 5000);
  ASSERT_EQ(a.known_cells(), b.known_cells());
  ASSERT_EQ(a.known_cells(), a0.known_cells());
  const double min_variance = drive.config.mapper.min_variance;
  int with_pose_part = 0;
  for (int iy = 0; iy < a.size(); ++iy)
    for (int ix = 0; ix < a.size(); ++ix) {
      if (!a.is_known(ix, iy)) continue;
      for (const ElevationMap* m : {&b, &a0, &b0})
        ASSERT_NEAR(m->at(Layer::height, ix, iy), a.at(Layer::height, ix, iy), 1e-5);
      const double sensor = a0.at(Layer::variance, ix, iy), pose = a.at(Layer::variance, ix, iy) - sensor;
      ASSERT_GE(pose, 0);
      with_pose_part += pose > 1e-5;
      const double certain_expected = std::max(sensor / 3.0, min_variance);
      ASSERT_NEAR(b0.at(Layer::variance, ix, iy), certain_expected, 1e-4 * certain_expected);
      const double expected = std::max(sensor / 3.0 + pose, min_variance);
      ASSERT_NEAR(b.at(Layer::variance, ix, iy), expected, 1e-4 * expected);
    }
  EXPECT_GT(with_pose_part, 5000);
}

TEST(BadPoints, ManyCopiesOfOnePointStopAtTheVarianceFloor) {
  Config config;
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> copies(100000, Eigen::Vector3f(3.05f, 0.05f, -0.8f));
  const IntegrateStats stats =
      mapper.integrate({copies.data(), copies.size(), sizeof(Eigen::Vector3f)}, Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  EXPECT_EQ(stats.points_used, 100000);
  EXPECT_EQ(mapper.map().known_cells(), 1);
  const Eigen::Vector2i cell = *mapper.map().index_of({3.05, 0.05});
  EXPECT_NEAR(mapper.map().at(Layer::height, cell.x(), cell.y()), 0.0, 1e-6);
  EXPECT_EQ(mapper.map().at(Layer::variance, cell.x(), cell.y()), float(config.mapper.min_variance));
}

TEST(BadPoints, AnEmptyCloudIsAFrameThatSeesNothing) {
  const Drive& drive = complex_drive();
  Pipeline pipeline(drive.config);
  const FrameResult first = pipeline.process(PointCloudView(), drive.poses[0]);
  EXPECT_TRUE(first.positives.empty() && first.negatives.empty() && first.trenches.empty());
  EXPECT_EQ(pipeline.map().known_cells(), 0);
  EXPECT_EQ(first.counters.points_in, 0);

  // After a real scan, an empty one from the same pose (no movement, so no variance growth)
  // changes nothing and detects the same obstacles again.
  const FrameResult seen = pipeline.process(view(drive.clouds[1]), drive.poses[1]);
  const FrameRecord before = record_frame(pipeline, seen);
  ASSERT_FALSE(seen.positives.empty());
  const FrameResult empty = pipeline.process(PointCloudView(), drive.poses[1]);
  EXPECT_EQ(without_counters(record_frame(pipeline, empty)), without_counters(before));
  const std::vector<float> all_nan(4000, kNaN);
  const FrameResult nan_cloud = pipeline.process(view(all_nan), drive.poses[1]);
  EXPECT_EQ(without_counters(record_frame(pipeline, nan_cloud)), without_counters(before));
  EXPECT_EQ(nan_cloud.counters.rejected_nonfinite, 1000);
}

TEST(BadPoints, AOnePointCloudMapsOneCellAndNoObstacle) {
  Config config;
  Pipeline pipeline(config);
  const std::vector<Eigen::Vector3f> one = {{3.0f, 1.0f, -0.8f}};
  const FrameResult r = pipeline.process({one.data(), 1, sizeof(Eigen::Vector3f)}, Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  EXPECT_EQ(r.counters.points_used, 1);
  EXPECT_EQ(pipeline.map().known_cells(), 1);
  EXPECT_TRUE(r.positives.empty() && r.negatives.empty() && r.trenches.empty());
}

TEST(BadPoints, ViewsThatCannotHoldPointsAreRejected) {
  const float xyz[3] = {1, 2, 3};
  EXPECT_THROW(PointCloudView(xyz, 1, 8), Error);       // stride shorter than x y z
  EXPECT_THROW(PointCloudView(nullptr, 5, 16), Error);  // no data behind 5 points
  EXPECT_NO_THROW(PointCloudView(nullptr, 0, 16));
  const double xyz64[3] = {1, 2, 3};
  EXPECT_THROW(PointCloudView(xyz64, 1, 16, PointScalar::float64), Error);  // 24 bytes of x y z
  EXPECT_NO_THROW(PointCloudView(xyz64, 1, 24, PointScalar::float64));
}

// Each bad pose is refused with an error that says what is wrong with it. The map and the
// detection layers are bit-for-bit as before, and the next valid frame gives exactly what a
// pipeline that never saw the bad pose gives.
// On each backend: the OpenCL one keeps the map on the device and must refuse as cleanly.
class BadPosesOnBackend : public testing::TestWithParam<const char*> {};

TEST_P(BadPosesOnBackend, AreRejectedNamingTheProblemAndLeaveNoTrace) {
  Drive drive = complex_drive();
  drive.config.backend = GetParam();
  try {
    Pipeline probe(drive.config);
  } catch (const Error& e) {
    GTEST_SKIP() << "no " << GetParam() << " backend here: " << e.what();
  }
  const std::vector<FrameRecord> reference = run_drive(drive);
  const int bad_at = 3;
  struct Case {
    const char* name;
    std::function<void(Pose&)> spoil;
    const char* message;
    bool invalid_anywhere = true;  // refused by detect() too, not only by process()
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Case> cases = {
      {"NaN translation", [&](Pose& p) { p.T_world_sensor.translation().x() = nan; }, "NaN or Inf"},
      {"Inf rotation", [&](Pose& p) { p.T_world_sensor.linear()(1, 1) = inf; }, "NaN or Inf"},
      {"NaN stamp", [&](Pose& p) { p.stamp = nan; }, "stamp"},
      {"scaled rotation", [](Pose& p) { p.T_world_sensor.linear() *= 1.01; }, "not orthonormal"},
      {"sheared rotation", [](Pose& p) { p.T_world_sensor.linear()(0, 1) += 0.01; }, "not orthonormal"},
      {"reflection", [](Pose& p) { p.T_world_sensor.linear().col(2) *= -1; }, "not orthonormal"},
      {"NaN covariance", [&](Pose& p) { p.covariance(4, 4) = nan; }, "covariance has a NaN"},
      {"asymmetric covariance", [](Pose& p) { p.covariance(0, 1) = 1e-3; }, "not symmetric"},
      {"negative variance", [](Pose& p) { p.covariance(2, 2) = -1e-4; }, "not positive semi-definite"},
      {"indefinite covariance",
       [](Pose& p) { p.covariance(0, 1) = p.covariance(1, 0) = 2 * p.covariance(0, 0); },
       "not positive semi-definite"},
      {"stamp going back", [](Pose& p) { p.stamp -= 0.15; }, "back in time", false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Pipeline pipeline(drive.config);
    FrameResult last;
    for (int f = 0; f < bad_at; ++f) last = pipeline.process(view(drive.clouds[f]), drive.poses[f]);
    const FrameRecord before = record_frame(pipeline, last);
    Pose bad = drive.poses[bad_at];
    c.spoil(bad);
    try {
      pipeline.process(view(drive.clouds[bad_at]), bad);
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
    EXPECT_TRUE(record_frame(pipeline, last) == before) << "the rejected pose changed the map or the layers";
    if (c.invalid_anywhere) {
      EXPECT_THROW(pipeline.detect(bad), Error);
    }
    EXPECT_TRUE(record_frame(pipeline, last) == before) << "detect() changed the map or the layers";
    for (std::size_t f = bad_at; f < drive.poses.size(); ++f)
      ASSERT_TRUE(record_frame(pipeline, pipeline.process(view(drive.clouds[f]), drive.poses[f])) == reference[f])
          << "frame " << f << " differs from a run without the bad pose";
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, BadPosesOnBackend, testing::Values("cpu", "opencl"),
                         [](const testing::TestParamInfo<const char*>& info) { return std::string(info.param); });

// With movement updates every 0.5 s the stamp check must still see every frame, not only those
// that triggered a movement update.
TEST(BadPoses, TimeGoingBackIsRejectedWhateverTheMovementUpdatePeriod) {
  const Drive& drive = complex_drive();
  Config config = drive.config;
  config.mapper.movement_update_period = 0.5;
  Pipeline pipeline(config);
  for (int f = 0; f < 3; ++f) pipeline.process(view(drive.clouds[f]), drive.poses[f]);  // 0, 0.1, 0.2 s
  Pose back = drive.poses[3];
  back.stamp = drive.poses[1].stamp;
  EXPECT_THROW(pipeline.process(view(drive.clouds[3]), back), Error);
}

TEST(BadPoses, AStampFarBackIsNamedInAFewDigits) {
  const Drive& drive = complex_drive();
  Pipeline pipeline(drive.config);
  pipeline.process(view(drive.clouds[0]), drive.poses[0]);
  Pose back = drive.poses[1];
  back.stamp = -1e300;
  try {
    pipeline.process(view(drive.clouds[1]), back);
    FAIL() << "a stamp of -1e300 s after 0 s was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("stamp -1e+300 s goes back in time"), std::string::npos) << what;
    EXPECT_LT(what.size(), 100u) << what;
  }
}

TEST(BadPoses, AnEqualStampIsAccepted) {
  const Drive& drive = complex_drive();
  Pipeline pipeline(drive.config);
  pipeline.process(view(drive.clouds[0]), drive.poses[0]);
  EXPECT_NO_THROW(pipeline.process(view(drive.clouds[0]), drive.poses[0]));
}

// A robot that jumps farther than the map is refused as a glitch while the jump is new; when the
// poses keep agreeing with each other it was a relocalisation: the map keeps nothing of the old
// place and is what a fresh pipeline makes of the scan at the new one, the cleared cells counted.
TEST(BadPoses, AJumpFartherThanTheMapStartsAFreshMapOnceItPersists) {
  const Drive& drive = complex_drive();
  Pipeline pipeline(drive.config);
  for (int f = 0; f < 3; ++f) pipeline.process(view(drive.clouds[f]), drive.poses[f]);
  const std::int64_t known = pipeline.map().known_cells();
  ASSERT_GT(known, 0);
  Pose far = drive.poses[3];
  far.T_world_sensor.translation().x() += 2.5 * drive.config.map.length;
  const int needed = drive.config.pose.relocalize_after;
  FrameResult jumped;
  for (int k = 1; k <= needed; ++k) {
    far.stamp = drive.poses[3].stamp + 0.1 * k;
    jumped = pipeline.process(view(drive.clouds[3]), far);
    ASSERT_EQ(jumped.warnings.size(), 1u) << k;
    EXPECT_EQ(jumped.counters.poses_refused, k < needed ? 1 : 0) << k;
    EXPECT_EQ(jumped.counters.map_resets, k < needed ? 0 : 1) << k;
    if (k < needed) {
      EXPECT_EQ(pipeline.map().known_cells(), known) << "a refused pose touched the map";
    }
  }
  EXPECT_NE(jumped.warnings[0].find("map was cleared"), std::string::npos) << jumped.warnings[0];

  Pipeline fresh(drive.config);
  const FrameResult expected = fresh.process(view(drive.clouds[3]), far);
  EXPECT_TRUE(record_frame(pipeline, jumped).map == record_frame(fresh, expected).map);
  EXPECT_EQ(without_counters(record_frame(pipeline, jumped)), without_counters(record_frame(fresh, expected)));
}

// A sensor height far from where the ground lies (the drive's sensor is 0.8 m up) is said on the
// first scan, once; the right one is not.
TEST(BadConfig, ASensorHeightFarFromTheGroundIsSaidOnce) {
  const Drive& drive = complex_drive();
  Config wrong = drive.config;
  wrong.robot.sensor_height = 1.73;
  Pipeline pipeline(wrong);
  const FrameResult first = pipeline.process(view(drive.clouds[0]), drive.poses[0]);
  ASSERT_EQ(first.warnings.size(), 1u);
  EXPECT_NE(first.warnings[0].find("robot.sensor_height is 1.73 m"), std::string::npos) << first.warnings[0];
  EXPECT_NE(first.warnings[0].find("lie 0.8"), std::string::npos) << first.warnings[0];
  EXPECT_TRUE(pipeline.process(view(drive.clouds[1]), drive.poses[1]).warnings.empty());
  Pipeline right(drive.config);
  EXPECT_TRUE(right.process(view(drive.clouds[0]), drive.poses[0]).warnings.empty());
}

// A first pose beyond what the map's indices address is refused with an error; later, the same
// pose is a glitch: refused for its frame, the map untouched.
TEST(BadPoses, APositionBeyondTheAddressableRangeIsRefused) {
  const Drive& drive = complex_drive();
  Pose far = drive.poses[0];
  far.T_world_sensor.translation().x() = 1e12;
  Pipeline first(drive.config);
  EXPECT_THROW(
      {
        try {
          first.process(view(drive.clouds[0]), far);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("addressable range"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  Pipeline later(drive.config);
  const FrameResult before = later.process(view(drive.clouds[0]), drive.poses[0]);
  far.stamp = drive.poses[1].stamp;
  const FrameResult refused = later.process(view(drive.clouds[1]), far);
  EXPECT_EQ(refused.counters.poses_refused, 1);
  EXPECT_EQ(without_counters(record_frame(later, refused)), without_counters(record_frame(later, before)));
}

// Issue 14: with a pose at x = 1e30, detect() gave 3 boxes on the CPU and 42 boxes 3e10 m tall on
// OpenCL (the pose's cell index overflowed, and each backend read another cell). Extreme poses,
// inside the addressable range and beyond it, must give the same on both: the same refusal or
// the same frame, bit for bit.
TEST(BadPoses, ExtremePosesGiveTheSameOnBothBackends) {
  Drive drive = complex_drive();
  drive.config.backend = "opencl";
  try {
    Pipeline probe(drive.config);
  } catch (const Error& e) {
    GTEST_SKIP() << "no opencl backend here: " << e.what();
  }
  Config cpu_config = drive.config;
  cpu_config.backend = "cpu";
  Pipeline cpu(cpu_config), device(drive.config);
  for (int f = 0; f < 3; ++f) {
    cpu.process(view(drive.clouds[f]), drive.poses[f]);
    device.process(view(drive.clouds[f]), drive.poses[f]);
  }
  // What a call gave: the refusal's message, or the frame.
  struct Outcome {
    std::string refusal;
    FrameRecord frame;
    bool operator==(const Outcome&) const = default;
  };
  const auto outcome = [](Pipeline& pipeline, auto&& call) {
    Outcome o;
    try {
      o.frame = record_frame(pipeline, call());
    } catch (const Error& e) {
      o.refusal = e.what();
    }
    return o;
  };
  struct Case {
    const char* name;
    std::function<void(Pose&)> spoil;
    bool refused_by_detect;
  };
  const std::vector<Case> cases = {
      {"x = 1e30", [](Pose& p) { p.T_world_sensor.translation().x() = 1e30; }, true},
      {"x = -1e30", [](Pose& p) { p.T_world_sensor.translation().x() = -1e30; }, true},
      {"y = 1e12", [](Pose& p) { p.T_world_sensor.translation().y() = 1e12; }, true},
      {"x = 9.9e7, inside the range", [](Pose& p) { p.T_world_sensor.translation().x() = 9.9e7; }, false},
      {"10 km off the map", [](Pose& p) { p.T_world_sensor.translation().x() += 1e4; }, false},
      {"z = 5e8", [](Pose& p) { p.T_world_sensor.translation().z() = 5e8; }, false},
      {"z = -1e30", [](Pose& p) { p.T_world_sensor.translation().z() = -1e30; }, true},
      {"turned by 3 rad",
       [](Pose& p) { p.T_world_sensor.linear() = p.T_world_sensor.linear() * Eigen::AngleAxisd(3, Eigen::Vector3d::UnitZ()).toRotationMatrix(); },
       false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Pose pose = drive.poses[3];
    c.spoil(pose);
    const Outcome on_cpu = outcome(cpu, [&] { return cpu.detect(pose); });
    const Outcome on_device = outcome(device, [&] { return device.detect(pose); });
    EXPECT_EQ(on_cpu.refusal, on_device.refusal);
    EXPECT_TRUE(on_cpu == on_device) << "detect() differs between the backends";
    EXPECT_EQ(!on_cpu.refusal.empty(), c.refused_by_detect) << on_cpu.refusal;
    const Outcome mapped_cpu = outcome(cpu, [&] { return cpu.process(view(drive.clouds[3]), pose); });
    const Outcome mapped_device = outcome(device, [&] { return device.process(view(drive.clouds[3]), pose); });
    EXPECT_EQ(mapped_cpu.refusal, mapped_device.refusal);
    EXPECT_TRUE(mapped_cpu == mapped_device) << "process() differs between the backends";
  }
}

// Large but addressable coordinates: the same drive 10 km and 10,000 km from the origin finds the
// same obstacles, moved by the offset (heights are floats, positions doubles).
TEST(FarFromTheOrigin, TheSameDriveFindsTheSameObstacles) {
  const Drive& drive = complex_drive();
  Pipeline near(drive.config);
  FrameResult expected;
  for (std::size_t f = 0; f < drive.poses.size(); ++f) expected = near.process(view(drive.clouds[f]), drive.poses[f]);
  ASSERT_FALSE(expected.positives.empty());
  ASSERT_FALSE(expected.negatives.empty());
  for (const Eigen::Vector2d& offset : {Eigen::Vector2d(1e4, -1e4), Eigen::Vector2d(-1e7, 1e7)}) {
    SCOPED_TRACE(testing::Message() << "offset " << offset.transpose());
    Pipeline far(drive.config);
    FrameResult got;
    for (std::size_t f = 0; f < drive.poses.size(); ++f) {
      Pose pose = drive.poses[f];
      pose.T_world_sensor.translation().head<2>() += offset;
      got = far.process(view(drive.clouds[f]), pose);
    }
    ASSERT_EQ(got.positives.size(), expected.positives.size());
    for (std::size_t k = 0; k < got.positives.size(); ++k) {
      const PositiveObstacle &a = expected.positives[k], &b = got.positives[k];
      EXPECT_LT((b.center.head<2>() - offset - a.center.head<2>()).norm(), 0.05);
      EXPECT_NEAR(b.height, a.height, 0.02);
      EXPECT_NEAR(b.length, a.length, 0.1);
      EXPECT_NEAR(b.width, a.width, 0.1);
    }
    ASSERT_EQ(got.negatives.size(), expected.negatives.size());
    for (std::size_t k = 0; k < got.negatives.size(); ++k) {
      EXPECT_LT((got.negatives[k].edge.center - offset - expected.negatives[k].edge.center).norm(), 0.1);
      EXPECT_NEAR(got.negatives[k].depth, expected.negatives[k].depth, 0.02);
    }
    EXPECT_EQ(got.trenches.size(), expected.trenches.size());
  }
}
