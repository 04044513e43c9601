// The peer: the obstacle pipeline most lidar users would write with PCL, on the same scans as
// frame/<backend>/<sensor>: crop to relief's map square, voxel grid at the map resolution,
// RANSAC plane removal, Euclidean cluster extraction, and an oriented bounding box per cluster
// (the PCA recipe: centroid, covariance eigenvectors, min/max in the eigenbasis; cheaper than
// pcl::MomentOfInertiaEstimation, so the ratio to it is conservative). Per scan, no map: it has
// no memory, no variance and no holes, so it does less than relief's frame. PCL is single-threaded
// here; the scans are converted to pcl::PointCloud<pcl::PointXYZ> outside the timed loop.
// Names: pcl/frame/<sensor>/threads:1, with counters <step>_ms.
#include <benchmark/benchmark.h>

#include <pcl/common/centroid.h>
#include <pcl/common/common.h>
#include <pcl/common/transforms.h>
#include <pcl/filters/crop_box.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>
#include <chrono>

#include "bench_inputs.hpp"

namespace relief::bench {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

struct Box {
  Eigen::Vector3f center, extent;
  Eigen::Quaternionf rotation;
};

Box oriented_box(const Cloud& cloud, const pcl::PointIndices& indices) {
  Eigen::Vector4f centroid = Eigen::Vector4f::Zero();
  pcl::compute3DCentroid(cloud, indices, centroid);
  Eigen::Matrix3f covariance = Eigen::Matrix3f::Zero();
  pcl::computeCovarianceMatrixNormalized(cloud, indices, centroid, covariance);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(covariance, Eigen::ComputeEigenvectors);
  Eigen::Matrix3f axes = eig.eigenvectors();
  axes.col(2) = axes.col(0).cross(axes.col(1));  // right-handed
  Eigen::Matrix4f to_box = Eigen::Matrix4f::Identity();
  to_box.block<3, 3>(0, 0) = axes.transpose();
  to_box.block<3, 1>(0, 3) = -axes.transpose() * centroid.head<3>();
  Cloud local;
  pcl::transformPointCloud(cloud, indices, local, to_box);
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D(local, lo, hi);
  const Eigen::Vector3f mid = 0.5f * (lo.getVector3fMap() + hi.getVector3fMap());
  return {axes * mid + centroid.head<3>(), hi.getVector3fMap() - lo.getVector3fMap(), Eigen::Quaternionf(axes)};
}

void run_pcl_frame(benchmark::State& state, const std::string& sensor) {
  const Drive& d = drive(sensor);
  const Config config = make_config(sensor, "cpu");
  std::vector<Cloud::Ptr> clouds;
  for (const sim::Scan& scan : d.scans) {
    auto c = std::make_shared<Cloud>();
    c->reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i)
      c->push_back({scan.xyzi[4 * i], scan.xyzi[4 * i + 1], scan.xyzi[4 * i + 2]});
    clouds.push_back(c);
  }
  const float half = float(0.5 * config.map.length), res = float(config.map.resolution);

  pcl::CropBox<pcl::PointXYZ> crop;
  crop.setMin({-half, -half, -10.f, 1.f});
  crop.setMax({half, half, 10.f, 1.f});
  pcl::VoxelGrid<pcl::PointXYZ> voxel;
  voxel.setLeafSize(res, res, res);
  pcl::SACSegmentation<pcl::PointXYZ> ransac;
  ransac.setOptimizeCoefficients(true);
  ransac.setModelType(pcl::SACMODEL_PLANE);
  ransac.setMethodType(pcl::SAC_RANSAC);
  ransac.setMaxIterations(100);
  ransac.setDistanceThreshold(config.ground.above_threshold);
  pcl::ExtractIndices<pcl::PointXYZ> remove_plane;
  remove_plane.setNegative(true);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> clustering;
  clustering.setClusterTolerance(config.cluster.radius);
  clustering.setMinClusterSize(config.cluster.min_cells);
  clustering.setMaxClusterSize(std::numeric_limits<int>::max());

  const char* steps[] = {"crop", "voxel", "ransac", "cluster", "obb"};
  double step_ms[5] = {};
  std::int64_t points = 0, boxes = 0;
  std::size_t k = 0;
  auto cropped = std::make_shared<Cloud>(), voxels = std::make_shared<Cloud>(), obstacles = std::make_shared<Cloud>();
  for (auto _ : state) {
    const Cloud::Ptr& input = clouds[ping_pong(k++)];
    points += std::int64_t(input->size());
    auto t = Clock::now();
    const auto lap = [&](int step) {
      const auto now = Clock::now();
      step_ms[step] += std::chrono::duration<double, std::milli>(now - t).count();
      t = now;
    };
    crop.setInputCloud(input);
    crop.filter(*cropped);
    lap(0);
    voxel.setInputCloud(cropped);
    voxel.filter(*voxels);
    lap(1);
    pcl::PointIndices::Ptr plane(new pcl::PointIndices);
    pcl::ModelCoefficients coefficients;
    ransac.setInputCloud(voxels);
    ransac.segment(*plane, coefficients);
    remove_plane.setInputCloud(voxels);
    remove_plane.setIndices(plane);
    remove_plane.filter(*obstacles);
    lap(2);
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(obstacles);
    std::vector<pcl::PointIndices> clusters;
    clustering.setSearchMethod(tree);
    clustering.setInputCloud(obstacles);
    clustering.extract(clusters);
    lap(3);
    std::vector<Box> found;
    found.reserve(clusters.size());
    for (const pcl::PointIndices& c : clusters) found.push_back(oriented_box(*obstacles, c));
    boxes = std::int64_t(found.size());
    benchmark::DoNotOptimize(found.data());
    lap(4);
  }
  for (int s = 0; s < 5; ++s)
    state.counters[std::string(steps[s]) + "_ms"] = benchmark::Counter(step_ms[s], benchmark::Counter::kAvgIterations);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
  state.counters["scan_points"] = state.iterations() > 0 ? double(points) / double(state.iterations()) : 0.0;
  state.counters["clusters"] = double(boxes);
}

const bool registered = [] {
  for (const std::string& sensor : sensors())
    benchmark::RegisterBenchmark(("pcl/frame/" + sensor + "/threads:1").c_str(),
                                 [=](benchmark::State& state) { run_pcl_frame(state, sensor); })
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace

}  // namespace relief::bench
