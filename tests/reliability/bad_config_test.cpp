// Bad configuration: every value that cannot work is refused with a relief::Error naming its key,
// through set_parameter, validate and the constructors, before anything is allocated.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>

#include "reliability_support.hpp"

using namespace relief;
using namespace relief::test;

namespace {

// The message of the relief::Error that `f` throws; fails the test when it throws none.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no relief::Error";
  return "";
}

bool is_text_key(const std::string& key) { return key == "sensor.name" || key == "backend"; }

}  // namespace

TEST(BadConfig, EveryNumericKeyRefusesNonNumbersNamingItself) {
  for (const ParameterInfo& p : parameter_table()) {
    if (is_text_key(p.key)) continue;
    for (const char* value : {"nan", "inf", "-inf", "1e400", "-1e9", "", "0.1x", "ten"}) {
      if (is_list_parameter(p.key) && std::string(value).empty()) continue;  // an empty list: none
      Config config;
      const std::string message = error_of([&] { set_parameter(config, p.key, value); });
      EXPECT_NE(message.find(p.key), std::string::npos) << p.key << " = '" << value << "': " << message;
      EXPECT_EQ(get_parameter(config, p.key), p.default_value) << p.key << " changed by a refused value";
    }
  }
}

TEST(BadConfig, ANonPositiveResolutionIsRefusedEverywhere) {
  for (const char* value : {"0", "-0.1", "-1e-9"}) {
    Config config;
    EXPECT_NE(error_of([&] { set_parameter(config, "map.resolution", value); }).find("map.resolution"),
              std::string::npos);
  }
  for (double resolution : {0.0, -0.1, double(NAN), double(INFINITY)}) {
    SCOPED_TRACE(resolution);
    Config config;
    config.map.resolution = resolution;
    EXPECT_NE(error_of([&] { validate(config); }).find("map.resolution"), std::string::npos);
    EXPECT_NE(error_of([&] { Pipeline pipeline(config); }).find("map.resolution"), std::string::npos);
    EXPECT_NE(error_of([&] { Mapper mapper(config); }).find("map.resolution"), std::string::npos);
    EXPECT_NE(error_of([&] { ElevationMap map(resolution, 20.0); }).find("map.resolution"), std::string::npos);
  }
}

TEST(BadConfig, MapsTooLargeAreRefusedBeforeAllocating) {
  const std::int64_t resident_before = resident_bytes();
  const auto start = std::chrono::steady_clock::now();
  Config huge;  // 10 km at 1 mm: 1e14 cells, 2 PB of layers
  huge.map.length = 1e4;
  huge.map.resolution = 1e-3;
  const std::string message = error_of([&] { Pipeline pipeline(huge); });
  EXPECT_NE(message.find("map.length"), std::string::npos) << message;
  EXPECT_NE(message.find("map.max_cells"), std::string::npos) << message;

  Config capped;  // the default 20 m map is 40,000 cells
  capped.map.max_cells = 39999;
  EXPECT_NE(error_of([&] { Pipeline pipeline(capped); }).find("map.max_cells"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_LT(resident_bytes() - resident_before, 4 << 20);

  capped.map.max_cells = 40000;
  EXPECT_NO_THROW(Pipeline pipeline(capped));
}

// Cell indices are 32-bit throughout (Mapper's per-point slots, Grid::index, the clustering
// labels), so a cap above 2^31 - 1 cells lets through maps whose indices overflow.
TEST(BadConfig, TheCellCapStaysWithinWhatTheIndicesAddress) {
  Config config;
  config.map.max_cells = 1e10;  // within the key's documented range
  config.map.length = 5000;     // 50,000 x 50,000 cells at 0.1 m: 2.5e9 > 2^31 - 1
  EXPECT_THROW(validate(config), Error);
}

TEST(BadConfig, InconsistentGeometryIsRefusedNamingTheKey) {
  struct Case {
    const char* key;
    std::function<void(Config&)> spoil;
  };
  const std::vector<Case> cases = {
      {"robot.ground_clearance", [](Config& c) { c.robot.ground_clearance = c.robot.sensor_height + 0.1; }},
      {"sensor.min_range", [](Config& c) { c.sensor.min_range = c.sensor.max_range; }},
      {"mapper.min_variance", [](Config& c) { c.mapper.min_variance = c.mapper.max_variance; }},
      {"ground.tile_size", [](Config& c) { c.ground.tile_size = 2 * c.map.resolution; }},
      {"robot.wheelbase", [](Config& c) { c.robot.wheelbase = 0; }},
      {"robot.wheel_radius", [](Config& c) { c.robot.wheel_radius = -0.15; }},
      {"robot.sensor_height", [](Config& c) { c.robot.sensor_height = 0; }},
      {"robot.max_step_height", [](Config& c) { c.robot.max_step_height = -0.1; }},
      {"backend", [](Config& c) { c.backend = "cuda"; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    Config config;
    c.spoil(config);
    EXPECT_NE(error_of([&] { validate(config); }).find(c.key), std::string::npos);
    EXPECT_NE(error_of([&] { Pipeline pipeline(config); }).find(c.key), std::string::npos);
  }
}

// validate() asks for a ground tile of at least three cells; exactly three must pass, whatever
// the rounding of 3 * resolution (3 * 0.1 is 0.30000000000000004 in binary).
TEST(BadConfig, ATileOfExactlyThreeCellsIsAccepted) {
  for (const auto& [resolution, tile] : {std::pair{"0.1", "0.3"}, {"0.05", "0.15"}, {"0.2", "0.6"}}) {
    SCOPED_TRACE(testing::Message() << tile << " m tiles of " << resolution << " m cells");
    Config config;
    set_parameter(config, "map.resolution", resolution);
    set_parameter(config, "ground.tile_size", tile);
    EXPECT_NO_THROW(validate(config));
  }
}

// The smallest maps the ranges allow still run a frame end to end.
TEST(BadConfig, DegenerateButValidMapsRunAFrame) {
  const Drive drive = simulate_drive("complex", 2, 1);
  struct Case {
    double resolution, length, tile_size;
  };
  for (const Case& c : {Case{10, 0.1, 30}, Case{0.1, 0.3, 0.31}, Case{1.0, 3.0, 3.0}, Case{0.05, 2.0, 0.2}}) {
    SCOPED_TRACE(testing::Message() << c.resolution << " m cells, " << c.length << " m map");
    Config config = drive.config;
    config.map.resolution = c.resolution;
    config.map.length = c.length;
    config.ground.tile_size = c.tile_size;
    Pipeline pipeline(config);
    EXPECT_NO_THROW(pipeline.process(view(drive.clouds[0]), drive.poses[0]));
    EXPECT_GE(pipeline.map().size(), 1);
  }
}

TEST(BadConfig, TheBodyBoxTakesSixOrderedFiniteNumbers) {
  Config config;
  set_parameter(config, "robot.body", "-2.8,-1.5,-1.73,2.2,1.5,0.1");
  EXPECT_EQ(config.robot.body, (std::vector<double>{-2.8, -1.5, -1.73, 2.2, 1.5, 0.1}));
  EXPECT_EQ(get_parameter(config, "robot.body"), "-2.8,-1.5,-1.73,2.2,1.5,0.1");
  set_parameter(config, "robot.body", "[ -1, -1, -1, 1, 1, 1 ]");
  EXPECT_EQ(config.robot.body, (std::vector<double>{-1, -1, -1, 1, 1, 1}));
  for (const char* bad : {"1,2,3", "0,0,0,1,1,1,1", "1,0,0,0,1,1", "0,0,1,1,1,0", "0,0,0,1,1,nan", "0,0,0,1,1,",
                          "0,0,0,1,x,1", "0,0,0,1,1,1e400"}) {
    Config c;
    const std::string message = error_of([&] { set_parameter(c, "robot.body", bad); });
    EXPECT_NE(message.find("robot.body"), std::string::npos) << bad << ": " << message;
    EXPECT_TRUE(c.robot.body.empty()) << bad;
  }
  EXPECT_NE(error_of([&] {
              Config c;
              set_parameter(c, "robot.body", "2,0,0,1,1,1");
            }).find("x_min 2 is above x_max 1"),
            std::string::npos);
  set_parameter(config, "robot.body", "");
  EXPECT_TRUE(config.robot.body.empty());
  Config direct;
  direct.robot.body = {0, 0, 0, 1, 1};
  EXPECT_NE(error_of([&] { validate(direct); }).find("robot.body"), std::string::npos);
}
