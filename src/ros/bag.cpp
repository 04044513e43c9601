// ROS 1 bags in and out through librosbag and tf2 (src/ros/bag.hpp).
#include "ros/bag.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include "relief/error.hpp"
#include "relief/io/pose_track.hpp"
#include "ros/messages.hpp"

namespace relief::ros1 {

namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
constexpr const char* kTfType = "tf2_msgs/TFMessage";
const std::vector<std::string> kPoseTypes = {"geometry_msgs/PoseStamped", "geometry_msgs/PoseWithCovarianceStamped",
                                             "nav_msgs/Odometry"};

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

}  // namespace

struct BagReader::Impl {
  BagInput input;
  std::string name;  // "bag 'FILE'", for messages
  rosbag::Bag bag;
  std::map<std::string, std::vector<std::string>> topic_types;
  io::PoseTrack poses;
  std::string pose_child_frame;  // an Odometry's child_frame_id
  std::unique_ptr<tf2::BufferCore> transforms = std::make_unique<tf2::BufferCore>();
  std::map<std::string, std::vector<double>> dynamic_stamps;  // child frame -> /tf stamps, sorted
  std::unique_ptr<rosbag::View> clouds;
  rosbag::View::iterator cloud;
  sensor_msgs::PointCloud2ConstPtr message;
  std::vector<float> scratch;
  std::size_t skipped = 0;
  std::vector<std::string> warnings;

  // The topic's type, checked against `allowed`.
  void require(const std::string& topic, const std::vector<std::string>& allowed, const char* option) {
    const auto it = topic_types.find(topic);
    if (it == topic_types.end()) {
      std::vector<std::string> topics;
      for (const auto& [t, types] : topic_types) topics.push_back(t + " (" + joined(types) + ")");
      throw Error(name + ": no topic '" + topic + "' for " + option + "; the bag has " +
                  (topics.empty() ? std::string("no topics") : joined(topics)));
    }
    for (const std::string& type : it->second)
      if (std::find(allowed.begin(), allowed.end(), type) == allowed.end())
        throw Error(name + ": topic '" + topic + "' is " + type + ", not " + joined(allowed) + " (" + option + ")");
  }

  void load_transforms(bool needed) {
    std::vector<std::string> topics;
    for (const char* topic : {"/tf", "/tf_static"})
      if (topic_types.count(topic)) {
        require(topic, {kTfType}, "--tf");
        topics.push_back(topic);
      }
    if (topics.empty()) {
      if (needed) throw Error(name + ": no /tf or /tf_static topic to look frames up in (--tf)");
      return;
    }
    rosbag::View view(bag, rosbag::TopicQuery(topics));
    // The whole bag must stay in the cache: tf2 forgets transforms older than its cache time.
    transforms = std::make_unique<tf2::BufferCore>(view.getEndTime() - view.getBeginTime() + ros::Duration(10));
    for (const rosbag::MessageInstance& m : view) {
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;
      const bool is_static = m.getTopic() == "/tf_static";
      for (const geometry_msgs::TransformStamped& t : tf->transforms) {
        transforms->setTransform(t, "bag", is_static);
        if (!is_static) dynamic_stamps[tf_frame(t.child_frame_id)].push_back(seconds(t.header.stamp));
      }
    }
    for (auto& [frame, stamps] : dynamic_stamps) std::sort(stamps.begin(), stamps.end());
  }

  void load_poses() {
    require(input.pose_topic, kPoseTypes, "--pose-topic");
    rosbag::View view(bag, rosbag::TopicQuery(input.pose_topic));
    for (const rosbag::MessageInstance& m : view) {
      io::StampedPose pose;
      if (const auto p = m.instantiate<geometry_msgs::PoseStamped>()) {
        pose.stamp = seconds(p->header.stamp);
        pose.T_world_sensor = to_isometry(p->pose);
      } else if (const auto p = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>()) {
        pose.stamp = seconds(p->header.stamp);
        pose.T_world_sensor = to_isometry(p->pose.pose);
        pose.covariance = covariance_of(p->pose.covariance);
      } else if (const auto p = m.instantiate<nav_msgs::Odometry>()) {
        pose.stamp = seconds(p->header.stamp);
        pose.T_world_sensor = to_isometry(p->pose.pose);
        pose.covariance = covariance_of(p->pose.covariance);
        pose_child_frame = tf_frame(p->child_frame_id);
      } else {
        continue;
      }
      poses.add(pose);
    }
  }

  // The pose of `frame` at `stamp`, or nullopt (with the reason in `why`) when no sample lies
  // within max_pose_gap on each side. Throws when the transforms never connect the frames.
  std::optional<io::StampedPose> pose_at(const std::string& frame, const ros::Time& stamp, const std::string& where,
                                         std::string& why) {
    const double t = seconds(stamp);
    char gap[32];
    std::snprintf(gap, sizeof(gap), "%g s", input.max_pose_gap);
    if (!input.pose_topic.empty()) {
      std::optional<io::StampedPose> pose = poses.at(t, input.max_pose_gap);
      if (!pose) {
        why = "no pose on " + input.pose_topic + " within " + gap + " before and after it";
        return pose;
      }
      if (!pose_child_frame.empty() && pose_child_frame != frame) {
        try {
          const auto link = transforms->lookupTransform(pose_child_frame, frame, ros::Time(0));
          pose->T_world_sensor = pose->T_world_sensor * to_isometry(link.transform);
        } catch (const tf2::TransformException& e) {
          throw Error(where + ": the poses on " + input.pose_topic + " are of frame '" + pose_child_frame +
                      "', the cloud is in '" + frame + "', and /tf_static does not join them: " + e.what());
        }
      }
      return pose;
    }
    io::StampedPose pose;
    pose.stamp = t;
    try {
      pose.T_world_sensor = to_isometry(transforms->lookupTransform(input.world_frame, frame, stamp).transform);
    } catch (const tf2::ExtrapolationException&) {
      why = "no transform from '" + input.world_frame + "' to '" + frame + "' around its stamp in /tf";
      return std::nullopt;
    } catch (const tf2::TransformException& e) {
      throw Error(where + ": no transform from '" + input.world_frame + "' to the cloud's frame '" + frame +
                  "' in /tf and /tf_static: " + e.what());
    }
    std::vector<std::string> chain;
    transforms->_chainAsVector(input.world_frame, stamp, frame, stamp, input.world_frame, chain);
    for (const std::string& link : chain) {
      const auto stamps = dynamic_stamps.find(link);
      if (link == input.world_frame || stamps == dynamic_stamps.end()) continue;
      if (!io::bracketed(stamps->second, t, input.max_pose_gap)) {
        why = "no /tf transform of '" + link + "' within " + gap + " before and after it";
        return std::nullopt;
      }
    }
    return pose;
  }
};

BagReader::BagReader(const BagInput& input) : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.input = input;
  impl.input.world_frame = tf_frame(input.world_frame);
  impl.name = "bag '" + input.bag.string() + "'";
  if (input.cloud_topic.empty()) throw Error(impl.name + ": give the cloud topic (--cloud-topic)");
  if (input.pose_topic.empty() == input.world_frame.empty())
    throw Error(impl.name + ": give either a pose topic (--pose-topic) or a world frame (--tf), not both or neither");
  if (!(input.max_pose_gap >= 0)) throw Error(impl.name + ": the largest pose gap must be 0 s or more");
  try {
    impl.bag.open(input.bag.string(), rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw Error(impl.name + ": cannot be read as a ROS 1 bag (" + e.what() +
                "); a recording cut short has no index, which `rosbag reindex` writes");
  }
  try {
    rosbag::View all(impl.bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      auto& types = impl.topic_types[c->topic];
      if (std::find(types.begin(), types.end(), c->datatype) == types.end()) types.push_back(c->datatype);
    }
    impl.require(input.cloud_topic, {kCloudType}, "--cloud-topic");
    impl.load_transforms(!input.world_frame.empty());
    if (!input.pose_topic.empty()) impl.load_poses();
    impl.clouds = std::make_unique<rosbag::View>(impl.bag, rosbag::TopicQuery(input.cloud_topic));
    impl.cloud = impl.clouds->begin();
  } catch (const rosbag::BagException& e) {
    throw Error(impl.name + ": cannot be read: " + e.what());
  }
}

BagReader::~BagReader() = default;

bool BagReader::next(BagFrame& frame) {
  Impl& impl = *impl_;
  std::string where = impl.name + ", " + impl.input.cloud_topic;
  try {
    for (; impl.cloud != impl.clouds->end(); ++impl.cloud) {
      impl.message = impl.cloud->instantiate<sensor_msgs::PointCloud2>();
      if (!impl.message) throw Error(where + ": a message that is not a sensor_msgs/PointCloud2");
      // A driver that leaves the stamp 0 gets the time the bag recorded it at (tf2 reads 0 as "latest").
      const ros::Time stamp = impl.message->header.stamp.isZero() ? impl.cloud->getTime() : impl.message->header.stamp;
      frame.source = impl.input.cloud_topic + "@" + stamp_text(stamp);
      where = impl.name + ", " + frame.source;
      std::string why;
      const std::optional<io::StampedPose> pose = impl.pose_at(tf_frame(impl.message->header.frame_id), stamp, where, why);
      if (!pose) {
        ++impl.skipped;
        impl.warnings.push_back(frame.source + ": skipped, " + why);
        continue;
      }
      try {
        frame.cloud = io::point_cloud2_view(layout_of(*impl.message), impl.scratch);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
      frame.stamp = seconds(stamp);
      frame.T_world_sensor = pose->T_world_sensor;
      frame.covariance = pose->covariance;
      ++impl.cloud;
      return true;
    }
  } catch (const rosbag::BagException& e) {
    throw Error(where + ": cannot be read: " + e.what());
  }
  return false;
}

std::size_t BagReader::clouds_skipped() const { return impl_->skipped; }

std::vector<std::string> BagReader::take_warnings() { return std::exchange(impl_->warnings, {}); }

struct BagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  double sensor_height = 0;
  BagNames names;
  std::uint32_t seq = 0;
  bool open = false;

  template <typename Message>
  void write(const std::string& topic, const ros::Time& stamp, const Message& message, bool latched = false) {
    try {
      if (latched) {
        // A connection header given to write() replaces rosbag's own, so it names the type too.
        auto header = boost::make_shared<ros::M_string>();
        (*header)["type"] = ros::message_traits::datatype<Message>();
        (*header)["md5sum"] = ros::message_traits::md5sum<Message>();
        (*header)["message_definition"] = ros::message_traits::definition<Message>();
        (*header)["callerid"] = "/relief_simulate";
        (*header)["latching"] = "1";
        bag.write(topic, stamp, message, header);
      } else {
        bag.write(topic, stamp, message);
      }
    } catch (const rosbag::BagException& e) {
      throw Error("bag '" + path + "': write error: " + e.what());
    }
  }
};

BagWriter::BagWriter(const std::filesystem::path& path, double sensor_height, const BagNames& names)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path.string();
  impl_->sensor_height = sensor_height;
  impl_->names = names;
  try {
    impl_->bag.open(impl_->path, rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw Error("bag '" + impl_->path + "': cannot be created: " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (const Error&) {
  }
}

void BagWriter::write(const std::vector<float>& xyzi, const Pose& reported) {
  Impl& impl = *impl_;
  if (!impl.open) throw Error("bag '" + impl.path + "': written after close()");
  const ros::Time stamp = ros::Time(kSimulatedBagStart, 0) + ros::Duration(reported.stamp);
  const Eigen::Isometry3d T_base_sensor(Eigen::Translation3d(0, 0, impl.sensor_height));
  if (impl.seq == 0) {
    tf2_msgs::TFMessage fixed;
    geometry_msgs::TransformStamped link;
    link.header.stamp = stamp;
    link.header.frame_id = impl.names.base_frame;
    link.child_frame_id = impl.names.sensor_frame;
    link.transform = to_transform_msg(T_base_sensor);
    fixed.transforms.push_back(link);
    impl.write("/tf_static", stamp, fixed, true);
  }
  tf2_msgs::TFMessage moving;
  geometry_msgs::TransformStamped base;
  base.header.stamp = stamp;
  base.header.frame_id = impl.names.world_frame;
  base.child_frame_id = impl.names.base_frame;
  base.transform = to_transform_msg(reported.T_world_sensor * T_base_sensor.inverse());
  moving.transforms.push_back(base);
  impl.write("/tf", stamp, moving);

  geometry_msgs::PoseWithCovarianceStamped pose;
  pose.header.stamp = stamp;
  pose.header.seq = impl.seq;
  pose.header.frame_id = impl.names.world_frame;
  pose.pose.pose = to_pose_msg(reported.T_world_sensor);
  pose.pose.covariance = covariance_msg(reported.covariance);
  impl.write(impl.names.pose_topic, stamp, pose);

  std_msgs::Header header;
  header.stamp = stamp;
  header.seq = impl.seq++;
  header.frame_id = impl.names.sensor_frame;
  impl.write(impl.names.cloud_topic, stamp, cloud_msg(header, {"x", "y", "z", "intensity"}, xyzi.data(), xyzi.size() / 4));
}

void BagWriter::close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    throw Error("bag '" + impl_->path + "': write error: " + e.what());
  }
}

}  // namespace relief::ros1
