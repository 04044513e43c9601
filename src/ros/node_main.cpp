// relief_node: PointCloud2 in, poses from tf, obstacles, the elevation map, the planner grid and
// the detection JSON out (docs/ros.md).
#include <memory>
#include <string>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "cli/json_output.hpp"
#include "relief/io/config_io.hpp"
#include "relief/io/pose_track.hpp"
#include "relief/relief.hpp"
#include "ros/messages.hpp"

namespace relief::ros1 {
namespace {

// A parameter-server value as set_parameter text: numbers with every digit, lists joined by commas.
std::string parameter_text(XmlRpc::XmlRpcValue& value, const std::string& name) {
  char text[32];
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean: return bool(value) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt: return std::to_string(int(value));
    case XmlRpc::XmlRpcValue::TypeDouble: std::snprintf(text, sizeof(text), "%.17g", double(value)); return text;
    case XmlRpc::XmlRpcValue::TypeString: return std::string(value);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string list;
      for (int i = 0; i < value.size(); ++i) list += (i ? "," : "") + parameter_text(value[i], name);
      return list;
    }
    default: throw Error("parameter " + name + ": expected a number, a string, a bool or a list of numbers");
  }
}

// relief's configuration from the private namespace: the keys of `relief config --dump` with '/'
// for '.' (~ground/th_dist), after ~sensor_preset and ~config_file as `detect --sensor/--config`.
Config node_config(ros::NodeHandle& private_nh) {
  Config config;
  std::string preset, file;
  if (private_nh.getParam("sensor_preset", preset)) config.sensor = SensorModel::preset(preset);
  if (private_nh.getParam("config_file", file)) io::load_config(file, config);
  for (const ParameterInfo& parameter : parameter_table()) {
    std::string name = parameter.key;
    for (char& c : name)
      if (c == '.') c = '/';
    XmlRpc::XmlRpcValue value;
    if (private_nh.getParam(name, value)) set_parameter(config, parameter.key, parameter_text(value, "~" + name));
  }
  validate(config);
  return config;
}

class Node {
 public:
  Node(ros::NodeHandle& nh, ros::NodeHandle& private_nh)
      : pipeline_(node_config(private_nh)), listener_(tf_) {
    private_nh.param<std::string>("world_frame", world_frame_, "odom");
    world_frame_ = tf_frame(world_frame_);
    private_nh.param("tf_timeout", tf_timeout_, 0.1);
    int queue = 1;
    private_nh.param("queue_size", queue, 1);
    std::string pose_topic;
    if (private_nh.getParam("pose_topic", pose_topic) && !pose_topic.empty())
      pose_sub_ = nh.subscribe(pose_topic, 100, &Node::on_pose, this);
    markers_pub_ = private_nh.advertise<visualization_msgs::MarkerArray>("markers", 1);
    map_pub_ = private_nh.advertise<sensor_msgs::PointCloud2>("map", 1);
    grid_pub_ = private_nh.advertise<nav_msgs::OccupancyGrid>("grid", 1);
    json_pub_ = private_nh.advertise<std_msgs::String>("detections", 10);
    cloud_sub_ = nh.subscribe("points", std::uint32_t(std::max(1, queue)), &Node::on_cloud, this);
    ROS_INFO("relief_node: clouds on %s, poses from tf %s -> cloud frame%s", cloud_sub_.getTopic().c_str(),
             world_frame_.c_str(), pose_topic.empty() ? "" : (", covariance from " + pose_topic).c_str());
  }

 private:
  void on_pose(const geometry_msgs::PoseWithCovarianceStamped& message) {
    io::StampedPose pose;
    pose.stamp = seconds(message.header.stamp);
    pose.covariance = covariance_of(message.pose.covariance);
    covariances_.add(pose);
    covariances_.drop_before(pose.stamp - kCovarianceMemory);
  }

  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& message) {
    const std::string source = cloud_sub_.getTopic() + "@" + stamp_text(message->header.stamp);
    Pose pose;
    try {
      pose.T_world_sensor = to_isometry(
          tf_.lookupTransform(world_frame_, tf_frame(message->header.frame_id), message->header.stamp,
                              ros::Duration(tf_timeout_))
              .transform);
    } catch (const tf2::TransformException& e) {
      ++skipped_;
      ROS_WARN_THROTTLE(1, "relief_node: cloud %s skipped (%zu so far): %s", source.c_str(), skipped_, e.what());
      return;
    }
    pose.stamp = seconds(message->header.stamp);
    pose.covariance = default_pose_covariance(pipeline_.config().pose);
    if (const auto sample = covariances_.at(pose.stamp, io::kMaxPoseGap); sample && sample->covariance)
      pose.covariance = *sample->covariance;
    FrameResult result;
    try {
      result = pipeline_.process(io::point_cloud2_view(layout_of(*message), scratch_), pose);
    } catch (const Error& e) {
      ROS_ERROR("relief_node: cloud %s: %s", source.c_str(), e.what());
      return;
    }
    for (const std::string& warning : result.warnings) ROS_WARN("relief_node: cloud %s: %s", source.c_str(), warning.c_str());
    std_msgs::Header header;
    header.stamp = message->header.stamp;
    header.frame_id = world_frame_;
    if (markers_pub_.getNumSubscribers()) markers_pub_.publish(markers_msg(header, result));
    if (map_pub_.getNumSubscribers()) map_pub_.publish(map_cloud_msg(header, pipeline_.map()));
    if (grid_pub_.getNumSubscribers())
      grid_pub_.publish(grid_msg(header, pipeline_.layers(), pipeline_.map().resolution()));
    if (json_pub_.getNumSubscribers()) {
      std_msgs::String json;
      json.data = cli::json_text(cli::frame_json(frames_, source, result));
      json_pub_.publish(json);
    }
    ++frames_;
  }

  static constexpr double kCovarianceMemory = 10;  // s of covariance samples kept
  Pipeline pipeline_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  std::string world_frame_;
  double tf_timeout_ = 0.1;
  io::PoseTrack covariances_;
  std::vector<float> scratch_;
  ros::Subscriber cloud_sub_, pose_sub_;
  ros::Publisher markers_pub_, map_pub_, grid_pub_, json_pub_;
  int frames_ = 0;
  std::size_t skipped_ = 0;
};

}  // namespace
}  // namespace relief::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "relief_node");
  ros::NodeHandle nh, private_nh("~");
  try {
    relief::ros1::Node node(nh, private_nh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("relief_node: %s", e.what());
    return 1;
  }
  return 0;
}
