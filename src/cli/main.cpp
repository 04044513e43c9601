// `relief`: simulate scenes, detect obstacles in clouds and sequences, render maps, evaluate.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.hpp"
#include "relief/error.hpp"

using namespace relief::cli;

namespace {
void add_config_options(CLI::App* app, ConfigOptions& o) {
  app->add_option("--config", o.config_file, "YAML file with parameters (see `relief config --dump`)");
  app->add_option("--set", o.sets, "key=value parameter override (repeatable)");
  app->add_option("--sensor-height", o.sensor_height,
                  "height of the sensor origin above the ground under the robot, m (robot.sensor_height)");
  app->add_option("--sensor", o.sensor, "sensor preset (noise, ring spacing): vlp16, hdl32, hdl64, os1-64, os1-128");
  app->add_option("--backend", o.backend, "cpu | opencl | auto")->check(CLI::IsMember({"cpu", "opencl", "auto"}));
  app->add_option("--max-points", o.max_points,
                  "largest cloud accepted, in points; larger files are refused before they are decoded (input.max_points)");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"relief: obstacle detection for robots on rough ground (elevation map, boxes, holes, trenches)"};
  app.require_subcommand(1);

  DetectOptions detect;
  auto* d = app.add_subcommand("detect", "detect obstacles in one cloud, a KITTI-layout sequence or a ROS bag");
  d->add_option("--cloud", detect.cloud, "one cloud file (.pcd, .ply, .bin), sensor frame");
  d->add_option("--pose", detect.pose, "x,y,z,roll,pitch,yaw of the sensor in the world (with --cloud)");
  d->add_option("--sequence", detect.sequence, "folder with velodyne/*.bin (or *.pcd / *.ply) and poses.txt");
  d->add_option("--bag", detect.bag, "a ROS 1 bag: PointCloud2 clouds on --cloud-topic, poses from --pose-topic or --tf (docs/ros.md)");
  d->add_option("--cloud-topic", detect.cloud_topic, "the bag's sensor_msgs/PointCloud2 topic (with --bag)");
  d->add_option("--pose-topic", detect.pose_topic,
                "the bag's PoseStamped, PoseWithCovarianceStamped or Odometry topic: the cloud frame's pose (with --bag)");
  d->add_option("--tf", detect.tf_world, "WORLD_FRAME: the cloud frame's pose from the bag's /tf and /tf_static (with --bag)");
  d->add_option("--json", detect.json_out, "write the detections here (default: standard output)");
  d->add_option("--png", detect.png_out, "write a picture of the final map and its obstacles");
  d->add_option("--grid", detect.grid_out,
                "write the final planner grid as a map_server map: this YAML and a PGM beside it (docs/json.md)");
  d->add_option("--map", detect.map_out, "write the final elevation map as PCD (x y z variance, relative to its VIEWPOINT; docs/json.md)");
  d->add_option("--pose-sigma", detect.config.pose_sigma,
                "m[,rad]: 1-sigma position (and angle) noise of the poses, their eq. 4 covariance "
                "(pose.position_sigma, pose.angle_sigma)");
  add_config_options(d, detect.config);

  SimulateOptions sim;
  auto* s = app.add_subcommand("simulate", "ray-cast a synthetic scene into a KITTI-layout sequence with truth.json, or a ROS bag");
  s->add_option("--scene", sim.scene, "preset name or 'random'")->capture_default_str();
  s->add_option("--seed", sim.seed, "random seed")->capture_default_str();
  s->add_option("--sensor", sim.sensor, "lidar: vlp16, hdl32, hdl64, os1-64, os1-64-512, os1-64-2048, os1-128, os1-128-2048")->capture_default_str();
  s->add_option("--frames", sim.frames, "number of frames")->capture_default_str();
  s->add_option("--sensor-height", sim.sensor_height, "m above the ground")->capture_default_str();
  s->add_option("--speed", sim.speed, "m per frame towards the obstacles")->capture_default_str();
  s->add_option("--range-sigma", sim.range_sigma, "m, range noise")->capture_default_str();
  s->add_option("--pose-sigma", sim.pose_sigma, "m, position noise added to the poses (with matching covariance)")->capture_default_str();
  s->add_option("--angle-sigma", sim.angle_sigma, "rad, roll/pitch/yaw noise added to the poses (with matching covariance)")->capture_default_str();
  s->add_option("--glitch-frame", sim.glitch_frame, "frame whose reported pose is 5 m too high (-1: none)")->capture_default_str();
  s->add_flag("--body", sim.body, "the scans hold the ego vehicle's body (sim::vehicle_body for the sensor height)");
  s->add_option("--out", sim.out, "output folder (KITTI layout with truth.json)");
  s->add_option("--bag", sim.bag, "also or instead: a ROS 1 bag with PointCloud2 scans, /tf, /tf_static and poses (docs/ros.md)");

  RenderOptions render;
  auto* r = app.add_subcommand("render", "draw an elevation map (PCD from detect --map) with detections");
  r->add_option("--map", render.map_pcd, "elevation map PCD (x y z variance)")->required();
  r->add_option("--json", render.json_in, "detections from `relief detect --json`");
  r->add_option("--frame", render.frame, "frame of the JSON to draw (default: last)");
  r->add_option("--resolution", render.resolution, "m per cell of the map")->capture_default_str();
  r->add_option("--out", render.png_out, "PNG to write")->required();
  r->add_option("--max-points", render.max_points, "largest map PCD accepted, in points (input.max_points)");

  EvalOptions eval;
  auto* e = app.add_subcommand("eval", "evaluate on randomised synthetic scenes (paper Tables 1-3)");
  e->add_option("--scenes", eval.scenes, "scenes per type")->capture_default_str();
  e->add_option("--seed", eval.seed, "first seed")->capture_default_str();
  e->add_option("--types", eval.types, "comma-separated scene types or 'all'")->capture_default_str();
  e->add_option("--frames", eval.frames, "frames per scene while approaching")->capture_default_str();
  e->add_option("--lidar", eval.sensor, "simulated lidar")->capture_default_str();
  e->add_option("--json", eval.json_out, "write per-scene results here");
  add_config_options(e, eval.config);

  ConfigOptions config;
  auto* c = app.add_subcommand("config", "print every parameter with its default and meaning");
  bool dump = false;
  c->add_flag("--dump", dump, "print the configuration as YAML");
  add_config_options(c, config);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  }
  try {
    int status = 0;
    if (*d) status = run_detect(detect);
    if (*s) status = run_simulate(sim);
    if (*r) status = run_render(render);
    if (*e) status = run_eval(eval);
    if (*c) status = run_config_dump(config);
    // Whatever a command printed (eval's tables) reaches its destination or the run fails.
    write_stdout("");
    return status;
  } catch (const relief::Error& error) {
    std::cerr << "relief: error: " << error.what() << "\n";
    return 1;
  } catch (const std::exception& error) {
    std::cerr << "relief: error: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
