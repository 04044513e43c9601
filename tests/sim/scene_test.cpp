// Scenes: presets build, ground truth follows relief's conventions and the geometry, bad specs
// are refused with the field named.
#include "relief/sim/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "relief/error.hpp"

namespace relief::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double signed_area(const std::array<Eigen::Vector2d, 4>& corners) {
  double twice = 0;
  for (int i = 0; i < 4; ++i) {
    const auto& a = corners[i];
    const auto& b = corners[(i + 1) % 4];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

void expect_error_mentions(const SceneSpec& spec, const std::string& needle) {
  try {
    Scene scene(spec);
    FAIL() << "expected relief::Error mentioning '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// The field scenes spread over the road ahead and behind; the others stand 3-8 m ahead.
bool is_field_scene(const std::string& name) {
  return name == "cars" || name == "street" || name == "moving" || name == "body";
}

TEST(Scene, EveryPresetBuildsWithTruthInRelief_sConventions) {
  for (const std::string& name : preset_names()) {
    for (std::uint64_t seed = 0; seed < 4; ++seed) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const Scene scene = Scene::preset(name, seed);
      EXPECT_EQ(scene.name(), name);
      EXPECT_GT(scene.terrain().triangles.size(), 0u);
      for (const PositiveObstacle& box : scene.truth().positives) {
        EXPECT_GE(box.length, box.width);
        EXPECT_GE(box.yaw, -kPi / 2);
        EXPECT_LT(box.yaw, kPi / 2);
        EXPECT_NEAR(signed_area(box.footprint), box.length * box.width, 1e-9);  // CCW
        EXPECT_NEAR(box.center.z(), box.ground_height + 0.5 * box.height, 1e-12);
        // Over the default obstacle threshold (0.1 m), but for the `small` scene's 0.06 m bumps,
        // which are in the truth for the evaluation to score as ground.
        EXPECT_GT(box.height, name == "small" ? 0.05 : 0.1);
        if (is_field_scene(name)) {
          // Within the 20 m around the path: x in [-4, 20], |y| <= 10.
          for (const auto& corner : box.footprint) {
            EXPECT_GE(corner.x(), -4.01);
            EXPECT_LE(corner.x(), 20.01);
            EXPECT_LE(std::abs(corner.y()), 10.0);
          }
        } else {
          // Obstacles stand ahead of the robot, 3-8 m out.
          for (const auto& corner : box.footprint) EXPECT_GT(corner.x(), 2.5);
          EXPECT_LT(box.center.x(), 8.0);
        }
      }
      const auto check_edge = [&](const HoleEdge& edge) {
        // The normal points from the robot (at the origin) into the hole.
        const double to_edge = std::atan2(edge.center.y(), edge.center.x());
        EXPECT_GT(std::cos(edge.normal_yaw - to_edge), 0.5);
        EXPECT_NEAR((edge.ends[1] - edge.ends[0]).norm(), edge.width, 1e-9);
        EXPECT_NEAR(((edge.ends[0] + edge.ends[1]) / 2 - edge.center).norm(), 0, 1e-9);
        // ends[0] is on the left seen from the robot looking along the normal.
        const Eigen::Vector2d n(std::cos(edge.normal_yaw), std::sin(edge.normal_yaw));
        const Eigen::Vector2d d = edge.ends[0] - edge.ends[1];
        EXPECT_GT(n.x() * d.y() - n.y() * d.x(), 0);
        EXPECT_NEAR(edge.base_height, scene.ground_height(edge.center), 1e-12);
      };
      for (const NegativeObstacle& hole : scene.truth().negatives) {
        check_edge(hole.edge);
        EXPECT_GE(hole.depth, 0.2);
        EXPECT_LE(hole.depth, 0.8);
      }
      for (const Trench& trench : scene.truth().trenches) {
        check_edge(trench.edge);
        EXPECT_GE(trench.span, 0.3);
        EXPECT_LE(trench.span, 1.5);
        ASSERT_TRUE(trench.depth.has_value());
      }
    }
  }
}

TEST(Scene, PresetsHoldWhatTheirNamesSay) {
  const auto count = [](const std::string& name) {
    const GroundTruth truth = Scene::preset(name, 7).truth();
    return std::array<std::size_t, 3>{truth.positives.size(), truth.negatives.size(),
                                      truth.trenches.size()};
  };
  EXPECT_EQ(count("flat"), (std::array<std::size_t, 3>{0, 0, 0}));
  EXPECT_EQ(count("slope"), (std::array<std::size_t, 3>{0, 0, 0}));
  EXPECT_EQ(count("rough"), (std::array<std::size_t, 3>{0, 0, 0}));
  EXPECT_EQ(count("regular"), (std::array<std::size_t, 3>{3, 0, 0}));
  EXPECT_EQ(count("inclined"), (std::array<std::size_t, 3>{4, 0, 0}));
  EXPECT_EQ(count("irregular"), (std::array<std::size_t, 3>{2, 1, 0}));
  EXPECT_EQ(count("complex"), (std::array<std::size_t, 3>{3, 1, 0}));
  EXPECT_EQ(count("pit"), (std::array<std::size_t, 3>{0, 1, 0}));
  EXPECT_EQ(count("dropoff"), (std::array<std::size_t, 3>{0, 1, 0}));
  EXPECT_EQ(count("trench"), (std::array<std::size_t, 3>{0, 0, 1}));
  EXPECT_EQ(count("tall"), (std::array<std::size_t, 3>{1, 0, 0}));
  EXPECT_GT(Scene::preset("tall", 7).truth().positives[0].height, 0.8);  // taller than the sensor
  const Scene inclined = Scene::preset("inclined", 3);
  for (const PositiveObstacle& box : inclined.truth().positives) {
    const double off_axis = std::min(std::abs(box.yaw), kPi / 2 - std::abs(box.yaw));
    EXPECT_GT(off_axis, 19.0 * kPi / 180) << "inclined boxes stand at an angle";
  }
}

TEST(Scene, SameSeedGivesTheSameSceneBitForBit) {
  for (const std::string name : {"complex", "rough", "irregular"}) {
    const Scene a = Scene::preset(name, 42), b = Scene::preset(name, 42),
                c = Scene::preset(name, 43);
    ASSERT_EQ(a.terrain().vertices.size(), b.terrain().vertices.size());
    EXPECT_TRUE(a.terrain().vertices == b.terrain().vertices) << name;
    EXPECT_TRUE(a.obstacles().vertices == b.obstacles().vertices) << name;
    EXPECT_TRUE(a.terrain().triangles == b.terrain().triangles) << name;
    EXPECT_FALSE(a.terrain().vertices == c.terrain().vertices &&
                 a.obstacles().vertices == c.obstacles().vertices)
        << name;
  }
}

TEST(Scene, UnknownPresetListsTheKnownNames) {
  try {
    Scene::preset("moon");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("moon"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("trench"), std::string::npos);
  }
}

TEST(Scene, InvalidSpecsAreRefusedNamingTheField) {
  SceneSpec spec;
  spec.boxes.push_back({{5, 0}, 1, -1, 0.5, 0});
  expect_error_mentions(spec, "boxes[0].width");

  spec = {};
  spec.pits.push_back({{5, 0}, 2, 2, 0.5, 0});
  spec.pits.push_back({{6, 0}, 2, 2, 0.5, 0});
  expect_error_mentions(spec, "pits[1] overlaps");

  spec = {};
  spec.pits.push_back({{5, 0}, 2, 2, 0.5, 0});
  spec.boxes.push_back({{5.5, 0.5}, 0.5, 0.5, 0.5, 0});
  expect_error_mentions(spec, "boxes[0] stands in or over a hole");

  spec = {};
  spec.trenches.push_back({{5, 0}, 0, 1.0, 0.5, 200});
  expect_error_mentions(spec, "trenches[0] does not fit");

  spec = {};
  spec.ground.roughness = std::nan("");
  expect_error_mentions(spec, "ground.roughness");
}

TEST(Scene, SlopeRisesAtItsGradeAndTiltsTheNormal) {
  const Scene scene = Scene::preset("slope");
  EXPECT_NEAR(scene.ground_height({1, 0}) - scene.ground_height({0, 0}), 0.15, 1e-12);
  EXPECT_NEAR(scene.ground_height({3, 2}) - scene.ground_height({3, -5}), 0.0, 1e-12);
  const Eigen::Vector3d n = scene.ground_normal({2, 1});
  EXPECT_NEAR(n.x(), -0.15 / std::sqrt(1 + 0.15 * 0.15), 1e-12);
  EXPECT_NEAR(n.y(), 0, 1e-12);
}

TEST(Scene, RoughGroundStaysWithinItsAmplitude) {
  const Scene scene = Scene::preset("rough", 5);
  const double amplitude = scene.spec().ground.roughness;
  double highest = 0;
  for (double x = -20; x <= 20; x += 0.37)
    for (double y = -20; y <= 20; y += 0.41) {
      const double z = scene.ground_height({x, y});
      EXPECT_LE(std::abs(z), amplitude + 1e-12);
      highest = std::max(highest, std::abs(z));
    }
  EXPECT_GT(highest, 0.4 * amplitude);
}

TEST(Scene, PitTruthIsItsNearEdge) {
  SceneSpec spec;
  spec.pits.push_back({{5, 0}, 2.0, 1.0, 0.4, 0});  // x from 4 to 6, y from -0.5 to 0.5
  const Scene scene(spec);
  ASSERT_EQ(scene.truth().negatives.size(), 1u);
  const NegativeObstacle& pit = scene.truth().negatives[0];
  EXPECT_NEAR((pit.edge.center - Eigen::Vector2d(4, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((pit.edge.ends[0] - Eigen::Vector2d(4, 0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((pit.edge.ends[1] - Eigen::Vector2d(4, -0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR(pit.edge.normal_yaw, 0, 1e-12);
  EXPECT_NEAR(pit.edge.width, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(pit.depth, 0.4);
  EXPECT_NEAR(scene.surface_height({5, 0}), -0.4, 1e-12);
  EXPECT_NEAR(scene.surface_height({3.9, 0}), 0, 1e-12);
}

TEST(Scene, TrenchAndDropoffTruth) {
  SceneSpec spec;
  spec.trenches.push_back({{5, 0}, 0.3, 0.9, 0.6, 20});
  spec.dropoffs.push_back({{12, 0}, 0.0, 0.5, 10});
  const Scene scene(spec);
  ASSERT_EQ(scene.truth().trenches.size(), 1u);
  const Trench& trench = scene.truth().trenches[0];
  EXPECT_NEAR((trench.edge.center - Eigen::Vector2d(5, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR(trench.edge.normal_yaw, 0.3, 1e-12);
  EXPECT_NEAR(trench.edge.width, 20, 1e-9);
  EXPECT_DOUBLE_EQ(trench.span, 0.9);
  EXPECT_DOUBLE_EQ(*trench.depth, 0.6);

  ASSERT_EQ(scene.truth().negatives.size(), 1u);
  const NegativeObstacle& drop = scene.truth().negatives[0];
  EXPECT_NEAR((drop.edge.center - Eigen::Vector2d(12, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((drop.edge.ends[0] - Eigen::Vector2d(12, 5)).norm(), 0, 1e-12);
  EXPECT_NEAR(drop.edge.width, 10, 1e-12);
  EXPECT_DOUBLE_EQ(drop.depth, 0.5);
  EXPECT_NEAR(scene.surface_height({20, 10}), -0.5, 1e-12);  // the lower side goes on
  EXPECT_NEAR(scene.surface_height({11, 10}), 0, 1e-12);
}

TEST(Scene, BoxTruthIsNormalised) {
  SceneSpec spec;
  spec.boxes.push_back({{5, 1}, 0.5, 1.2, 0.7, 0.2});  // width > length: the axes swap
  const Scene scene(spec);
  const PositiveObstacle& box = scene.truth().positives[0];
  EXPECT_DOUBLE_EQ(box.length, 1.2);
  EXPECT_DOUBLE_EQ(box.width, 0.5);
  EXPECT_NEAR(box.yaw, 0.2 + kPi / 2 - kPi, 1e-12);
  EXPECT_NEAR(box.center.z(), 0.35, 1e-12);
}

TEST(Scene, RockTruthEnclosesTheRockAboveTheGround) {
  SceneSpec spec;
  spec.rocks.push_back({{5, 0}, 1.2, 0.8, 0.6, 0.4, 9});
  const Scene scene(spec);
  const PositiveObstacle& rock = scene.truth().positives[0];
  EXPECT_NEAR(rock.height, 0.6, 1e-6);  // the apex sits at full height on flat ground
  EXPECT_LE(rock.length, 1.2 + 1e-9);
  EXPECT_GT(rock.length, 0.8);
  double highest = -1;
  for (const Eigen::Vector3f& v : scene.obstacles().vertices) {
    highest = std::max(highest, double(v.z()));
    if (v.z() < 0) continue;       // the sunk base ring
    for (int i = 0; i < 4; ++i) {  // inside every footprint edge
      const Eigen::Vector2d a = rock.footprint[i], b = rock.footprint[(i + 1) % 4];
      const Eigen::Vector2d p = v.head<2>().cast<double>();
      EXPECT_GE((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x(), -1e-5);
    }
  }
  EXPECT_NEAR(highest, rock.height, 1e-6);
}

}  // namespace
}  // namespace relief::sim
