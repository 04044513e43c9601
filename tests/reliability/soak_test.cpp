// A long drive: laps of a 30 m circle on flat ground with boxes beside the path. The 20 m map
// recentres every frame and its circular buffer wraps over and over. Every frame checks that the
// Kalman state stays sound; every pass of a box checks that it is found; resident memory stays
// flat after warm-up. RELIEF_SOAK_FRAMES sets the length (default 400, about one lap); scripts/soak.sh
// runs 10,000.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <numbers>

#include "address_sanitizer.hpp"
#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 30;       // m, of the driven circle
constexpr double kSpeed = 5;         // m/s, 0.5 m a frame at 10 Hz
constexpr double kRate = 10;         // Hz
constexpr int kBoxes = 12;           // one every 30 degrees, alternately inside and outside
constexpr double kBoxOffset = 2.5;   // m from the path to a box's centre
constexpr double kPassRadius = 4.0;  // m from a box within which the robot is passing it

int soak_frames() {
  const char* env = std::getenv("RELIEF_SOAK_FRAMES");
  return env && *env ? std::atoi(env) : 400;
}

sim::SceneSpec circuit() {
  sim::SceneSpec spec;
  spec.name = "soak-circuit";
  spec.ground.extent = 2 * kRadius + 30;
  spec.robot_start = {kRadius, 0};
  spec.robot_yaw = kPi / 2;
  for (int k = 0; k < kBoxes; ++k) {
    const double angle = 2 * kPi * (k + 0.5) / kBoxes;
    const double r = kRadius + (k % 2 ? kBoxOffset : -kBoxOffset);
    sim::BoxSpec box;
    box.center = {r * std::cos(angle), r * std::sin(angle)};
    box.length = 0.8;
    box.width = 0.6;
    box.height = 0.3 + 0.05 * k;
    box.yaw = angle;
    spec.boxes.push_back(box);
  }
  return spec;
}

// Counter-clockwise round the circle, sensor level at 0.8 m, heading along the path.
Pose pose_at(int frame) {
  const double t = frame / kRate, angle = kSpeed * t / kRadius;
  Pose pose = Pose::from_xyz_rpy(kRadius * std::cos(angle), kRadius * std::sin(angle), 0.8, 0, 0, angle + kPi / 2, t);
  pose.covariance.diagonal() << 1e-4, 1e-4, 1e-4, 1e-6, 1e-6, 1e-6;
  return pose;
}

// Every known cell has a finite height and a variance within the mapper's bounds; every
// unknown cell is unknown in both layers. Returns the number of offending cells.
int unsound_cells(const ElevationMap& map, const MapperConfig& mapper) {
  const std::vector<float> height = map.layer(Layer::height), variance = map.layer(Layer::variance);
  const float lo = float(mapper.min_variance), hi = float(mapper.max_variance);
  int bad = 0;
  for (std::size_t i = 0; i < height.size(); ++i) {
    const bool known = !std::isnan(height[i]);
    if (known)
      bad += !(std::isfinite(height[i]) && std::isfinite(variance[i]) && variance[i] >= lo && variance[i] <= hi);
    else
      bad += !std::isnan(variance[i]);
  }
  return bad;
}

}  // namespace

TEST(Soak, LapsOfACircuitKeepTheMapSoundTheMemoryFlatAndFindEveryBox) {
  const int frames = soak_frames();
  ASSERT_GE(frames, 100);
  const sim::Scene scene(circuit());
  const sim::LidarModel lidar = sim::LidarModel::preset("os1-64");
  const sim::Scanner scanner(scene, lidar);
  Config config;
  config.sensor = lidar.sensor_model();
  Pipeline pipeline(config);

  struct Pass {
    int frames_near = 0;
    bool found = false;
  };
  std::map<std::pair<int, int>, Pass> passes;  // (box, lap)
  const int warm_up = std::min(100, frames / 4);
  std::int64_t resident_warm = 0;
  int false_detections = 0, wraps = 0;
  std::ostringstream false_report;
  Eigen::Vector2i last_buffer_turn = Eigen::Vector2i::Zero();
  const auto start = std::chrono::steady_clock::now();

  for (int f = 0; f < frames; ++f) {
    const Pose pose = pose_at(f);
    const FrameResult result = pipeline.process(scanner.scan(pose.T_world_sensor, 7, std::uint64_t(f)).view(), pose);
    ASSERT_EQ(unsound_cells(pipeline.map(), config.mapper), 0) << "frame " << f;

    // How often the circular buffer has wrapped: the origin's turns of the buffer per axis.
    const Eigen::Vector2i origin = pipeline.map().origin_index();
    const int size = pipeline.map().size();
    const Eigen::Vector2i turn(int(std::floor(double(origin.x()) / size)), int(std::floor(double(origin.y()) / size)));
    wraps += (turn - last_buffer_turn).cwiseAbs().sum();
    last_buffer_turn = turn;

    const Eigen::Vector2d robot = pose.T_world_sensor.translation().head<2>();
    const int lap = int(kSpeed * (f / kRate) / (2 * kPi * kRadius));
    // A detection is a box if its centre lies on a box's footprint (grown by 0.1 m of range
    // noise): a box cut by the map's edge or seen edge-on from afar is a strip of it.
    for (const PositiveObstacle& detected : result.positives) {
      double nearest = 1e300;
      bool on_a_box = false;
      for (const PositiveObstacle& truth : scene.truth().positives) {
        const Eigen::Vector2d d = detected.center.head<2>() - truth.center.head<2>();
        const Eigen::Vector2d along(std::cos(truth.yaw), std::sin(truth.yaw));
        on_a_box |= std::abs(d.dot(along)) <= 0.5 * truth.length + 0.1 &&
                    std::abs(d.x() * along.y() - d.y() * along.x()) <= 0.5 * truth.width + 0.1;
        nearest = std::min(nearest, d.norm());
      }
      if (on_a_box) continue;
      if (++false_detections <= 5)
        false_report << "\n  frame " << f << ": " << detected.length << " x " << detected.width << " x "
                     << detected.height << " m at (" << detected.center.x() << ", " << detected.center.y() << "), "
                     << (detected.center.head<2>() - robot).norm() << " m from the robot, " << nearest
                     << " m from the nearest box centre";
    }
    for (int k = 0; k < kBoxes; ++k) {
      const Eigen::Vector2d box = scene.truth().positives[k].center.head<2>();
      if ((box - robot).norm() > kPassRadius) continue;
      Pass& pass = passes[{k, lap}];
      ++pass.frames_near;
      for (const PositiveObstacle& detected : result.positives)
        pass.found |= (detected.center.head<2>() - box).norm() < 0.5;
    }
    if (f + 1 == warm_up) resident_warm = resident_bytes();
  }
  const std::int64_t resident_end = resident_bytes();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  int found = 0;
  for (const auto& [key, pass] : passes) {
    found += pass.found;
    EXPECT_TRUE(pass.found) << "box " << key.first << " not found on lap " << key.second << " ("
                            << pass.frames_near << " frames near it)";
  }
  EXPECT_GE(int(passes.size()), kBoxes * frames / 400 * 9 / 10) << "the drive passed too few boxes";
  EXPECT_EQ(false_detections, 0) << false_report.str();
  EXPECT_GE(wraps, frames / 100) << "the map's buffer should wrap over and over";
  // Flat after warm-up: the scratch buffers are sized by then and nothing else may grow. Not under
  // AddressSanitizer, which holds freed blocks back in its quarantine (256 MB by default) and so
  // grows resident memory by what a frame frees until that is full, however little that is (with
  // ASAN_OPTIONS=quarantine_size_mb=8 the growth is under 1 MB; the Release suite holds the bound).
#ifndef RELIEF_TEST_ASAN
  EXPECT_LT(resident_end - resident_warm, 4 << 20)
      << "resident memory grew from " << resident_warm << " to " << resident_end << " bytes";
#endif

  std::printf("soak: %d frames (%.1f laps, %.0f m) in %.1f s; %d buffer wraps; %d/%d box passes found; "
              "%d false detections; resident %.1f MiB after %d frames, %.1f MiB at the end\n",
              frames, kSpeed * frames / kRate / (2 * kPi * kRadius), kSpeed * frames / kRate, seconds, wraps, found,
              int(passes.size()), false_detections, resident_warm / 1048576.0, warm_up, resident_end / 1048576.0);
  RecordProperty("frames", frames);
  RecordProperty("resident_warm_bytes", std::to_string(resident_warm));
  RecordProperty("resident_end_bytes", std::to_string(resident_end));
}
