#include "sim/simulated_drive.hpp"

#include <utility>

namespace relief::sim {

LidarModel simulated_lidar(const SimulateOptions& options) {
  LidarModel model = LidarModel::preset(options.sensor);
  if (options.range_sigma) model.range_sigma = *options.range_sigma;
  model.dropout = options.dropout;
  if (options.ego_body) model.body = vehicle_body(options.trajectory.sensor_height);
  return model;
}

TruthRecord drive_truth(const Scene& scene, const LidarModel& model, std::size_t frames, double sensor_height,
                        double rate_hz, std::uint64_t scan_seed,
                        const std::optional<Eigen::Matrix<double, 6, 1>>& first_covariance) {
  TruthRecord record;
  record.truth = frames == 0 ? scene.truth() : scene.truth_at(double(frames - 1) / model.rotation_hz);
  record.scene = scene.name();
  record.seed = scene.spec().seed;
  record.sensor = model.name;
  record.sensor_height = sensor_height;
  record.scan_seed = scan_seed;
  record.frame_rate = rate_hz;
  if (first_covariance)
    for (int i = 0; i < 6; ++i) record.pose_covariance_diagonal[i] = (*first_covariance)[i];
  return record;
}

TruthRecord simulate_frames(const SimulateOptions& options, const FrameSink& sink) {
  const Scene scene = Scene::preset(options.scene, options.seed);
  const Scanner scanner(scene, simulated_lidar(options));
  // A part at a time: `relief simulate --frames 2000000000` made every pose before the first
  // frame (8 GB in 60 s); now frames reach the sink from the start and memory stays flat.
  constexpr int kPart = 256;
  make_trajectory_part(scene, options.trajectory, 0, 0);  // checks the options before any frame
  std::size_t frames = 0;
  std::optional<Eigen::Matrix<double, 6, 1>> first_covariance;
  for (int first = 0; first < options.trajectory.frames; first += kPart) {
    const Trajectory part = make_trajectory_part(scene, options.trajectory, first, kPart);
    for (std::size_t k = 0; k < part.poses.size(); ++k, ++frames) {
      if (!first_covariance) first_covariance = part.poses[k].covariance.diagonal();
      sink(scanner.scan(part.true_poses[k], options.scan_seed, frames), part.poses[k], part.true_poses[k]);
    }
  }
  return drive_truth(scene, scanner.model(), frames, options.trajectory.sensor_height, options.trajectory.rate_hz,
                     options.scan_seed, first_covariance);
}

SimulatedSequence simulate(const SimulateOptions& options) {
  SimulatedSequence out;
  out.trajectory.sensor_height = options.trajectory.sensor_height;
  out.trajectory.rate_hz = options.trajectory.rate_hz;
  out.truth = simulate_frames(options, [&](Scan&& scan, const Pose& reported, const Eigen::Isometry3d& true_pose) {
    out.scans.push_back(std::move(scan));
    out.trajectory.poses.push_back(reported);
    out.trajectory.true_poses.push_back(true_pose);
  });
  return out;
}

}  // namespace relief::sim
