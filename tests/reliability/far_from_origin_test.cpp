// Issue 15, item 11: far from the world origin a float loses its centimetres (its step is 8 mm at
// 9e4 m and 6 cm at 1e6 m). The map kept world heights in float, so a box at 9e4 m came out up to
// 4.4 mm off and a pose at 1e6 m was refused (before that guard, a 0.40 m box read 0.438 m). One
// scan, taken at the origin, is processed as if taken far up or down: the box must come out as it
// does at z = 0.
#include <gtest/gtest.h>

#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

struct BoxScan {
  Config config;
  std::vector<float> xyzi;  // sensor frame
};

// A 0.40 m box 5 m ahead of a sensor 0.8 m above flat ground.
const BoxScan& box_scan() {
  static const BoxScan scan = [] {
    sim::SceneSpec spec;
    sim::BoxSpec box;
    box.center = {5.0, 0.4};
    box.length = 1.2;
    box.width = 0.8;
    box.height = 0.40;
    spec.boxes.push_back(box);
    const sim::LidarModel lidar = sim::LidarModel::preset("os1-64");
    BoxScan s;
    s.config.sensor = lidar.sensor_model();
    s.config.robot.sensor_height = 0.8;
    s.xyzi = sim::Scanner(sim::Scene(spec), lidar).scan(Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0), 1).xyzi;
    return s;
  }();
  return scan;
}

// The frame of the scan with the sensor at (0, 0, 0.8) + `offset`.
FrameResult detect_at(const Eigen::Vector3d& offset) {
  const BoxScan& scan = box_scan();
  Pipeline pipeline(scan.config);
  return pipeline.process(view(scan.xyzi), Pose::from_xyz_rpy(offset.x(), offset.y(), 0.8 + offset.z(), 0, 0, 0));
}

}  // namespace

TEST(FarFromOrigin, ABoxFarUpOrDownHasTheHeightItHasAtZero) {
  // One scan sees the box's near face and part of its top: one box or two parts of it.
  const std::vector<PositiveObstacle> near = detect_at(Eigen::Vector3d::Zero()).positives;
  ASSERT_FALSE(near.empty());
  for (const PositiveObstacle& box : near) EXPECT_NEAR(box.height, 0.40, 0.03);  // the tolerance at z = 0
  for (const double z : {9e4, 1e6, -1e6, 5e8}) {
    SCOPED_TRACE("z = " + std::to_string(z));
    const std::vector<PositiveObstacle> far = detect_at({0, 0, z}).positives;
    ASSERT_EQ(far.size(), near.size());
    for (std::size_t i = 0; i < far.size(); ++i) {
      // The same to a millimetre: main was 2.6 and 4.4 mm off at 9e4 m and refused 1e6 m.
      EXPECT_NEAR(far[i].height, near[i].height, 1e-3);
      EXPECT_NEAR(far[i].ground_height - z, near[i].ground_height, 1e-3);
      EXPECT_NEAR(far[i].center.z() - z, near[i].center.z(), 1e-3);
      EXPECT_NEAR((far[i].center.head<2>() - near[i].center.head<2>()).norm(), 0.0, 1e-3);
    }
  }
}
