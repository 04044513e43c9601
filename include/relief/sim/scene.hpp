#pragma once
// Synthetic worlds for relief's tests and benchmarks: a terrain mesh with real holes (pits,
// trenches, drop-offs), obstacles standing on it, and the ground truth in relief's own obstacle
// types. World frame, REP-103 (x forward, y left, z up), metres, radians. Part of relief::sim.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "relief/obstacles.hpp"

namespace relief::sim {

// Triangles over shared vertices, world frame. Triangles index `vertices`.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

// The ground before holes are cut: a plane at a grade plus an optional smooth random relief.
struct GroundSpec {
  double grade = 0;      // rise per metre uphill (0.15 = a 15 % slope)
  double slope_yaw = 0;  // rad, heading of the uphill direction
  double roughness = 0;  // m, largest deviation of the random relief (0: none)
  std::uint64_t roughness_seed = 0;
  double min_wavelength = 2.5;  // m, shortest wave of the relief (a sum of six sinusoids)
  double max_wavelength = 8.0;  // m, longest wave
  double extent = 60;           // m, side of the square ground, centred on the origin
  double cell = 0;              // m, mesh cell; 0 picks 0.2 with roughness and 2.0 without
};

// A box standing on the ground. Sinks below the ground so no ray passes under it.
struct BoxSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 1, width = 1, height = 0.5;  // m; length along yaw
  double yaw = 0;
};

// An irregular rock: the convex hull of random points on a jittered half-ellipsoid with these
// extents. The truth is the smallest rectangle around the part above the ground.
struct RockSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 1, width = 0.8, height = 0.5;  // m, extents of the ellipsoid (length along yaw)
  double yaw = 0;
  std::uint64_t seed = 0;  // shape of the rock
};

// A pit: a rectangular hole whose floor follows the ground `depth` lower. With irregularity > 0
// each corner moves by up to irregularity * min(length, width) (at most 0.2, which keeps the
// outline convex), chosen by `seed`.
struct PitSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length = 1.5, width = 1.5, depth = 0.5;  // m; length along yaw
  double yaw = 0;
  double irregularity = 0;
  std::uint64_t seed = 0;
};

// A trench: a long ditch with parallel edges, `span` across and `length` along, with its floor
// `depth` below the ground. Placed by the centre of its near edge and the heading of the edge
// normal that points into it.
struct TrenchSpec {
  Eigen::Vector2d near_edge_center = Eigen::Vector2d::Zero();
  double normal_yaw = 0;                        // rad
  double span = 0.8, depth = 0.5, length = 20;  // m
};

// A drop-off: beyond a straight edge the ground continues `step` lower, to the end of the ground.
struct DropoffSpec {
  Eigen::Vector2d edge_point = Eigen::Vector2d::Zero();  // a point on the edge
  double normal_yaw = 0;     // rad, heading of the edge normal that points down the step
  double step = 0.5;         // m
  double truth_length = 10;  // m of the edge reported as truth, centred in front of the robot
};

// A parked car: a body from `clearance` up to a belt line, a narrower, shorter cabin on it up to
// `height`, and four wheels (12-sided prisms, axles 0.75 m in from the ends, outer faces flush
// with the sides) that stand on the ground, so rays pass under the body between the wheels.
// Defaults: a generic compact car. Stands on the ground at its centre.
struct CarSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw = 0;                               // rad, heading of the car's front
  double length = 4.5, width = 1.8, height = 1.5;  // m, outer size (truth box)
  double clearance = 0.3;                       // m, underbody above the ground
  double wheel_radius = 0.33, wheel_width = 0.22;  // m
};

// A straight wall: a box `thickness` across, centred on the line start->end.
struct WallSpec {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d(2, 0);
  double height = 2.5, thickness = 0.25;  // m
};

// A pole (lamp post, sign post): a 12-sided prism. radius in (0, 0.5] m; 0.05-0.15 is typical.
struct PoleSpec {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.08, height = 3.0;  // m
};

// A kerb: a low box `width` across along start->end. height in (0, 0.3] m (0.12-0.15 typical),
// width in (0, 1] m.
struct CurbSpec {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d(5, 0);
  double height = 0.13, width = 0.15;  // m
};

// A hedge: a porous box `thickness` across along start->end. It is not a mesh: the scanner
// intersects its box analytically, and a ray that enters it returns at a depth drawn from an
// exponential distribution with mean `mean_free_path` (after the bumps of the outer surface,
// up to `surface_noise` deep), or passes through to whatever lies behind when that depth is
// past the box. Truth: its box.
struct HedgeSpec {
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d(2, 0);
  double height = 1.2, thickness = 0.8;  // m
  double mean_free_path = 0.25;          // m, mean depth a ray travels into the foliage
  double surface_noise = 0.05;           // m, deepest bump of the outer surface
  std::uint64_t seed = 0;                // pattern of the bumps
};

// Something that moves through the scene at constant velocity: at time t (s) its centre is
// start + speed * max(0, t - start_time) * (cos heading, sin heading), on the ground there, and
// it faces its heading. Movers are not meshes: the scanner intersects them analytically at each
// scan's time (frame / LidarModel::rotation_hz), and Scene::truth_at reports them.
enum class MoverKind : std::uint8_t {
  pedestrian = 0,  // a box 0.35 m along the heading, 0.5 m across, 1.75 m tall
  car = 1,         // the shape `car` describes (body, cabin and four box wheels)
};

struct MoverSpec {
  MoverKind kind = MoverKind::pedestrian;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double heading = 0;     // rad
  double speed = 1.4;     // m/s, >= 0
  double start_time = 0;  // s; it stands at `start` until then
  CarSpec car;            // shape of a car mover (its center and yaw are not used)
};

// Everything a scene is built from. Holes must not overlap each other, and obstacles must not
// stand in or over a hole.
struct SceneSpec {
  std::string name = "custom";
  std::uint64_t seed = 0;
  GroundSpec ground;
  Eigen::Vector2d robot_start = Eigen::Vector2d::Zero();  // where the robot starts
  double robot_yaw = 0;                                   // and its heading
  std::vector<BoxSpec> boxes;
  std::vector<RockSpec> rocks;
  std::vector<PitSpec> pits;
  std::vector<TrenchSpec> trenches;
  std::vector<DropoffSpec> dropoffs;
  std::vector<CarSpec> cars;
  std::vector<WallSpec> walls;
  std::vector<PoleSpec> poles;
  std::vector<CurbSpec> curbs;
  std::vector<HedgeSpec> hedges;
  std::vector<MoverSpec> movers;  // not part of terrain(), obstacles() or truth()
};

// The obstacles of a scene as relief should report them (world frame):
// - positive: boxes, rocks, cars, walls, poles, curbs and hedges, in that order (movers only in
//   Scene::truth_at). center.z is half-way up from the ground under the centre,
//   height is the top over that ground, length >= width, yaw in [-pi/2, pi/2), footprint CCW.
// - negative: pits and drop-offs. The edge is the outline's side that faces the robot's start
//   (for a drop-off: truth_length of the step edge, centred on the point nearest the start);
//   ends[0] is on the left seen from the robot, normal_yaw points into the hole, base_height is
//   the ground at the edge centre, depth the floor's depth below it.
// - trenches: the near long edge as above, span across, depth.
struct GroundTruth {
  std::vector<PositiveObstacle> positives;
  // What each of `positives` is, in the same order: "box", "rock", "car", "wall", "pole",
  // "kerb", "hedge" or "pedestrian". Scoring reports sizes per kind, so that a car's height is
  // not averaged with a kerb's length that the map cannot hold; "" where a truth file named none.
  std::vector<std::string> positive_kinds;
  std::vector<NegativeObstacle> negatives;
  std::vector<Trench> trenches;

  void add_positive(const PositiveObstacle& box, std::string kind) {
    positives.push_back(box);
    positive_kinds.push_back(std::move(kind));
  }
};

// The outline of one pit, trench or drop-off (CCW, convex; a drop-off's covers the lower side
// up to the end of the ground) and how far its floor lies below the ground.
struct HoleOutline {
  std::vector<Eigen::Vector2d> polygon;
  double depth = 0;
};

class Scene {
 public:
  // Builds the terrain and obstacle meshes and the ground truth. Throws relief::Error naming
  // the field for a non-finite or out-of-range value, for holes that overlap, for an obstacle in
  // or over a hole, or for anything that does not fit on the ground.
  explicit Scene(SceneSpec spec);

  // One of preset_names(), laid out at random from `seed` (the same seed gives the same scene,
  // bit for bit). Throws relief::Error listing the names for an unknown one.
  static Scene preset(const std::string& name, std::uint64_t seed = 0);

  const SceneSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }
  // The ground with its holes (pit walls and floors included), and the obstacles on it.
  const Mesh& terrain() const { return terrain_; }
  const Mesh& obstacles() const { return obstacles_; }
  // The static world: everything but the movers.
  const GroundTruth& truth() const { return truth_; }
  // truth() plus each mover as a positive obstacle where it is at time t (s), appended in the
  // order of spec().movers. Throws relief::Error for a non-finite t.
  GroundTruth truth_at(double t) const;
  const std::vector<HoleOutline>& holes() const { return holes_; }

  // Height of the ground at world xy as the mesh has it, ignoring holes (the rim height of a
  // pit, say). Outside the ground, the height at the nearest point of its border.
  double ground_height(const Eigen::Vector2d& xy) const;
  // Height of the terrain surface: ground_height less the depth of a hole that contains xy.
  // Obstacles are not included.
  double surface_height(const Eigen::Vector2d& xy) const;
  // Unit upward normal of the plane through the ground at xy ± half_size along x and y: the
  // tilt of a robot that stands there.
  Eigen::Vector3d ground_normal(const Eigen::Vector2d& xy, double half_size = 0.3) const;

 private:
  void build_ground_grid();
  void build_holes();
  void build_terrain_mesh();
  void build_obstacles();
  void build_street_objects();  // cars, walls, poles, curbs, hedges (street_objects.cpp)
  void check_movers() const;    // movers.cpp

  SceneSpec spec_;
  Mesh terrain_;
  Mesh obstacles_;
  GroundTruth truth_;
  std::vector<HoleOutline> holes_;
  std::vector<std::vector<bool>> hole_walls_;  // per hole edge: has a wall (not on the border)
  // Ground grid: (cells_ + 1)^2 node heights, row-major by y, from the minimum corner.
  double cell_ = 0;
  int cells_ = 0;
  Eigen::Vector2d grid_min_ = Eigen::Vector2d::Zero();
  std::vector<double> nodes_;
};

// Where a mover's centre is at time t (see MoverSpec).
Eigen::Vector2d position_at(const MoverSpec& mover, double t);

// Names accepted by Scene::preset and preset_spec: the paper's five simulation scenarios
// "regular" (axis-aligned boxes), "irregular" (rocks and an irregular pit), "trench",
// "complex" (boxes, a rock and a pit), "inclined" (boxes at yaw angles), the single-topic
// scenes "flat", "slope" (15 % uphill), "rough", "pit", "dropoff", "boxes", "rocks", "tall"
// (a box taller than the sensor, whose shadow is unknown space but not a hole), "trench-narrow"
// (spans 0.4-0.6 m), "pit-uphill", "pit-downhill", "trench-uphill" and "trench-downhill" (the pit
// and trench scenes on ground that rises or falls by 0.1 rad ahead of the robot), and the field
// scenes:
// - "cars": a flat road between kerbs (0.12-0.15 m) with 3-5 parked cars 4-18 m ahead, one of
//   them 7-10 m ahead on the robot's path or just beside it, the others along the kerbs;
// - "street": an L of two walls at an angle, a hedge along a curve (several segments), 2-4
//   poles and kerbs, no cars;
// - "moving": flat ground, a pedestrian crossing the path 4-7 m ahead at 1.2-1.6 m/s and a car
//   crossing 8-14 m ahead at 3-8 m/s, both off the path again within 1.9 s (20 frames at 10 Hz);
// - "body": flat ground and 1-2 boxes ahead, for scans that include the ego vehicle's body
//   (LidarModel::body).
std::vector<std::string> preset_names();

// The spec behind Scene::preset, to adjust before building. The robot starts at the origin
// facing +x; in the paper's and the single-topic scenes obstacles stand 3-8 m ahead, in the
// field scenes everything lies within 20 m of the path (x in [-4, 20], |y| <= 10). Throws
// relief::Error for an unknown name.
SceneSpec preset_spec(const std::string& name, std::uint64_t seed = 0);

}  // namespace relief::sim
