// Bags in and out (src/ros/bag.hpp): what `relief simulate --bag` writes reads back as the drive
// it came from; tf chains, interpolation and gaps; every kind of bad bag named.
#include <gtest/gtest.h>

#include <fstream>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include "io/io_test_support.hpp"
#include "relief/relief.hpp"
#include "relief/sim/sequence.hpp"
#include "ros/bag.hpp"
#include "ros/messages.hpp"

namespace relief::ros1 {
namespace {

using io::test::ScratchDir;
using io::test::throws_error;

struct Drive {
  std::vector<sim::Scan> scans;
  std::vector<Pose> poses;
};

// A short simulated drive written to `path` as `relief simulate --bag` writes it.
Drive write_drive(const std::filesystem::path& path, int frames, double position_sigma = 0) {
  sim::SimulateOptions options;
  options.scene = "regular";
  options.seed = 3;
  options.trajectory.frames = frames;
  options.trajectory.speed = 2;
  options.trajectory.position_sigma = position_sigma;
  options.trajectory.noise_seed = 5;
  Drive drive;
  BagWriter bag(path, options.trajectory.sensor_height);
  sim::simulate_frames(options, [&](const sim::Scan& scan, const Pose& reported, const Eigen::Isometry3d&) {
    bag.write(scan.xyzi, reported);
    drive.scans.push_back(scan);
    drive.poses.push_back(reported);
  });
  bag.close();
  return drive;
}

std::vector<BagFrame> read_all(BagReader& reader) {
  std::vector<BagFrame> frames;
  BagFrame frame;
  while (reader.next(frame)) frames.push_back(frame);  // their poses: a cloud view lasts until the next call
  return frames;
}

TEST(Bag, ASimulatedDriveReadsBackThroughTfAndThroughThePoseTopic) {
  ScratchDir dir;
  const Drive drive = write_drive(dir / "drive.bag", 4, 0.02);
  for (const bool tf : {true, false}) {
    BagReader reader({dir / "drive.bag", "/points", tf ? "" : "/pose", tf ? "map" : ""});
    BagFrame frame;
    for (std::size_t i = 0; i < drive.scans.size(); ++i) {
      ASSERT_TRUE(reader.next(frame)) << i;
      EXPECT_NEAR(frame.stamp, kSimulatedBagStart + 0.1 * double(i), 1e-6);
      EXPECT_EQ(frame.source, "/points@160000000" + std::to_string(i / 10) + "." + std::to_string(i % 10) + "00000000");
      EXPECT_LT((frame.T_world_sensor.matrix() - drive.poses[i].T_world_sensor.matrix()).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_EQ(frame.cloud.size(), drive.scans[i].size());
      for (std::size_t p = 0; p < frame.cloud.size(); p += 97)
        EXPECT_EQ(frame.cloud[p], drive.scans[i].view()[p]) << "point " << p;
      // The pose topic carries the covariance; /tf has none.
      ASSERT_EQ(frame.covariance.has_value(), !tf);
      if (!tf) {
        EXPECT_TRUE(frame.covariance->isApprox(drive.poses[i].covariance));
      }
    }
    EXPECT_FALSE(reader.next(frame));
    EXPECT_EQ(reader.clouds_skipped(), 0u);
  }
}

TEST(Bag, DetectsWhatTheSameDriveGivesFrameByFrame) {
  ScratchDir dir;
  const Drive drive = write_drive(dir / "drive.bag", 10);
  Pipeline direct{Config{}}, from_bag{Config{}};
  BagReader reader({dir / "drive.bag", "/points", "", "map"});
  BagFrame frame;
  FrameResult a, b;
  for (std::size_t i = 0; i < drive.scans.size(); ++i) {
    ASSERT_TRUE(reader.next(frame));
    Pose pose = drive.poses[i];
    pose.covariance = default_pose_covariance(Config{}.pose);
    a = direct.process(drive.scans[i].view(), pose);
    pose.T_world_sensor = frame.T_world_sensor;
    pose.stamp = frame.stamp;
    b = from_bag.process(frame.cloud, pose);
    ASSERT_EQ(a.positives.size(), b.positives.size()) << "frame " << i;
    ASSERT_EQ(a.negatives.size(), b.negatives.size()) << "frame " << i;
    ASSERT_EQ(a.trenches.size(), b.trenches.size()) << "frame " << i;
    for (std::size_t k = 0; k < a.positives.size(); ++k) {
      EXPECT_NEAR(a.positives[k].length, b.positives[k].length, 1e-4);
      EXPECT_NEAR(a.positives[k].height, b.positives[k].height, 1e-4);
      EXPECT_LT((a.positives[k].center - b.positives[k].center).norm(), 1e-4);
    }
  }
  EXPECT_GE(a.positives.size(), 2u);  // the drive sees the scene's boxes
}

// A bag made here message by message.
class HandMadeBag {
 public:
  explicit HandMadeBag(const std::filesystem::path& path) { bag_.open(path.string(), rosbag::bagmode::Write); }
  void transform(double stamp, const std::string& parent, const std::string& child, const Eigen::Isometry3d& T,
                 bool is_static = false) {
    tf2_msgs::TFMessage message;
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time(stamp);
    t.header.frame_id = parent;
    t.child_frame_id = child;
    t.transform = to_transform_msg(T);
    message.transforms.push_back(t);
    bag_.write(is_static ? "/tf_static" : "/tf", ros::Time(stamp), message);
  }
  void cloud(double stamp, const std::string& frame, const std::string& topic = "/points",
             std::vector<std::string> fields = {"x", "y", "z"}) {
    std_msgs::Header header;
    header.stamp = ros::Time(stamp);
    header.frame_id = frame;
    const std::vector<float> xyz = {1, 0, 0, 0, 1, 0, 0, 0, 1, 2, 2, 0};
    bag_.write(topic, ros::Time(stamp), cloud_msg(header, fields, xyz.data(), 4));
  }
  template <typename Message>
  void write(const std::string& topic, double stamp, const Message& message) {
    bag_.write(topic, ros::Time(stamp), message);
  }
  void close() { bag_.close(); }

 private:
  rosbag::Bag bag_;
};

Eigen::Isometry3d xyz_yaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

TEST(Bag, TfChainsAreJoinedAndInterpolatedAndGapsAreSkipped) {
  ScratchDir dir;
  HandMadeBag bag(dir / "tf.bag");
  bag.transform(10.0, "map", "odom", xyz_yaw(100, 0, 0, 0), true);
  bag.transform(10.0, "base_link", "lidar", xyz_yaw(0, 0, 1, 0), true);
  bag.transform(10.0, "odom", "base_link", xyz_yaw(0, 0, 0, 0));
  bag.transform(10.1, "odom", "base_link", xyz_yaw(1, 0, 0, 0.2));
  bag.cloud(10.05, "lidar");  // half-way: x 100.5, yaw 0.1
  bag.cloud(10.3, "lidar");   // after the last transform before the gap
  bag.transform(11.0, "odom", "base_link", xyz_yaw(2, 0, 0, 0.2));
  bag.transform(11.5, "odom", "base_link", xyz_yaw(3, 0, 0, 0.2));
  bag.cloud(11.25, "lidar");  // tf2 would interpolate across the 0.5 s gap; relief does not
  bag.cloud(11.5, "/lidar");  // on a sample; a frame id in ROS 1's old style
  bag.close();

  BagReader reader({dir / "tf.bag", "/points", "", "/map"});
  const std::vector<BagFrame> frames = read_all(reader);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].T_world_sensor.isApprox(xyz_yaw(100.5, 0, 1, 0.1), 1e-9))
      << frames[0].T_world_sensor.matrix();
  EXPECT_TRUE(frames[1].T_world_sensor.isApprox(xyz_yaw(103, 0, 1, 0.2), 1e-9));
  EXPECT_EQ(reader.clouds_skipped(), 2u);
  const std::vector<std::string> warnings = reader.take_warnings();
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("/points@10.300000000: skipped"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("/points@11.250000000: skipped, no /tf transform of 'base_link' within 0.1 s"),
            std::string::npos)
      << warnings[1];
}

TEST(Bag, AnOdometryOfTheBaseIsJoinedToTheCloudFrameThroughTfStatic) {
  ScratchDir dir;
  HandMadeBag bag(dir / "odom.bag");
  bag.transform(5.0, "base_link", "lidar", xyz_yaw(0.5, 0, 1.5, 0), true);
  for (double t : {5.0, 5.1}) {
    nav_msgs::Odometry odom;
    odom.header.stamp = ros::Time(t);
    odom.header.frame_id = "odom";
    odom.child_frame_id = "base_link";
    odom.pose.pose = to_pose_msg(xyz_yaw(10 * (t - 5), 0, 0, 0));
    odom.pose.covariance[0] = odom.pose.covariance[7] = 0.04;
    bag.write("/odom", t, odom);
  }
  bag.cloud(5.05, "lidar");
  bag.close();
  BagReader reader({dir / "odom.bag", "/points", "/odom", ""});
  const std::vector<BagFrame> frames = read_all(reader);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_TRUE(frames[0].T_world_sensor.isApprox(xyz_yaw(1.0, 0, 1.5, 0), 1e-9)) << frames[0].T_world_sensor.matrix();
  ASSERT_TRUE(frames[0].covariance);
  EXPECT_DOUBLE_EQ((*frames[0].covariance)(1, 1), 0.04);
}

TEST(Bag, BadBagsEndWithOneMessageNamingTheTopicAndStamp) {
  ScratchDir dir;
  HandMadeBag good(dir / "good.bag");
  good.transform(1.0, "map", "lidar", xyz_yaw(0, 0, 1, 0));
  good.transform(1.2, "map", "lidar", xyz_yaw(0, 0, 1, 0));
  good.cloud(1.1, "lidar");
  good.cloud(1.15, "camera");  // a frame no transform reaches
  good.cloud(1.2, "lidar", "/flat", {"x", "y", "intensity"});
  good.close();

  const auto reading = [](const BagInput& input) {
    return [input] {
      BagReader reader(input);
      BagFrame frame;
      while (reader.next(frame)) {
      }
    };
  };
  const std::filesystem::path bag = dir / "good.bag";
  EXPECT_TRUE(throws_error(reading({bag, "/points", "", "map"}),
                           {"good.bag", "/points@1.150000000", "no transform from 'map' to the cloud's frame 'camera'"}));
  EXPECT_TRUE(throws_error(reading({bag, "/flat", "", "map"}), {"/flat@1.200000000", "no field 'z'"}));
  EXPECT_TRUE(throws_error(reading({bag, "/velodyne_points", "", "map"}),
                           {"no topic '/velodyne_points'", "/points (sensor_msgs/PointCloud2)"}));
  EXPECT_TRUE(throws_error(reading({bag, "/points", "/points", ""}),
                           {"topic '/points' is sensor_msgs/PointCloud2", "nav_msgs/Odometry", "--pose-topic"}));
  EXPECT_TRUE(throws_error(reading({bag, "/tf", "", "map"}), {"topic '/tf' is tf2_msgs/TFMessage", "--cloud-topic"}));
  EXPECT_TRUE(throws_error(reading({bag, "/points", "", ""}), {"either a pose topic", "or a world frame"}));

  HandMadeBag no_tf(dir / "no_tf.bag");
  no_tf.cloud(1.0, "lidar");
  no_tf.close();
  EXPECT_TRUE(throws_error(reading({dir / "no_tf.bag", "/points", "", "map"}), {"no /tf or /tf_static"}));

  // Cut short, as a recording killed before it wrote its index; and not a bag at all.
  std::ifstream in(bag, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  io::test::write_bytes(dir / "cut.bag", bytes.substr(0, bytes.size() / 2));
  EXPECT_TRUE(throws_error(reading({dir / "cut.bag", "/points", "", "map"}), {"cut.bag"}));
  io::test::write_bytes(dir / "text.bag", "not a bag\n");
  EXPECT_TRUE(throws_error(reading({dir / "text.bag", "/points", "", "map"}), {"text.bag", "cannot be read"}));
  EXPECT_TRUE(throws_error(reading({dir / "missing.bag", "/points", "", "map"}), {"missing.bag", "cannot be read"}));
}

}  // namespace
}  // namespace relief::ros1
