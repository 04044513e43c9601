// Field scenes: what a robot meets on and beside a road. Sizes are those of real things (cars
// of 4.0-4.9 x 1.7-1.9 x 1.4-1.7 m, kerbs of 0.12-0.15 m, lamp posts of 0.05-0.15 m radius),
// laid out at random from the rng; the robot starts at the origin facing +x down the road, and
// everything lies in x [-4, 20], |y| <= 10.
#include "sim/field_presets.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "relief/error.hpp"
#include "sim/polygon.hpp"

namespace relief::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;
constexpr double kRoadStart = -4, kRoadEnd = 20;  // m along x: the kerbs' extent

double random_sign(SceneRng& rng) { return rng.uniform(0, 1) < 0.5 ? 1.0 : -1.0; }

CarSpec random_car(SceneRng& rng) {
  CarSpec car;
  car.length = rng.uniform(4.0, 4.9);
  car.width = rng.uniform(1.7, 1.9);
  car.height = rng.uniform(1.4, 1.7);
  car.clearance = rng.uniform(0.15, 0.3);
  car.wheel_radius = rng.uniform(0.3, 0.35);
  car.wheel_width = rng.uniform(0.2, 0.24);
  return car;
}

// Parked either way round: facing along the road or against it.
double parked_yaw(SceneRng& rng, double jitter) {
  return (rng.uniform(0, 1) < 0.5 ? 0.0 : kPi) + rng.uniform(-jitter, jitter);
}

// Kerbs along both road edges, their inner faces `road_half` from the centre line.
void add_kerbs(SceneSpec& spec, SceneRng& rng, double road_half) {
  const double height = rng.uniform(0.12, 0.15), width = 0.15;
  for (double side : {1.0, -1.0}) {
    CurbSpec curb;
    curb.height = height;
    curb.width = width;
    const double y = side * (road_half + 0.5 * width);
    curb.start = {kRoadStart, y};
    curb.end = {kRoadEnd, y};
    spec.curbs.push_back(curb);
  }
}

}  // namespace

void build_cars_preset(SceneSpec& spec, SceneRng& rng) {
  const double road_half = rng.uniform(3.5, 4.5);  // two lanes between the kerbs
  add_kerbs(spec, rng, road_half);

  // Footprints grown by a gap, so that parked cars keep some room between them.
  std::vector<Polygon> taken;
  const auto free = [&](const CarSpec& car) {
    const Polygon grown = corners({car.center, car.length + 1.0, car.width + 0.4, car.yaw});
    for (const Polygon& other : taken)
      if (convex_overlap(grown, other)) return false;
    return true;
  };
  const auto take = [&](const CarSpec& car) {
    taken.push_back(corners({car.center, car.length + 1.0, car.width + 0.4, car.yaw}));
    spec.cars.push_back(car);
  };

  // One 7-10 m ahead, on the robot's path or just beside it.
  CarSpec ahead = random_car(rng);
  const bool on_path = rng.uniform(0, 1) < 0.5;
  const double ahead_y = on_path ? rng.uniform(-0.3, 0.3) : random_sign(rng) * rng.uniform(1.5, 2.0);
  ahead.center = {rng.uniform(7.0, 10.0), ahead_y};
  ahead.yaw = parked_yaw(rng, on_path ? 0.15 : 0.05);
  take(ahead);

  // The others along the kerbs, wholly within 4-18 m ahead.
  const int count = 3 + std::min(2, int(rng.uniform(0, 3)));
  for (int attempt = 0; attempt < 1000 && int(spec.cars.size()) < count; ++attempt) {
    CarSpec car = random_car(rng);
    const double side = random_sign(rng);
    car.yaw = parked_yaw(rng, 0.05);
    car.center = {rng.uniform(4.0 + 0.5 * car.length, 18.0 - 0.5 * car.length),
                  side * (road_half - 0.3 - 0.5 * car.width)};
    if (free(car)) take(car);
  }
  if (spec.cars.size() < 3) throw Error("preset_spec: could not park three cars");
}

void build_street_preset(SceneSpec& spec, SceneRng& rng) {
  const double road_half = rng.uniform(3.0, 4.0);
  add_kerbs(spec, rng, road_half);
  const double wall_side = random_sign(rng), hedge_side = -wall_side;

  // An L of two walls at an angle to the road, beyond the pavement: one leg runs back towards
  // the robot and away from the road, the other turns off it at a right angle.
  const double thickness = rng.uniform(0.2, 0.3), height = rng.uniform(2.0, 3.0);
  const Eigen::Vector2d corner(rng.uniform(9.0, 13.0),
                               wall_side * (road_half + rng.uniform(1.0, 1.5)));
  const double angle = rng.uniform(10 * kDeg, 30 * kDeg);
  const Eigen::Vector2d back(-std::cos(angle), wall_side * std::sin(angle));
  Eigen::Vector2d off(-back.y(), back.x());
  if (off.y() * wall_side < 0) off = -off;
  WallSpec first, second;
  first.start = corner - 0.5 * thickness * back;  // closes the L's outer corner
  first.end = corner + rng.uniform(3.0, 5.0) * back;
  second.start = corner;
  // The leg that turns off ends within 9.5 m of the path.
  const double room = (9.5 - std::abs(corner.y())) / std::abs(off.y());
  second.end = corner + std::min(rng.uniform(3.0, 5.0), room) * off;
  for (WallSpec* wall : {&first, &second}) {
    wall->height = height;
    wall->thickness = thickness;
    spec.walls.push_back(*wall);
  }

  // A hedge along a curve on the other side: 4-6 segments that turn away from the road,
  // overlapping a little at the joints so that no gap opens between them.
  const int segments = 4 + std::min(2, int(rng.uniform(0, 3)));
  const double hedge_thickness = rng.uniform(0.6, 1.0), hedge_height = rng.uniform(0.8, 1.6);
  const double turn = rng.uniform(8 * kDeg, 15 * kDeg), piece = rng.uniform(1.5, 2.0);
  Eigen::Vector2d at(rng.uniform(3.0, 6.0), hedge_side * (road_half + 0.7 + 0.5 * hedge_thickness));
  double direction = 0;
  const std::uint64_t hedge_seed = rng.next();
  for (int i = 0; i < segments; ++i) {
    const Eigen::Vector2d along(std::cos(direction), std::sin(direction));
    HedgeSpec hedge;
    hedge.start = at - 0.1 * along;
    hedge.end = at + (piece + 0.1) * along;
    hedge.height = hedge_height;
    hedge.thickness = hedge_thickness;
    hedge.seed = hedge_seed + std::uint64_t(i);
    spec.hedges.push_back(hedge);
    at += piece * along;
    direction += hedge_side * turn;
  }

  // 2-4 poles on the pavements, between the kerb and the walls or the hedge.
  const int poles = 2 + std::min(2, int(rng.uniform(0, 3)));
  std::vector<Eigen::Vector2d> placed;
  for (int attempt = 0; attempt < 1000 && int(placed.size()) < poles; ++attempt) {
    const Eigen::Vector2d center(rng.uniform(4.0, 17.0), random_sign(rng) * (road_half + 0.4));
    if (std::any_of(placed.begin(), placed.end(),
                    [&](const Eigen::Vector2d& p) { return (p - center).norm() < 1.5; }))
      continue;
    placed.push_back(center);
    PoleSpec pole;
    pole.center = center;
    pole.radius = rng.uniform(0.05, 0.15);
    pole.height = rng.uniform(2.5, 5.0);
    spec.poles.push_back(pole);
  }
}

void build_moving_preset(SceneSpec& spec, SceneRng& rng) {
  constexpr double kCrossing = 1.9;  // s: off the path again by the 20th frame at 10 Hz

  // A pedestrian 4-7 m ahead, starting 0.8-1.2 m to one side: at 1.2 m/s or more it is past
  // the other side of the path (0.4 m robot half width + 0.25 m its own) within kCrossing.
  MoverSpec walker;
  walker.kind = MoverKind::pedestrian;
  const double walk_side = random_sign(rng);
  walker.start = {rng.uniform(4.0, 7.0), -walk_side * rng.uniform(0.8, 1.2)};
  walker.heading = walk_side * kPi / 2 + rng.uniform(-0.15, 0.15);
  walker.speed = rng.uniform(1.2, 1.6);
  spec.movers.push_back(walker);

  // A car 8-14 m ahead at 3-8 m/s. It ends kCrossing later with its rear 0.8-1.3 m past the
  // path and starts no farther than 10 m to the side, so both ends stay in the map.
  MoverSpec car;
  car.kind = MoverKind::car;
  car.car = random_car(rng);
  const double drive_side = random_sign(rng);
  car.speed = rng.uniform(3.0, 8.0);
  const double travel = car.speed * kCrossing, half = 0.5 * car.car.length;
  const double end_lo = std::max(half + 0.8, travel - 10 + half);
  const double end_y = rng.uniform(end_lo, end_lo + 0.5);
  car.heading = drive_side * kPi / 2;
  car.start = {rng.uniform(8.0, 14.0), drive_side * (end_y - travel)};
  spec.movers.push_back(car);
}

}  // namespace relief::sim
