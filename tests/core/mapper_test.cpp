#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "relief/error.hpp"
#include "relief/mapper.hpp"

using namespace relief;

namespace {

Config small_config() {
  Config c;
  c.map.length = 12.0;
  return c;
}

// A ray-cast of a flat plane at world height `ground` from a sensor at `pose`, with Gaussian range
// noise: the points are in the sensor frame.
std::vector<Eigen::Vector3f> flat_scan(const Pose& pose, double ground, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3f> points;
  const Eigen::Matrix3d r = pose.T_world_sensor.linear();
  const Eigen::Vector3d o = pose.T_world_sensor.translation();
  for (int beam = 0; beam < 32; ++beam) {
    const double elevation = -0.05 - 0.012 * beam;
    for (int col = 0; col < 512; ++col) {
      const double azimuth = 2 * M_PI * col / 512;
      const Eigen::Vector3d d_s(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                std::sin(elevation));
      const Eigen::Vector3d d_w = r * d_s;
      if (d_w.z() >= -1e-6) continue;
      const double range = (ground - o.z()) / d_w.z() + noise(rng);
      points.push_back((d_s * range).cast<float>());
    }
  }
  return points;
}

PointCloudView view(const std::vector<Eigen::Vector3f>& points) {
  return {points.data(), points.size(), sizeof(Eigen::Vector3f)};
}

}  // namespace

TEST(Mapper, KalmanFusionEqualsTheClosedFormOfAllMeasurements) {
  Config config = small_config();
  Mapper mapper(config);
  Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  std::vector<double> heights, variances;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (int scan = 0; scan < 4; ++scan) {
    std::vector<Eigen::Vector3f> points;
    for (int k = 0; k < 7; ++k) {
      const Eigen::Vector3d p(2.03 + 0.01 * k, 0.04, -0.8 + jitter(rng));
      points.push_back(p.cast<float>());
      const PointMeasurement m = measure_point(p.cast<float>().cast<double>(), pose, config.sensor);
      heights.push_back(float(m.height));
      variances.push_back(float(m.variance));
    }
    mapper.integrate(view(points), pose);
  }
  double w = 0, wz = 0;
  for (std::size_t i = 0; i < heights.size(); ++i) {
    w += 1 / variances[i];
    wz += heights[i] / variances[i];
  }
  const auto cell = mapper.map().index_of({2.05, 0.04});
  ASSERT_TRUE(cell);
  EXPECT_NEAR(mapper.map().at(Layer::height, cell->x(), cell->y()), wz / w, 1e-6);
  EXPECT_NEAR(mapper.map().at(Layer::variance, cell->x(), cell->y()), 1 / w, 1e-9);
}

// All returns of one scan share its pose error (eq. 4's rotation and translation terms): a cell's
// many returns average the sensor's noise away, not the pose's. A second scan, with its own pose
// error, halves what is left.
TEST(Mapper, AScansPoseVarianceIsNotAveragedAwayByItsManyReturns) {
  Config config = small_config();
  Mapper mapper(config);
  Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  pose.covariance.diagonal() << 4e-4, 4e-4, 4e-4, 1.2e-5, 1.2e-5, 1.2e-5;  // 2 cm, 0.2 degrees
  Pose certain = pose;
  certain.covariance.setZero();
  std::vector<Eigen::Vector3f> points;
  double sensor_weight = 0, pose_variance = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3f p(4.02f + 0.001f * float(k), 0.05f, -0.8f + 0.0002f * float(k % 5));
    points.push_back(p);
    const double total = measure_point(p.cast<double>(), pose, config.sensor).variance;
    const double sensor = measure_point(p.cast<double>(), certain, config.sensor).variance;
    sensor_weight += 1 / sensor;
    pose_variance = total - sensor;
  }
  ASSERT_GT(pose_variance, 10 / sensor_weight);  // the pose's part dominates the average
  mapper.integrate(view(points), pose);
  const auto cell = mapper.map().index_of({4.05, 0.05});
  ASSERT_TRUE(cell);
  const double one_scan = 1 / sensor_weight + pose_variance;
  EXPECT_NEAR(mapper.map().at(Layer::variance, cell->x(), cell->y()), one_scan, 0.01 * one_scan);
  mapper.integrate(view(points), pose);
  EXPECT_NEAR(mapper.map().at(Layer::variance, cell->x(), cell->y()), one_scan / 2, 0.01 * one_scan);
}

// A float64 cloud (numpy's default, ROS FLOAT64 fields) is read without a copy and rounds to
// float as it is read: the map is exactly that of the same points as float32.
TEST(Mapper, DoublePointsMapExactlyAsTheSamePointsInFloat) {
  const Pose pose = Pose::from_xyz_rpy(0.3, -0.2, 0.8, 0.01, -0.02, 0.4, 0.0);
  const std::vector<Eigen::Vector3f> floats = flat_scan(pose, 0.0, 0.02, 5);
  // x y z intensity rows of doubles, the intensity a value the view must skip.
  std::vector<double> rows;
  for (const Eigen::Vector3f& p : floats)
    rows.insert(rows.end(), {double(p.x()), double(p.y()), double(p.z()), 7.0});
  Mapper from_floats(small_config()), from_doubles(small_config());
  const IntegrateStats a = from_floats.integrate(view(floats), pose);
  const IntegrateStats b =
      from_doubles.integrate(PointCloudView(rows.data(), floats.size(), 4 * sizeof(double), PointScalar::float64), pose);
  EXPECT_EQ(a.points_used, b.points_used);
  EXPECT_GT(a.points_used, 10000);
  for (int l = 0; l < kLayerCount; ++l) {
    const std::vector<float> fa = from_floats.map().layer(Layer(l)), fb = from_doubles.map().layer(Layer(l));
    ASSERT_EQ(0, std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(float))) << "layer " << l;
  }
}

TEST(Mapper, VarianceJacobiansMatchFiniteDifferencesOfEquation3) {
  Config config;
  config.sensor.range_sigma = 0.03;
  config.sensor.beam_divergence = 0.002;
  Pose pose = Pose::from_xyz_rpy(1.0, -2.0, 0.9, 0.1, -0.2, 0.7);
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random() * 0.05;
  pose.covariance = a * a.transpose();
  const Eigen::Vector3d p(4.0, 1.5, -0.7);
  const auto height = [&](const Eigen::Vector3d& point, const Eigen::Matrix<double, 6, 1>& x) {
    return Pose::from_xyz_rpy(x(0), x(1), x(2), x(3), x(4), x(5)).T_world_sensor * point;
  };
  Eigen::Matrix<double, 6, 1> x;
  x << 1.0, -2.0, 0.9, 0.1, -0.2, 0.7;
  const double eps = 1e-6;
  Eigen::Matrix<double, 1, 3> j_s;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(k) * eps;
    j_s(k) = (height(p + d, x).z() - height(p - d, x).z()) / (2 * eps);
  }
  Eigen::Matrix<double, 1, 6> j_pose;
  for (int k = 0; k < 6; ++k) {
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    d(k) = eps;
    j_pose(k) = (height(p, x + d).z() - height(p, x - d).z()) / (2 * eps);
  }
  const Eigen::Vector3d u = p.normalized();
  const double r = p.norm(), sd = config.sensor.beam_divergence * r;
  const Eigen::Matrix3d sigma_s = config.sensor.range_sigma * config.sensor.range_sigma * u * u.transpose() +
                                  sd * sd * (Eigen::Matrix3d::Identity() - u * u.transpose());
  // Eq. 4 with the rotation and translation blocks of the pose covariance (no cross terms).
  const double expected = (j_s * sigma_s * j_s.transpose())(0) +
                          (j_pose.tail<3>() * pose.covariance.block<3, 3>(3, 3) * j_pose.tail<3>().transpose())(0) +
                          (j_pose.head<3>() * pose.covariance.block<3, 3>(0, 0) * j_pose.head<3>().transpose())(0);
  const PointMeasurement m = measure_point(p, pose, config.sensor);
  EXPECT_NEAR(m.height, height(p, x).z(), 1e-12);
  EXPECT_NEAR(m.variance, expected, 1e-9 * expected + 1e-12);
  EXPECT_NEAR(j_pose(5), 0.0, 1e-9);  // yaw never moves a height
}

TEST(Mapper, MovementUpdateGrowsVarianceByDisplacementTimesPositionCovariance) {
  Config config = small_config();
  Mapper mapper(config);
  Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  const std::vector<Eigen::Vector3f> points = {{2.05f, 0.05f, -0.8f}};
  mapper.integrate(view(points), pose);
  const auto cell = mapper.map().index_of({2.05, 0.05});
  ASSERT_TRUE(cell);
  const double before = mapper.map().at(Layer::variance, cell->x(), cell->y());
  Pose moved = Pose::from_xyz_rpy(0.3, -0.2, 0.8, 0, 0, 0, 1.0);
  moved.covariance(0, 0) = 0.01;
  moved.covariance(1, 1) = 0.04;
  mapper.integrate(PointCloudView(), moved);
  const auto moved_cell = mapper.map().index_of({2.05, 0.05});
  ASSERT_TRUE(moved_cell);
  // Eq. 5: 0.3 * 0.01 + 0.2 * 0.04 = 0.011 m²; the height stays.
  EXPECT_NEAR(mapper.map().at(Layer::variance, moved_cell->x(), moved_cell->y()), before + 0.011, 1e-7);
  EXPECT_NEAR(mapper.map().at(Layer::height, moved_cell->x(), moved_cell->y()), 0.0, 1e-6);
}

TEST(Mapper, VarianceIsCappedButTheCellIsKept) {
  Config config = small_config();
  config.mapper.max_variance = 0.05;
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> points = {{2.05f, 0.05f, -0.8f}};
  mapper.integrate(view(points), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  Pose moved = Pose::from_xyz_rpy(1.0, 0, 0.8, 0, 0, 0, 1.0);
  moved.covariance(0, 0) = 10.0;
  mapper.integrate(PointCloudView(), moved);
  const auto cell = mapper.map().index_of({2.05, 0.05});
  ASSERT_TRUE(cell);
  EXPECT_FLOAT_EQ(mapper.map().at(Layer::variance, cell->x(), cell->y()), 0.05f);
  EXPECT_FALSE(std::isnan(mapper.map().at(Layer::height, cell->x(), cell->y())));
}

// Issue 15, item 11: heights are floats from the map's height origin, which moves by whole
// 1024 m steps when the robot goes a step away; the heights already mapped keep their world value.
TEST(Mapper, HeightsKeepTheirWorldValueWhenTheHeightOriginMoves) {
  Mapper mapper(small_config());
  const Pose low = Pose::from_xyz_rpy(0, 0, 1000.8, 0, 0, 0, 0.0);
  mapper.integrate(view(flat_scan(low, 1000.0, 0.02, 7)), low);
  EXPECT_EQ(mapper.map().height_origin(), 0.0);  // 1000.8 m is within a step of 0
  const std::vector<float> before = mapper.map().layer(Layer::height);
  const std::vector<float> free_before = mapper.map().layer(Layer::free_height);
  mapper.integrate(PointCloudView(), Pose::from_xyz_rpy(0, 0, 1030.8, 0, 0, 0, 1.0));
  ASSERT_EQ(mapper.map().height_origin(), 1024.0);
  const std::vector<float> after = mapper.map().layer(Layer::height);
  const std::vector<float> free_after = mapper.map().layer(Layer::free_height);
  int known = 0;
  for (std::size_t c = 0; c < before.size(); ++c) {
    ASSERT_EQ(std::isnan(before[c]), std::isnan(after[c])) << c;
    if (!std::isnan(before[c])) {
      EXPECT_NEAR(1024.0 + after[c], before[c], 1e-4) << c;
      ++known;
    }
    if (!std::isnan(free_before[c])) {
      EXPECT_NEAR(1024.0 + free_after[c], free_before[c], 1e-4) << c;
    }
  }
  ASSERT_GT(known, 1000);
  // Back at 1000.8 m (a step from 1024: the origin stays), the same ground fuses with what is
  // there instead of replacing it.
  const Pose again = Pose::from_xyz_rpy(0, 0, 1000.8, 0, 0, 0, 2.0);
  const IntegrateStats stats = mapper.integrate(view(flat_scan(again, 1000.0, 0.02, 8)), again);
  EXPECT_EQ(mapper.map().height_origin(), 1024.0);
  EXPECT_GT(stats.cells_fused, 1000);
  double error = 0;
  known = 0;
  for (const float h : mapper.map().layer(Layer::height))
    if (!std::isnan(h)) {
      error += std::abs(1024.0 + h - 1000.0);
      ++known;
    }
  EXPECT_LT(error / known, 0.005);
}

TEST(Mapper, FlatGroundIsMappedWithinFiveMillimetresAndVariancesShrink) {
  Config config = small_config();
  Mapper mapper(config);
  const Pose pose = Pose::from_xyz_rpy(0.02, 0.03, 0.8 + 0.25, 0, 0, 0);
  double previous_mean_variance = 1e9;
  for (int scan = 0; scan < 4; ++scan) {
    const auto points = flat_scan(pose, 0.25, 0.02, 100 + scan);
    mapper.integrate(view(points), pose);
    double error = 0, variance = 0;
    int known = 0;
    for (int iy = 0; iy < mapper.map().size(); ++iy)
      for (int ix = 0; ix < mapper.map().size(); ++ix) {
        if (!mapper.map().is_known(ix, iy)) continue;
        error += std::abs(mapper.map().at(Layer::height, ix, iy) - 0.25);
        variance += mapper.map().at(Layer::variance, ix, iy);
        ++known;
      }
    ASSERT_GT(known, 1000);
    EXPECT_LT(error / known, 0.005) << "scan " << scan;
    EXPECT_LT(variance / known, previous_mean_variance) << "scan " << scan;
    previous_mean_variance = variance / known;
  }
}

TEST(Mapper, SameMapWhateverTheThreadCountAndPointOrder) {
  Config config = small_config();
  const Pose pose = Pose::from_xyz_rpy(0.0, 0.0, 0.8, 0.02, -0.01, 0.3);
  std::vector<Eigen::Vector3f> points = flat_scan(pose, 0.0, 0.03, 7);
  std::vector<float> reference;
  for (int threads : {1, 2}) {
    for (int shuffle = 0; shuffle < 2; ++shuffle) {
      if (shuffle) std::shuffle(points.begin(), points.end(), std::mt19937(threads));
      config.threads = threads;
      Mapper mapper(config);
      mapper.integrate(view(points), pose);
      std::vector<float> layers;
      for (Layer l : {Layer::height, Layer::variance, Layer::free_height, Layer::free_crossing, Layer::offset_x,
                      Layer::offset_y, Layer::moment_xx, Layer::moment_xy, Layer::moment_yy}) {
        const auto v = mapper.map().layer(l);
        layers.insert(layers.end(), v.begin(), v.end());
      }
      if (reference.empty()) {
        reference = layers;
        continue;
      }
      ASSERT_EQ(layers.size(), reference.size());
      for (std::size_t i = 0; i < layers.size(); ++i)
        ASSERT_TRUE(layers[i] == reference[i] || (std::isnan(layers[i]) && std::isnan(reference[i])))
            << "threads " << threads << " shuffle " << shuffle << " value " << i;
    }
  }
}

TEST(Mapper, InvalidPointsAreSkippedAndCounted) {
  Config config = small_config();
  Mapper mapper(config);
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Eigen::Vector3f> points = {
      {NAN, 0, 0}, {inf, 1, 0}, {0.1f, 0, 0}, {500, 0, 0}, {9, 0, -0.8f}, {2, 0, -0.8f}};
  const IntegrateStats stats = mapper.integrate(view(points), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  EXPECT_EQ(stats.rejected_nonfinite, 2);
  EXPECT_EQ(stats.rejected_range, 2);
  EXPECT_EQ(stats.rejected_outside, 1);
  EXPECT_EQ(stats.points_used, 1);
  EXPECT_EQ(mapper.map().known_cells(), 1);
}

TEST(Mapper, AnAppearingBoxIsMappedAtOnceAndItsTopWinsOverItsSides) {
  Config config = small_config();
  Mapper mapper(config);
  const Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  std::vector<Eigen::Vector3f> ground;
  for (int k = 0; k < 20; ++k) ground.emplace_back(3.05f, 0.05f, -0.8f + 0.001f * k);
  for (int k = 0; k < 3; ++k) mapper.integrate(view(ground), pose);
  const auto cell = *mapper.map().index_of({3.05, 0.05});
  EXPECT_NEAR(mapper.map().at(Layer::height, cell.x(), cell.y()), 0.0095, 1e-3);
  // A 0.5 m box appears: its top and side both fall in the cell.
  std::vector<Eigen::Vector3f> box;
  for (int k = 0; k < 10; ++k) box.emplace_back(3.05f, 0.05f, -0.3f);
  for (int k = 0; k < 10; ++k) box.emplace_back(3.01f, 0.05f, -0.8f + 0.04f * k);
  const IntegrateStats stats = mapper.integrate(view(box), pose);
  EXPECT_EQ(stats.cells_reset, 1);
  EXPECT_NEAR(mapper.map().at(Layer::height, cell.x(), cell.y()), 0.5, 1e-3);
  // Later side hits alone do not pull the top down.
  std::vector<Eigen::Vector3f> side(box.begin() + 10, box.end());
  EXPECT_EQ(mapper.integrate(view(side), pose).cells_ignored_below, 1);
  EXPECT_NEAR(mapper.map().at(Layer::height, cell.x(), cell.y()), 0.5, 1e-3);
}

TEST(Mapper, RejectedPoseLeavesTheMapUntouched) {
  Config config = small_config();
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> points = {{2, 0, -0.8f}};
  mapper.integrate(view(points), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0, 5.0));
  const auto before = mapper.map().layer(Layer::height);
  Pose bad = Pose::from_xyz_rpy(3, 0, 0.8, 0, 0, 0, 6.0);
  bad.T_world_sensor.linear()(0, 0) = 2.0;
  EXPECT_THROW(mapper.integrate(view(points), bad), Error);
  Pose nan_pose = Pose::from_xyz_rpy(NAN, 0, 0.8, 0, 0, 0, 6.0);
  EXPECT_THROW(mapper.integrate(view(points), nan_pose), Error);
  Pose backwards = Pose::from_xyz_rpy(3, 0, 0.8, 0, 0, 0, 1.0);
  EXPECT_THROW(mapper.integrate(view(points), backwards), Error);
  Pose negative_cov = Pose::from_xyz_rpy(3, 0, 0.8, 0, 0, 0, 6.0);
  negative_cov.covariance(0, 0) = -1;
  EXPECT_THROW(mapper.integrate(view(points), negative_cov), Error);
  const auto after = mapper.map().layer(Layer::height);
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_TRUE(before[i] == after[i] || (std::isnan(before[i]) && std::isnan(after[i])));
}

TEST(Mapper, RaysIntoAHoleProveFreeSpaceBelowTheGround) {
  Config config = small_config();
  Mapper mapper(config);
  // One ray from 0.8 m down to a floor 0.5 m below the ground, 4 m ahead.
  const std::vector<Eigen::Vector3f> points = {{4.0f, 0.05f, -1.3f}};
  const IntegrateStats stats = mapper.integrate(view(points), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  EXPECT_EQ(stats.rays_traced, 1);
  const auto at = [&](double x) {
    const auto c = *mapper.map().index_of({x, 0.05});
    return mapper.map().at(Layer::free_height, c.x(), c.y());
  };
  // The ray's height at x is 0.8 - 1.3 * x / 4 (world z); each cell keeps its exit height.
  EXPECT_NEAR(at(3.55), 0.8 - 1.3 * 3.5 / 4, 1e-5);
  EXPECT_NEAR(at(3.95), 0.8 - 1.3 * 3.9 / 4, 1e-5);
  EXPECT_TRUE(std::isnan(at(1.0)));  // above the ground there: nothing proven
  // A pose without covariance: the proofs are the crossings as measured.
  const std::vector<float> proofs = mapper.map().layer(Layer::free_height);
  const std::vector<float> crossings = mapper.map().layer(Layer::free_crossing);
  for (std::size_t i = 0; i < proofs.size(); ++i)
    EXPECT_TRUE(crossings[i] == proofs[i] || (std::isnan(crossings[i]) && std::isnan(proofs[i]))) << i;
}

// The same ray from a pose known to 2 cm and 0.2 deg: every ray of the scan may run that much
// lower than it was, so what it proves is its height plus the gate (3) in σ of what the pose does
// to it there: σ_z² + (d σ_θ)² at d from the sensor (the largest of roll and pitch σ). Where it
// went, as measured, is kept beside (free_crossing).
TEST(Mapper, AProofOfFreeSpaceAllowsForThePosesNoise) {
  Config config = small_config();
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> points = {{4.0f, 0.05f, -1.3f}};
  Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0);
  const double sigma_z = 0.02, sigma_roll = 0.002, sigma_pitch = 0.2 * std::numbers::pi / 180;
  pose.covariance.diagonal() << 0.01, 0.01, sigma_z * sigma_z, sigma_roll * sigma_roll,
      sigma_pitch * sigma_pitch, 0.01;
  mapper.integrate(view(points), pose);
  const auto at = [&](Layer layer, double x) {
    const auto c = *mapper.map().index_of({x, 0.05});
    return mapper.map().at(layer, c.x(), c.y());
  };
  for (double exit_x : {3.5, 3.9}) {
    const double d = std::hypot(exit_x, 0.05 * exit_x / 4.0);  // from the sensor, at the exit
    const double allowance = 3 * std::sqrt(sigma_z * sigma_z + d * d * sigma_pitch * sigma_pitch);
    const double ray = 0.8 - 1.3 * exit_x / 4;
    EXPECT_NEAR(at(Layer::free_height, exit_x + 0.05), ray + allowance, 1e-5) << "x = " << exit_x;
    EXPECT_NEAR(at(Layer::free_crossing, exit_x + 0.05), ray, 1e-5) << "x = " << exit_x;
  }
}

namespace {

// Five returns of a low surface (0.12 m, a car's sill left behind) at (x, 0.05), from a sensor
// 0.8 m up at the origin: the cell's surface centroid lies at x.
Mapper mapper_with_low_surface(const Config& config, double x) {
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> sill(5, Eigen::Vector3f(float(x), 0.05f, 0.12f - 0.8f));
  mapper.integrate(view(sill), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0, 0.0));
  return mapper;
}

double height_at(const Mapper& mapper, double x) {
  const auto c = *mapper.map().index_of({x, 0.05});
  return mapper.map().at(Layer::height, c.x(), c.y());
}

}  // namespace

// A ray that ends on the ground in the same cell as a low surface, or just past it, went under
// the surface where its points were (the cell's surface centroid) if it ends far enough on: more
// than 3 σ of the range noise of its return and of the centroid together (3 √2 σ_r, 8.5 cm for
// σ_r = 2 cm), or it may have ended on the surface's face. The surface is lowered to the ground
// this scan hit, or forgotten where the scan hit nothing there. 7 cm on proves nothing.
TEST(Mapper, ARayThatEndsJustPastALowSurfaceLowersIt) {
  const Config config;  // 20 m: the surface lies 7 m off
  const Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0, 0.1);
  // Centroid at 7.005 in the cell [7.0, 7.1); the ground return at 7.095 in the same cell.
  Mapper same_cell = mapper_with_low_surface(config, 7.005);
  ASSERT_NEAR(height_at(same_cell, 7.005), 0.12, 1e-4);
  const std::vector<Eigen::Vector3f> ground = {{7.095f, 0.05f, -0.8f}};
  EXPECT_EQ(same_cell.integrate(view(ground), pose).cells_seen_through, 1);
  EXPECT_NEAR(height_at(same_cell, 7.005), 0.0, 1e-4);
  // Centroid at 7.05, the return at 7.15 in the next cell, 10 cm on.
  Mapper next_cell = mapper_with_low_surface(config, 7.05);
  const std::vector<Eigen::Vector3f> behind = {{7.15f, 0.05f, -0.8f}};
  EXPECT_EQ(next_cell.integrate(view(behind), pose).cells_seen_through, 1);
  EXPECT_TRUE(std::isnan(height_at(next_cell, 7.05)));
  // Within range noise of the surface: it stays.
  Mapper within_noise = mapper_with_low_surface(config, 7.05);
  const std::vector<Eigen::Vector3f> at_face = {{7.12f, 0.05f, -0.8f}};
  EXPECT_EQ(within_noise.integrate(view(at_face), pose).cells_seen_through, 0);
  EXPECT_NEAR(height_at(within_noise, 7.05), 0.12, 1e-4);
}

// Half-way to its return, a ray's height is as uncertain as the pose's tilt and the beam's
// divergence make it there, half what they make it at the return (eq. 4 along the ray; range
// noise moves the return along the line, not the line). With 0.3 deg of roll and pitch noise, a
// ray 0.1 m below a surface 4 m off, on its way to a return 8 m off, clears it; judged with its
// return's noise (0.05 m), it could not.
TEST(Mapper, ARayIsJudgedWithItsOwnHeightNoiseWhereItPassesTheSurface) {
  const Config config;  // 20 m: the return lies 8 m off
  Pose pose = Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0, 0.1);
  const double tilt = 0.3 * M_PI / 180;
  pose.covariance(3, 3) = pose.covariance(4, 4) = tilt * tilt;
  Mapper mapper(config);
  const std::vector<Eigen::Vector3f> surface(5, Eigen::Vector3f(4.05f, 0.05f, 0.3f - 0.8f));
  mapper.integrate(view(surface), Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0, 0.0));
  // The ray passes x = 4.05 at 0.2 m: it ends at 8.1 m, 0.4 m below the ground (a hole's floor).
  const double end_z = 0.8 - 0.6 * 8.1 / 4.05;
  const std::vector<Eigen::Vector3f> ray = {{8.1f, 0.1f, float(end_z - 0.8)}};
  EXPECT_EQ(mapper.integrate(view(ray), pose).cells_seen_through, 1);
  EXPECT_TRUE(std::isnan(height_at(mapper, 4.05)));
}
