// What stands along a road: parked cars (with room under the body between the wheels), walls,
// poles, kerbs, and hedges (truth only here; the scanner intersects them analytically).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "relief/sim/scene.hpp"
#include "sim/car_shape.hpp"
#include "sim/polygon.hpp"
#include "sim/scene_parts.hpp"

namespace relief::sim {

namespace {

constexpr int kRoundSides = 12;  // poles and wheels

// A box of any orientation as a mesh: its bottom face extruded up its z axis.
void add_box(Mesh& mesh, const OrientedBox& box) {
  const Eigen::Vector3d x = box.half.x() * box.axes.col(0), y = box.half.y() * box.axes.col(1);
  const Eigen::Vector3d bottom = box.center - box.half.z() * box.axes.col(2);
  add_extrusion(mesh, {bottom - x - y, bottom + x - y, bottom + x + y, bottom - x + y},
                2 * box.half.z() * box.axes.col(2));
}

// The rectangle of a wall, kerb or hedge, after checking its fields.
Rectangle checked_segment(const Eigen::Vector2d& start, const Eigen::Vector2d& end, double width,
                          const std::string& name, const std::string& width_field) {
  require_finite(start, name + ".start");
  require_finite(end, name + ".end");
  scene_require((end - start).norm() > 1e-6, name + ".end must differ from " + name + ".start");
  require_positive(width, name + "." + width_field);
  return segment_rectangle(start, end, width);
}

}  // namespace

void Scene::build_street_objects() {
  for (std::size_t i = 0; i < spec_.cars.size(); ++i) {
    const CarSpec& car = spec_.cars[i];
    const std::string name = "cars[" + std::to_string(i) + "]";
    require_finite(car.center, name + ".center");
    require_finite(car.yaw, name + ".yaw");
    check_car_shape(car, name);
    const Rectangle rectangle{car.center, car.length, car.width, car.yaw};
    check_placement(*this, corners(rectangle), name);
    const CarShape shape = car_shape(*this, car, car.center, car.yaw);
    add_box(obstacles_, shape.body);
    add_box(obstacles_, shape.cabin);
    // Round wheels: the apothem of the 12-gon is the wheel radius.
    const double circumradius = car.wheel_radius / std::cos(std::numbers::pi / kRoundSides);
    for (const Eigen::Vector3d& center : shape.wheel_centers)
      add_extrusion(obstacles_,
                    regular_polygon(center - 0.5 * car.wheel_width * shape.left, shape.forward,
                                    Eigen::Vector3d::UnitZ(), circumradius, kRoundSides),
                    car.wheel_width * shape.left);
    truth_.add_positive(box_truth(rectangle, car.height, ground_height(car.center)), "car");
  }

  // Walls and kerbs: long boxes, sunk below the ground like BoxSpec boxes.
  const auto add_long_box = [&](const Rectangle& rectangle, double height, const std::string& name,
                                const std::string& kind) {
    const Polygon footprint = corners(rectangle);
    check_placement(*this, footprint, name);
    const double ground = ground_height(rectangle.center);
    add_prism(obstacles_, footprint, lowest_ground(*this, footprint) - 0.3, ground + height);
    truth_.add_positive(box_truth(rectangle, height, ground), kind);
  };
  for (std::size_t i = 0; i < spec_.walls.size(); ++i) {
    const WallSpec& wall = spec_.walls[i];
    const std::string name = "walls[" + std::to_string(i) + "]";
    const Rectangle rectangle = checked_segment(wall.start, wall.end, wall.thickness, name,
                                                "thickness");
    require_positive(wall.height, name + ".height");
    add_long_box(rectangle, wall.height, name, "wall");
  }

  for (std::size_t i = 0; i < spec_.poles.size(); ++i) {
    const PoleSpec& pole = spec_.poles[i];
    const std::string name = "poles[" + std::to_string(i) + "]";
    require_finite(pole.center, name + ".center");
    scene_require(std::isfinite(pole.radius) && pole.radius > 0 && pole.radius <= 0.5,
                  name + ".radius must be in (0, 0.5], got " + std::to_string(pole.radius));
    require_positive(pole.height, name + ".height");
    Polygon outline;
    for (const auto& p : regular_polygon({pole.center.x(), pole.center.y(), 0},
                                         Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                         pole.radius, kRoundSides))
      outline.push_back(p.head<2>());
    check_placement(*this, outline, name);
    const double ground = ground_height(pole.center);
    add_prism(obstacles_, outline, lowest_ground(*this, outline) - 0.3, ground + pole.height);
    // As for rocks, the smallest rectangle around the outline.
    truth_.add_positive(box_truth(min_area_rectangle(outline), pole.height, ground), "pole");
  }

  for (std::size_t i = 0; i < spec_.curbs.size(); ++i) {
    const CurbSpec& curb = spec_.curbs[i];
    const std::string name = "curbs[" + std::to_string(i) + "]";
    const Rectangle rectangle = checked_segment(curb.start, curb.end, curb.width, name, "width");
    scene_require(curb.width <= 1, name + ".width must be at most 1 m, got " +
                                       std::to_string(curb.width));
    scene_require(std::isfinite(curb.height) && curb.height > 0 && curb.height <= 0.3,
                  name + ".height must be in (0, 0.3], got " + std::to_string(curb.height));
    add_long_box(rectangle, curb.height, name, "kerb");
  }

  for (std::size_t i = 0; i < spec_.hedges.size(); ++i) {
    const HedgeSpec& hedge = spec_.hedges[i];
    const std::string name = "hedges[" + std::to_string(i) + "]";
    const Rectangle rectangle = checked_segment(hedge.start, hedge.end, hedge.thickness, name,
                                                "thickness");
    require_positive(hedge.height, name + ".height");
    require_positive(hedge.mean_free_path, name + ".mean_free_path");
    require_in(hedge.surface_noise, 0, 0.5 * std::min(hedge.thickness, hedge.height),
               name + ".surface_noise");
    check_placement(*this, corners(rectangle), name);
    truth_.add_positive(box_truth(rectangle, hedge.height, ground_height(rectangle.center)), "hedge");
  }
}

}  // namespace relief::sim
