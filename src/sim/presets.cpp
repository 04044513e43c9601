// Named scenes: the paper's five simulation scenarios (section 4.1, figure 7), one scene per
// topic, and the field scenes (field_presets.cpp). Every layout is drawn from the seed; the robot starts at the origin facing +x.
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>

#include "relief/error.hpp"
#include "relief/sim/scene.hpp"
#include "sim/field_presets.hpp"
#include "sim/random.hpp"

namespace relief::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// Keeps obstacles apart: each one claims a disc (its half-diagonal plus a gap) ahead of the
// robot, drawn again until it is free.
class Layout {
 public:
  explicit Layout(SceneRng& rng) : rng_(rng) {}

  // A centre 3-8 m ahead (the near side of the obstacle at 3 m or more) within |y| <= max_y.
  Eigen::Vector2d place(double radius, double max_y = 3.0, double min_x = 3.0, double max_x = 8.0) {
    for (int attempt = 0; attempt < 10000; ++attempt) {
      const Eigen::Vector2d c(
          rng_.uniform(min_x + radius, std::max(min_x + radius, max_x - radius)),
          rng_.uniform(-max_y, max_y));
      bool free = true;
      for (const auto& [other, other_radius] : taken_)
        free &= (c - other).norm() >= radius + other_radius + kGap;
      if (free) {
        taken_.emplace_back(c, radius);
        return c;
      }
    }
    throw Error("preset_spec: could not place an obstacle (too many for the area)");
  }

 private:
  static constexpr double kGap = 0.6;  // m between obstacles, room for the map to see the ground
  SceneRng& rng_;
  std::vector<std::pair<Eigen::Vector2d, double>> taken_;
};

double half_diagonal(double length, double width) { return 0.5 * std::hypot(length, width); }

BoxSpec random_box(SceneRng& rng, Layout& layout, double yaw) {
  BoxSpec box;
  box.length = rng.uniform(0.3, 1.5);
  box.width = rng.uniform(0.3, 1.5);
  box.height = rng.uniform(0.2, 1.0);
  box.yaw = yaw;
  box.center = layout.place(half_diagonal(box.length, box.width));
  return box;
}

// Boxes 0.12 m tall, 1.2 times the default obstacle threshold (ground.above_threshold), which
// must always be found, and bumps 0.06 m tall, which are ground: scored only as false obstacles.
constexpr double kSmallBoxHeight = 0.12, kBumpHeight = 0.06;

BoxSpec random_low_box(SceneRng& rng, Layout& layout, double height) {
  BoxSpec box;
  box.length = rng.uniform(0.3, 1.0);
  box.width = rng.uniform(0.3, 1.0);
  box.height = height;
  box.yaw = rng.uniform(-kPi / 2, kPi / 2);
  box.center = layout.place(half_diagonal(box.length, box.width));
  return box;
}

RockSpec random_rock(SceneRng& rng, Layout& layout) {
  RockSpec rock;
  rock.length = rng.uniform(0.5, 1.5);
  rock.width = rng.uniform(0.4, 1.0) * rock.length;
  rock.height = rng.uniform(0.25, 0.8);
  rock.yaw = rng.uniform(-kPi / 2, kPi / 2);
  rock.seed = rng.next();
  rock.center = layout.place(half_diagonal(rock.length, rock.width));
  return rock;
}

// Pits are longer along the approach (1.6-2 m) than relief's largest trench span (1.5 m), so
// that the far side of the hole is not within a trench's reach and the pit reads as a negative
// obstacle, not as a short trench.
PitSpec random_pit(SceneRng& rng, Layout& layout, double irregularity) {
  PitSpec pit;
  pit.length = rng.uniform(1.6, 2.0);
  pit.width = rng.uniform(0.6, 2.0);
  pit.depth = rng.uniform(0.2, 0.8);
  pit.yaw = rng.uniform(-15 * kDeg, 15 * kDeg);
  pit.irregularity = irregularity;
  pit.seed = rng.next();
  pit.center = layout.place(half_diagonal(pit.length, pit.width), 2.0);
  return pit;
}

// A pit in the robot's path.
void pit_on_path(SceneSpec& s, SceneRng& rng) {
  Layout layout(rng);
  PitSpec pit = random_pit(rng, layout, 0.0);
  pit.center.y() = rng.uniform(-0.5, 0.5);
  s.pits.push_back(pit);
}

// A ditch across the path, its near edge 4-7 m ahead, too long to drive around within the map.
TrenchSpec random_trench(SceneRng& rng, double min_span, double max_span) {
  TrenchSpec trench;
  trench.near_edge_center = {rng.uniform(4.0, 7.0), 0.0};
  trench.normal_yaw = rng.uniform(-15 * kDeg, 15 * kDeg);
  trench.span = rng.uniform(min_span, max_span);
  trench.depth = rng.uniform(0.3, 0.8);
  trench.length = 20;
  return trench;
}

// A trench 0.3-1.5 m across the path.
void trench_on_path(SceneSpec& s, SceneRng& rng) { s.trenches.push_back(random_trench(rng, 0.3, 1.5)); }

// The slope for holes: 0.1 rad, up (grade > 0) or down the robot's heading.
const double kSlopeGrade = std::tan(0.1);

// A scene built on ground that rises by `grade` per metre ahead of the robot (falls when < 0).
template <class Build>
std::function<void(SceneSpec&, SceneRng&)> on_slope(double grade, Build build) {
  return [grade, build](SceneSpec& s, SceneRng& rng) {
    s.ground.grade = std::abs(grade);
    s.ground.slope_yaw = grade < 0 ? kPi : 0.0;
    build(s, rng);
  };
}

// FNV-1a: a name hash that, unlike std::hash, is the same on every standard library.
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

using Builder = std::function<void(SceneSpec&, SceneRng&)>;

const std::map<std::string, Builder>& builders() {
  static const std::map<std::string, Builder> table = {
      {"flat", [](SceneSpec&, SceneRng&) {}},
      {"slope",
       [](SceneSpec& s, SceneRng&) {
         s.ground.grade = 0.15;  // 15 % uphill ahead of the robot
       }},
      {"rough",
       [](SceneSpec& s, SceneRng& rng) {
         s.ground.roughness = 0.08;
         s.ground.roughness_seed = rng.next();
       }},
      {"boxes",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         for (int i = 0; i < 3; ++i)
           s.boxes.push_back(random_box(rng, layout, rng.uniform(-kPi / 2, kPi / 2)));
       }},
      {"regular",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         for (int i = 0; i < 3; ++i) s.boxes.push_back(random_box(rng, layout, 0.0));
       }},
      {"inclined",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         for (int i = 0; i < 4; ++i)
           s.boxes.push_back(random_box(rng, layout, rng.signed_uniform(20 * kDeg, 70 * kDeg)));
       }},
      {"small",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         for (int i = 0; i < 2; ++i) s.boxes.push_back(random_low_box(rng, layout, kSmallBoxHeight));
         for (int i = 0; i < 2; ++i) s.boxes.push_back(random_low_box(rng, layout, kBumpHeight));
       }},
      {"rocks",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         for (int i = 0; i < 3; ++i) s.rocks.push_back(random_rock(rng, layout));
       }},
      {"irregular",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         s.pits.push_back(random_pit(rng, layout, 0.15));
         for (int i = 0; i < 2; ++i) s.rocks.push_back(random_rock(rng, layout));
       }},
      {"pit", pit_on_path},
      {"complex",
       [](SceneSpec& s, SceneRng& rng) {
         Layout layout(rng);
         s.pits.push_back(random_pit(rng, layout, 0.1));
         for (int i = 0; i < 2; ++i)
           s.boxes.push_back(random_box(rng, layout, rng.uniform(-kPi / 2, kPi / 2)));
         s.rocks.push_back(random_rock(rng, layout));
       }},
      {"dropoff",
       [](SceneSpec& s, SceneRng& rng) {
         DropoffSpec drop;
         drop.edge_point = {rng.uniform(4.0, 7.0), 0.0};
         drop.normal_yaw = rng.uniform(-15 * kDeg, 15 * kDeg);
         drop.step = rng.uniform(0.3, 0.8);
         s.dropoffs.push_back(drop);
       }},
      {"trench", trench_on_path},
      {"trench-narrow", [](SceneSpec& s, SceneRng& rng) { s.trenches.push_back(random_trench(rng, 0.4, 0.6)); }},
      {"pit-uphill", on_slope(kSlopeGrade, pit_on_path)},
      {"pit-downhill", on_slope(-kSlopeGrade, pit_on_path)},
      {"trench-uphill", on_slope(kSlopeGrade, trench_on_path)},
      {"trench-downhill", on_slope(-kSlopeGrade, trench_on_path)},
      {"tall",
       [](SceneSpec& s, SceneRng& rng) {
         BoxSpec wall;  // a wall across the path, taller than the 0.8 m sensor
         wall.length = rng.uniform(2.0, 3.0);
         wall.width = rng.uniform(0.5, 1.0);
         wall.height = rng.uniform(1.5, 2.5);
         wall.yaw = kPi / 2 + rng.uniform(-0.2, 0.2);
         wall.center = {rng.uniform(4.0, 6.0), rng.uniform(-0.5, 0.5)};
         s.boxes.push_back(wall);
       }},
      {"cars", build_cars_preset},
      {"street", build_street_preset},
      {"moving", build_moving_preset},
      {"body",
       [](SceneSpec& s, SceneRng& rng) {
         // The scene is plain; the ego body comes from LidarModel::body (vehicle_body).
         Layout layout(rng);
         const int count = rng.uniform(0, 1) < 0.5 ? 1 : 2;
         for (int i = 0; i < count; ++i) s.boxes.push_back(random_box(rng, layout, 0.0));
       }},
  };
  return table;
}

}  // namespace

std::vector<std::string> preset_names() {
  // The paper's scenarios first, then the single-topic scenes.
  return {"regular",       "irregular",  "trench",     "complex",      "inclined",      "flat",
          "slope",         "rough",      "pit",        "dropoff",      "boxes",         "rocks",
          "tall",          "cars",       "street",     "moving",       "body",          "trench-narrow",
          "pit-uphill",    "pit-downhill", "trench-uphill", "trench-downhill", "small"};
}

SceneSpec preset_spec(const std::string& name, std::uint64_t seed) {
  const auto it = builders().find(name);
  if (it == builders().end()) {
    std::string known;
    for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw Error("unknown scene preset '" + name + "' (known: " + known + ")");
  }
  SceneSpec spec;
  spec.name = name;
  spec.seed = seed;
  SceneRng rng(stream_key(seed, fnv1a(name)));
  it->second(spec, rng);
  return spec;
}

Scene Scene::preset(const std::string& name, std::uint64_t seed) {
  return Scene(preset_spec(name, seed));
}

}  // namespace relief::sim
