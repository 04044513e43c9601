#pragma once
// ROS 1 bags in and out, behind a header that names no ROS type (the command line includes it).
// docs/ros.md describes the topics, frames and rules.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "relief/io/pose_track.hpp"
#include "relief/point_cloud.hpp"
#include "relief/pose.hpp"

namespace relief::ros1 {

struct BagInput {
  std::filesystem::path bag;
  std::string cloud_topic;  // sensor_msgs/PointCloud2
  // Either a topic of geometry_msgs/PoseStamped, PoseWithCovarianceStamped or nav_msgs/Odometry
  // giving the pose of the cloud's frame (an Odometry whose child_frame_id is another frame is
  // joined to the cloud's through /tf_static) ...
  std::string pose_topic;
  // ... or the world frame to look the cloud's frame_id up in /tf and /tf_static.
  std::string world_frame;
  double max_pose_gap = io::kMaxPoseGap;
};

struct BagFrame {
  std::string source;  // "TOPIC@SECONDS.NANOSECONDS", the cloud message's stamp
  double stamp = 0;    // s
  PointCloudView cloud;  // the message's bytes (or their decoding): valid until the next call
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;  // from a PoseWithCovarianceStamped / Odometry
};

// Reads the poses (or transforms) first, then the clouds one at a time in stamp order. Throws
// relief::Error naming the bag, and the topic and stamp where one is to blame: a file that is not
// a bag or is cut short, a topic that is missing or of another type, a cloud whose frame the
// transforms never reach, a malformed PointCloud2.
class BagReader {
 public:
  explicit BagReader(const BagInput& input);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  // The next cloud that has a pose; false after the last. A cloud without a pose sample within
  // max_pose_gap before and after its stamp is skipped, counted, and described in warnings().
  bool next(BagFrame& frame);
  std::size_t clouds_skipped() const;
  // The warnings since the last call, one sentence each.
  std::vector<std::string> take_warnings();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What `relief simulate --bag` writes: each scan as a PointCloud2 (x y z intensity, FLOAT32) in
// sensor_frame on cloud_topic; /tf world_frame -> base_frame (the reported pose, moved down the
// sensor's z axis by the sensor height) and /tf_static base_frame -> sensor_frame once; and the
// reported sensor pose with its covariance as a PoseWithCovarianceStamped on pose_topic.
struct BagNames {
  std::string cloud_topic = "/points", pose_topic = "/pose";
  std::string world_frame = "map", base_frame = "base_link", sensor_frame = "lidar";
};
// Stamp of the first frame of a simulated bag (s since the epoch; tf2 reads 0 as "latest").
inline constexpr std::uint32_t kSimulatedBagStart = 1'600'000'000;

class BagWriter {
 public:
  // Throws relief::Error naming the file when it cannot be created.
  BagWriter(const std::filesystem::path& path, double sensor_height, const BagNames& names = {});
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;
  // `xyzi`: 4 floats per point, sensor frame. Stamped with reported.stamp + kSimulatedBagStart.
  void write(const std::vector<float>& xyzi, const Pose& reported);
  // Writes the index; the destructor closes too but cannot report a failure.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace relief::ros1
