// relief_node end to end (run by node_test.sh, which starts a ROS master and the node): a
// simulated drive goes out as /tf, /tf_static and PointCloud2 on /points, and what the node
// publishes is checked against the same drive through relief::Pipeline here.
#include <gtest/gtest.h>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "relief/relief.hpp"
#include "relief/sim/sequence.hpp"
#include "ros/bag.hpp"
#include "ros/messages.hpp"

namespace relief::ros1 {
namespace {

constexpr double kSensorHeight = 0.8;
constexpr double kWait = 30;  // s for a reply; the node runs a frame in well under one

// The configuration node_test.sh gives the node as parameters (~map/length, ~ground/th_dist).
Config node_config() {
  Config config;
  set_parameter(config, "map.length", "30");
  set_parameter(config, "ground.th_dist", "0.06");
  return config;
}

template <typename Message>
struct Latest {
  boost::shared_ptr<const Message> message;
  void on(const boost::shared_ptr<const Message>& m) { message = m; }
};

bool wait_for(const std::function<bool()>& done) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kWait);
  while (ros::ok() && !done() && ros::WallTime::now() < end) {
    ros::spinOnce();
    ros::WallDuration(0.005).sleep();
  }
  return done();
}

TEST(Relief_node, PublishesWhatThePipelineFindsInTheSameDrive) {
  ros::NodeHandle nh;
  ros::Publisher points = nh.advertise<sensor_msgs::PointCloud2>("/points", 10);
  ros::Publisher covariances = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/pose", 100);
  tf2_ros::TransformBroadcaster tf;
  tf2_ros::StaticTransformBroadcaster tf_static;
  Latest<std_msgs::String> json;
  Latest<visualization_msgs::MarkerArray> markers;
  Latest<nav_msgs::OccupancyGrid> grid;
  Latest<sensor_msgs::PointCloud2> map;
  ros::Subscriber subs[] = {
      nh.subscribe("/relief_node/detections", 10, &Latest<std_msgs::String>::on, &json),
      nh.subscribe("/relief_node/markers", 10, &Latest<visualization_msgs::MarkerArray>::on, &markers),
      nh.subscribe("/relief_node/grid", 10, &Latest<nav_msgs::OccupancyGrid>::on, &grid),
      nh.subscribe("/relief_node/map", 10, &Latest<sensor_msgs::PointCloud2>::on, &map)};
  ASSERT_TRUE(wait_for([&] {
    bool all = points.getNumSubscribers() > 0 && covariances.getNumSubscribers() > 0;
    for (const ros::Subscriber& s : subs) all = all && s.getNumPublishers() > 0;
    return all;
  })) << "relief_node did not connect";

  geometry_msgs::TransformStamped mount;
  mount.header.stamp = ros::Time(kSimulatedBagStart);
  mount.header.frame_id = "base_link";
  mount.child_frame_id = "lidar";
  mount.transform = to_transform_msg(Eigen::Isometry3d(Eigen::Translation3d(0, 0, kSensorHeight)));
  tf_static.sendTransform(mount);

  sim::SimulateOptions options;
  options.scene = "regular";
  options.seed = 3;
  options.trajectory.frames = 8;
  options.trajectory.speed = 2;
  options.trajectory.sensor_height = kSensorHeight;
  Pipeline pipeline(node_config());

  // Each frame's covariance on ~pose_topic (node_test.sh gives /pose), all of them first: the node
  // reads its topics in the order their messages arrive, which across two connections is not the
  // order they were sent in. 5 cm and 0.5 degrees: the map's variances show which one was used.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  covariance.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.05 * 0.05, 7.6e-5, 7.6e-5, 7.6e-5;
  const sim::Trajectory drive = sim::make_trajectory(sim::Scene::preset(options.scene, options.seed), options.trajectory);
  for (const Pose& reported : drive.poses) {
    geometry_msgs::PoseWithCovarianceStamped message;
    message.header.stamp = ros::Time(kSimulatedBagStart) + ros::Duration(reported.stamp);
    message.header.frame_id = "map";
    message.pose.pose = to_pose_msg(reported.T_world_sensor);
    message.pose.covariance = covariance_msg(covariance);
    covariances.publish(message);
  }
  ros::WallDuration(0.5).sleep();

  int frame = 0;
  sim::simulate_frames(options, [&](const sim::Scan& scan, const Pose& reported, const Eigen::Isometry3d&) {
    const ros::Time stamp = ros::Time(kSimulatedBagStart) + ros::Duration(reported.stamp);
    geometry_msgs::TransformStamped base;
    base.header.stamp = stamp;
    base.header.frame_id = "map";
    base.child_frame_id = "base_link";
    base.transform = to_transform_msg(reported.T_world_sensor * Eigen::Translation3d(0, 0, -kSensorHeight));
    tf.sendTransform(base);
    std_msgs::Header header;
    header.stamp = stamp;
    header.frame_id = "lidar";
    json.message.reset();
    points.publish(cloud_msg(header, {"x", "y", "z", "intensity"}, scan.xyzi.data(), scan.size()));
    ASSERT_TRUE(wait_for([&] { return json.message != nullptr; })) << "no detections for frame " << frame;

    Pose pose = reported;
    pose.stamp = stamp.toSec();
    pose.covariance = covariance;
    const FrameResult expected = pipeline.process(scan.view(), pose);
    const nlohmann::json got = nlohmann::json::parse(json.message->data);
    EXPECT_EQ(got["index"], frame);
    EXPECT_EQ(got["source"], "/points@" + stamp_text(stamp));
    std::vector<nlohmann::json> boxes;
    for (const nlohmann::json& o : got["obstacles"])
      if (o["type"] == "positive") boxes.push_back(o);
    EXPECT_EQ(got["obstacles"].size(), expected.positives.size() + expected.negatives.size() + expected.trenches.size());
    ASSERT_EQ(boxes.size(), expected.positives.size()) << "frame " << frame;
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      EXPECT_NEAR(boxes[k]["length"].get<double>(), expected.positives[k].length, 1e-4);
      EXPECT_NEAR(boxes[k]["height"].get<double>(), expected.positives[k].height, 1e-4);
    }
    ++frame;
  });
  EXPECT_EQ(frame, 8);

  // The last frame's markers, grid and map, against the pipeline's.
  ASSERT_TRUE(wait_for([&] { return markers.message && grid.message && map.message; }));
  std::size_t cubes = 0;
  for (const visualization_msgs::Marker& m : markers.message->markers)
    cubes += m.type == visualization_msgs::Marker::CUBE;
  EXPECT_GE(cubes, 2u);
  EXPECT_EQ(markers.message->markers.front().action, visualization_msgs::Marker::DELETEALL);
  EXPECT_EQ(markers.message->markers.front().header.frame_id, "map");
  EXPECT_EQ(grid.message->header.frame_id, "map");
  EXPECT_EQ(int(grid.message->info.width), pipeline.layers().size);
  EXPECT_NEAR(grid.message->info.resolution, pipeline.map().resolution(), 1e-6);
  // The pose through tf rounds differently from the drive's own: a cell or two may differ.
  const std::vector<std::int8_t>& cost = pipeline.layers().cost;
  ASSERT_EQ(grid.message->data.size(), cost.size());
  std::size_t lethal = 0, differ = 0;
  for (std::size_t i = 0; i < cost.size(); ++i) {
    lethal += grid.message->data[i] == 100;
    differ += grid.message->data[i] != cost[i];
  }
  EXPECT_GT(lethal, 20u);
  EXPECT_LE(differ, cost.size() / 1000) << differ << " of " << cost.size() << " cells differ";
  std::size_t known = 0;
  for (int iy = 0; iy < pipeline.map().size(); ++iy)
    for (int ix = 0; ix < pipeline.map().size(); ++ix) known += pipeline.map().is_known(ix, iy);
  EXPECT_EQ(std::size_t(map.message->width), known);
  EXPECT_EQ(map.message->fields.size(), 4u);
  EXPECT_EQ(map.message->fields[3].name, "variance");
  // The variances the pipeline has with the topic's covariance, not those of a pose without one
  // (pose.position_sigma 0: 13 times smaller in sum on this drive).
  double node_sum = 0, pipeline_sum = 0;
  const std::vector<float> values(reinterpret_cast<const float*>(map.message->data.data()),
                                  reinterpret_cast<const float*>(map.message->data.data() + map.message->data.size()));
  for (std::size_t k = 3; k < values.size(); k += 4) node_sum += values[k];
  for (int iy = 0; iy < pipeline.map().size(); ++iy)
    for (int ix = 0; ix < pipeline.map().size(); ++ix)
      if (pipeline.map().is_known(ix, iy)) pipeline_sum += pipeline.map().at(Layer::variance, ix, iy);
  EXPECT_NEAR(node_sum, pipeline_sum, 1e-3 * pipeline_sum);
}

}  // namespace
}  // namespace relief::ros1

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "relief_node_check");
  return RUN_ALL_TESTS();
}
