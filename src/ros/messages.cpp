// relief's types to and from ROS 1 messages (src/ros/messages.hpp).
#include "ros/messages.hpp"

#include <cstdio>
#include <cstring>


namespace relief::ros1 {

io::PointCloud2Layout layout_of(const sensor_msgs::PointCloud2& cloud) {
  io::PointCloud2Layout layout;
  layout.height = cloud.height;
  layout.width = cloud.width;
  for (const sensor_msgs::PointField& field : cloud.fields)
    layout.fields.push_back({field.name, field.offset, field.datatype, field.count});
  layout.is_bigendian = cloud.is_bigendian;
  layout.point_step = cloud.point_step;
  layout.row_step = cloud.row_step;
  layout.data = cloud.data.data();
  layout.data_size = cloud.data.size();
  return layout;
}

std::string stamp_text(const ros::Time& stamp) {
  char text[32];
  std::snprintf(text, sizeof(text), "%u.%09u", stamp.sec, stamp.nsec);
  return text;
}

Eigen::Isometry3d to_isometry(const geometry_msgs::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  const auto& q = pose.orientation;
  T.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  return T;
}

Eigen::Isometry3d to_isometry(const geometry_msgs::Transform& transform) {
  geometry_msgs::Pose pose;
  pose.position.x = transform.translation.x, pose.position.y = transform.translation.y;
  pose.position.z = transform.translation.z;
  pose.orientation = transform.rotation;
  return to_isometry(pose);
}

geometry_msgs::Pose to_pose_msg(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose pose;
  pose.position.x = T.translation().x(), pose.position.y = T.translation().y(), pose.position.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  pose.orientation.w = q.w(), pose.orientation.x = q.x(), pose.orientation.y = q.y(), pose.orientation.z = q.z();
  return pose;
}

geometry_msgs::Transform to_transform_msg(const Eigen::Isometry3d& T) {
  const geometry_msgs::Pose pose = to_pose_msg(T);
  geometry_msgs::Transform transform;
  transform.translation.x = pose.position.x, transform.translation.y = pose.position.y;
  transform.translation.z = pose.position.z;
  transform.rotation = pose.orientation;
  return transform;
}

std::optional<Eigen::Matrix<double, 6, 6>> covariance_of(const boost::array<double, 36>& covariance) {
  Eigen::Matrix<double, 6, 6> m;
  bool all_zero = true;
  for (int i = 0; i < 36; ++i) {
    m(i / 6, i % 6) = covariance[std::size_t(i)];
    all_zero = all_zero && covariance[std::size_t(i)] == 0;
  }
  if (all_zero) return std::nullopt;
  return m;
}

boost::array<double, 36> covariance_msg(const Eigen::Matrix<double, 6, 6>& covariance) {
  boost::array<double, 36> out;
  for (int i = 0; i < 36; ++i) out[std::size_t(i)] = covariance(i / 6, i % 6);
  return out;
}

sensor_msgs::PointCloud2 cloud_msg(const std_msgs::Header& header, const std::vector<std::string>& channels,
                                   const float* values, std::size_t points) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  cloud.height = 1;
  cloud.width = std::uint32_t(points);
  for (std::size_t c = 0; c < channels.size(); ++c) {
    sensor_msgs::PointField field;
    field.name = channels[c];
    field.offset = std::uint32_t(4 * c);
    field.datatype = sensor_msgs::PointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
  }
  cloud.is_bigendian = false;
  cloud.point_step = std::uint32_t(4 * channels.size());
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(std::size_t(cloud.row_step));
  if (points) std::memcpy(cloud.data.data(), values, cloud.data.size());
  return cloud;
}

sensor_msgs::PointCloud2 map_cloud_msg(const std_msgs::Header& header, const ElevationMap& map) {
  std::vector<float> values;
  for (int iy = 0; iy < map.size(); ++iy)
    for (int ix = 0; ix < map.size(); ++ix) {
      if (!map.is_known(ix, iy)) continue;
      const Eigen::Vector2d xy = map.position_of(ix, iy);
      values.insert(values.end(), {float(xy.x()), float(xy.y()),
                                   float(map.height_origin() + map.at(Layer::height, ix, iy)),
                                   map.at(Layer::variance, ix, iy)});
    }
  return cloud_msg(header, {"x", "y", "z", "variance"}, values.data(), values.size() / 4);
}

nav_msgs::OccupancyGrid grid_msg(const std_msgs::Header& header, const DetectionLayers& layers, double resolution) {
  nav_msgs::OccupancyGrid grid;
  grid.header = header;
  grid.info.map_load_time = header.stamp;
  grid.info.resolution = float(resolution);
  grid.info.width = grid.info.height = std::uint32_t(layers.size);
  grid.info.origin.position.x = layers.origin_index.x() * resolution;
  grid.info.origin.position.y = layers.origin_index.y() * resolution;
  grid.info.origin.orientation.w = 1;
  grid.data.assign(layers.cost.begin(), layers.cost.end());
  return grid;
}

namespace {

std_msgs::ColorRGBA colour(const Crossing& crossing) {
  std_msgs::ColorRGBA c;
  c.r = 1, c.g = crossing.crossable ? 0.75f : 0.1f, c.b = 0.1f, c.a = 0.8f;
  return c;
}

geometry_msgs::Point point(double x, double y, double z) {
  geometry_msgs::Point p;
  p.x = x, p.y = y, p.z = z;
  return p;
}

char* format(char* buffer, std::size_t size, const char* pattern, double a, double b = 0, double c = 0) {
  std::snprintf(buffer, size, pattern, a, b, c);
  return buffer;
}

}  // namespace

visualization_msgs::MarkerArray markers_msg(const std_msgs::Header& header, const FrameResult& result) {
  visualization_msgs::MarkerArray array;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  array.markers.push_back(clear);
  int id = 0;
  const auto marker = [&](const char* ns, int type, const Crossing& crossing) -> visualization_msgs::Marker& {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = ns;
    m.id = id++;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1;
    m.color = colour(crossing);
    array.markers.push_back(m);
    return array.markers.back();
  };
  char text[96];
  for (const PositiveObstacle& box : result.positives) {
    visualization_msgs::Marker& cube = marker("boxes", visualization_msgs::Marker::CUBE, box.crossing);
    cube.pose.position = point(box.center.x(), box.center.y(), box.center.z());
    const Eigen::Quaterniond q(Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()));
    cube.pose.orientation.w = q.w(), cube.pose.orientation.z = q.z();
    cube.scale.x = box.length, cube.scale.y = box.width, cube.scale.z = box.height;
    visualization_msgs::Marker& label = marker("labels", visualization_msgs::Marker::TEXT_VIEW_FACING, box.crossing);
    label.pose.position = point(box.center.x(), box.center.y(), box.center.z() + box.height / 2 + 0.3);
    label.scale.z = 0.3;
    // ">=" before an extent the sensor could not see whole (docs/algorithms.md, "Extents the map cannot show").
    const auto at_least = [](bool bound) { return bound ? ">=" : ""; };
    std::snprintf(text, sizeof(text), "%s%.2f x %s%.2f x %s%.2f m", at_least(box.length_is_lower_bound),
                  box.length, at_least(box.width_is_lower_bound), box.width, at_least(box.height_is_lower_bound),
                  box.height);
    label.text = text;
  }
  const auto edge = [&](const char* ns, const HoleEdge& e, const Crossing& crossing, const std::string& words) {
    visualization_msgs::Marker& line = marker(ns, visualization_msgs::Marker::LINE_STRIP, crossing);
    line.scale.x = 0.08;
    for (const Eigen::Vector2d& end : e.ends) line.points.push_back(point(end.x(), end.y(), e.base_height));
    visualization_msgs::Marker& label = marker("labels", visualization_msgs::Marker::TEXT_VIEW_FACING, crossing);
    label.pose.position = point(e.center.x(), e.center.y(), e.base_height + 0.3);
    label.scale.z = 0.3;
    label.text = words;
  };
  for (const NegativeObstacle& hole : result.negatives)
    edge("holes", hole.edge, hole.crossing,
         format(text, sizeof(text), hole.depth_is_lower_bound ? "hole > %.2f m deep" : "hole %.2f m deep", hole.depth));
  for (const Trench& trench : result.trenches)
    edge("trenches", trench.edge, trench.crossing,
         trench.depth ? format(text, sizeof(text), "trench %.2f m across, %.2f m deep", trench.span, *trench.depth)
                      : format(text, sizeof(text), "trench %.2f m across", trench.span));
  return array;
}

}  // namespace relief::ros1
