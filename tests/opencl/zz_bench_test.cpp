#include <gtest/gtest.h>
#include <chrono>
#include <cstdio>
#include <algorithm>
#include "opencl_test_support.hpp"
#include "relief/sim/lidar.hpp"
#include "relief/sim/scene.hpp"
#include "relief/sim/sequence.hpp"
#include "cluster/clustering.hpp"
using namespace relief;
static double now_ms(){return std::chrono::duration<double,std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();}
static double med(std::vector<double> v){std::sort(v.begin(),v.end());return v[v.size()/2];}
TEST(Bench, Stages) {
  sim::Scene scene = sim::Scene::preset("complex", 3);
  sim::LidarModel lidar = sim::LidarModel::preset("os1-64");
  Config config; config.sensor = lidar.sensor_model();
  sim::TrajectoryOptions o; o.frames = 10; o.speed = 1.0;
  auto tr = sim::make_trajectory(scene, o);
  sim::Scanner scanner(scene, lidar);
  auto cpu = make_cpu_backend(config);
  auto dev = test::make_device_backend(config);
  std::vector<sim::Scan> scans; for (int f=0;f<10;++f) scans.push_back(scanner.scan(tr.true_poses[f],3,f));
  for (int f=0;f<9;++f){cpu->integrate(scans[f].view(), tr.poses[f]); dev->integrate(scans[f].view(), tr.poses[f]);}
  FrameLayers fa, fb; cpu->load_frame(fa); dev->load_frame(fb);
  const Pose& pose = tr.poses[9];
  const Eigen::Vector3d s = pose.T_world_sensor.translation();
  GroundPrior prior{s.head<2>(), s.z() - 0.8, pose.T_world_sensor.linear().col(2)};
  std::vector<double> tg[2], tc[2], tp[2], tl[2];
  std::vector<int32_t> la, lb; std::vector<int32_t> ra, rb;
  for (int it=0; it<30; ++it) {
    double t0=now_ms(); cpu->segment_ground(config.ground, prior, fa); double t1=now_ms(); dev->segment_ground(config.ground, prior, fb); double t2=now_ms();
    tg[0].push_back(t1-t0); tg[1].push_back(t2-t1);
    t0=now_ms(); ra=cpu->cluster_above(fa, config.cluster, la); t1=now_ms(); rb=dev->cluster_above(fb, config.cluster, lb); t2=now_ms();
    tc[0].push_back(t1-t0); tc[1].push_back(t2-t1);
    t0=now_ms(); cpu->fit_positive(fa, la, ra); t1=now_ms(); dev->fit_positive(fb, lb, rb); t2=now_ms();
    tp[0].push_back(t1-t0); tp[1].push_back(t2-t1);
    t0=now_ms(); cpu->load_frame(fa); t1=now_ms(); dev->load_frame(fb); t2=now_ms();
    tl[0].push_back(t1-t0); tl[1].push_back(t2-t1);
  }
  printf("ground %.3f %.3f | cluster %.3f %.3f | positive %.3f %.3f (%zu) | load %.3f %.3f\n", med(tg[0]), med(tg[1]), med(tc[0]), med(tc[1]), med(tp[0]), med(tp[1]), ra.size(), med(tl[0]), med(tl[1]));
  std::vector<double> tm[2];
  for (int it=0; it<20; ++it) {
    Config c2 = config; auto cpu2 = make_cpu_backend(c2);
    double t0=now_ms(); cpu->integrate(scans[9].view(), tr.poses[9]); double t1=now_ms(); dev->integrate(scans[9].view(), tr.poses[9]); double t2=now_ms();
    tm[0].push_back(t1-t0); tm[1].push_back(t2-t1);
  }
  printf("mapping %.3f %.3f (%zu points)\n", med(tm[0]), med(tm[1]), scans[9].size());
}
