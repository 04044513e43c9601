#pragma once
// The ROS 1 message layer: relief's types to and from sensor_msgs, geometry_msgs, nav_msgs and
// visualization_msgs. Only this pair, bag.cpp and node_main.cpp name ROS types; a ROS 2 port
// swaps them (docs/ros.md) and keeps relief::io's PointCloud2 and pose-track code.
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include "relief/elevation_map.hpp"
#include "relief/io/point_cloud2.hpp"
#include "relief/pipeline.hpp"

namespace relief::ros1 {

io::PointCloud2Layout layout_of(const sensor_msgs::PointCloud2& cloud);
// Seconds since the epoch, as relief's Pose::stamp.
inline double seconds(const ros::Time& stamp) { return stamp.toSec(); }
// "SECONDS.NANOSECONDS", exactly as the message holds the stamp.
std::string stamp_text(const ros::Time& stamp);

// A frame id as tf2 stores it: without the leading '/' of ROS 1's older conventions ("/velodyne"),
// which tf2 strips from the transforms it is given but refuses in a lookup.
inline std::string tf_frame(const std::string& id) { return !id.empty() && id[0] == '/' ? id.substr(1) : id; }

Eigen::Isometry3d to_isometry(const geometry_msgs::Pose& pose);
Eigen::Isometry3d to_isometry(const geometry_msgs::Transform& transform);
geometry_msgs::Pose to_pose_msg(const Eigen::Isometry3d& T);
geometry_msgs::Transform to_transform_msg(const Eigen::Isometry3d& T);
// A PoseWithCovariance's row-major 6x6 (x y z, rotation about x y z: relief's x y z roll pitch
// yaw order). nullopt when every entry is 0, which ROS sources send for "not known".
std::optional<Eigen::Matrix<double, 6, 6>> covariance_of(const boost::array<double, 36>& covariance);
boost::array<double, 36> covariance_msg(const Eigen::Matrix<double, 6, 6>& covariance);

// FLOAT32 x y z and the named extra channels from `values` (channels floats per point).
sensor_msgs::PointCloud2 cloud_msg(const std_msgs::Header& header, const std::vector<std::string>& channels,
                                   const float* values, std::size_t points);
// The map's known cells: x y z at the cell centre (world frame) and the height variance.
sensor_msgs::PointCloud2 map_cloud_msg(const std_msgs::Header& header, const ElevationMap& map);
// DetectionLayers::cost as nav_msgs/OccupancyGrid in the world frame: data[iy * size + ix] is the
// map's cell (ix, iy), the origin its corner (the grid of `relief detect --grid`).
nav_msgs::OccupancyGrid grid_msg(const std_msgs::Header& header, const DetectionLayers& layers, double resolution);
// Boxes as cubes, hole and trench near edges as lines, a text label on each, coloured by
// crossing (red: not crossable, amber: crossable). The first marker deletes the last frame's.
visualization_msgs::MarkerArray markers_msg(const std_msgs::Header& header, const FrameResult& result);

}  // namespace relief::ros1
