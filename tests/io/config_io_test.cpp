#include "relief/io/config_io.hpp"

#include <gtest/gtest.h>

#include <string>

#include "io/io_test_support.hpp"
#include "relief/config.hpp"

namespace relief::io {
namespace {

using test::data_file;
using test::throws_error;

TEST(ConfigYaml, NestedMapsSetDottedKeys) {
  Config c;
  apply_config_yaml(
      "ground:\n  th_dist: 0.07\n  n_iter: 5\nmap: {resolution: 0.2}\nbackend: opencl\n", "c.yaml",
      c);
  EXPECT_DOUBLE_EQ(c.ground.th_dist, 0.07);
  EXPECT_EQ(c.ground.n_iter, 5);
  EXPECT_DOUBLE_EQ(c.map.resolution, 0.2);
  EXPECT_EQ(c.backend, "opencl");
  EXPECT_DOUBLE_EQ(c.ground.th_seeds, GroundConfig{}.th_seeds);  // untouched keys keep defaults
}

TEST(ConfigYaml, LoadsAFile) {
  Config c;
  load_config(data_file("config.yaml"), c);
  EXPECT_DOUBLE_EQ(c.map.resolution, 0.2);
  EXPECT_DOUBLE_EQ(c.map.length, 30.0);
  EXPECT_DOUBLE_EQ(c.ground.th_dist, 0.07);
  EXPECT_EQ(c.sensor.name, "vlp16");
}

TEST(ConfigYaml, EmptyDocumentChangesNothing) {
  Config c;
  apply_config_yaml("# only a comment\n", "c.yaml", c);
  const Config defaults;
  EXPECT_EQ(dump_config_yaml(c), dump_config_yaml(defaults));
}

TEST(ConfigYaml, UnknownKeyNamesFileLineAndKey) {
  Config c;
  EXPECT_TRUE(throws_error(
      [&] {
        apply_config_yaml("map:\n  resolution: 0.1\nground:\n  th_dits: 0.1\n", "my.yaml", c);
      },
      {"my.yaml:4:", "ground.th_dits"}));
}

TEST(ConfigYaml, BadValuesNameTheKey) {
  Config c;
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist: fast\n", "v.yaml", c); },
                           {"v.yaml:2:", "ground.th_dist"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist: [1, 2]\n", "s.yaml", c); },
                           {"s.yaml:2:", "ground.th_dist", "list"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist:\n", "n.yaml", c); },
                           {"n.yaml:2:", "ground.th_dist"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("- 1\n- 2\n", "top.yaml", c); },
                           {"top.yaml:1:", "map"}));
}

TEST(ConfigYaml, SyntaxErrorsGiveTheLine) {
  Config c;
  EXPECT_TRUE(throws_error(
      [&] { apply_config_yaml("map:\n  resolution: 0.1\n  length: [1, 2\n", "x.yaml", c); },
      {"x.yaml:"}));
  EXPECT_TRUE(throws_error(
      [&] { apply_config_yaml("map:\n  resolution: 0.1\n bad indent: 1\n", "i.yaml", c); },
      {"i.yaml:3:"}));
  EXPECT_TRUE(throws_error(
      [] {
        Config d;
        load_config("/no/such/config.yaml", d);
      },
      {"/no/such/config.yaml"}));
}

TEST(ConfigYaml, DumpListsEveryParameterWithMeaningAndDefault) {
  Config c;
  c.ground.th_dist = 0.125;
  const std::string text = dump_config_yaml(c);
  EXPECT_NE(text.find("\nground:\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n  th_dist: 0.125  # "), std::string::npos) << text;
  for (const auto& p : parameter_table()) {
    const auto leaf = p.key.substr(p.key.rfind('.') + 1);
    EXPECT_NE(text.find(leaf + ": "), std::string::npos) << p.key;
    EXPECT_NE(text.find(p.description + " (default " + p.default_value + ")"), std::string::npos)
        << p.key;
  }
}

TEST(ConfigYaml, DumpReadsBackToTheSameConfig) {
  Config c;
  c.ground.th_dist = 0.125;
  c.ground.n_iter = 7;
  c.map.length = 33.3;
  c.backend = "auto";
  c.sensor.name = "my sensor: #1 \"q\" \\ \n\t";  // needs quoting and escapes in YAML
  Config back;
  apply_config_yaml(dump_config_yaml(c), "dump.yaml", back);
  for (const auto& p : parameter_table())
    EXPECT_EQ(get_parameter(back, p.key), get_parameter(c, p.key)) << p.key;
}

TEST(ConfigYaml, TheBodyBoxIsAListAndRoundTrips) {
  Config c;
  apply_config_yaml("robot:\n  body: [-2.8, -1.5, -1.73, 2.2, 1.5, 0.1]\n", "b.yaml", c);
  EXPECT_EQ(c.robot.body, (std::vector<double>{-2.8, -1.5, -1.73, 2.2, 1.5, 0.1}));
  Config back;
  apply_config_yaml(dump_config_yaml(c), "dump.yaml", back);
  EXPECT_EQ(back.robot.body, c.robot.body);
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("robot:\n  body: [1, 0, 0, 0, 1, 1]\n", "o.yaml", c); },
                           {"o.yaml:2:", "robot.body", "x_min"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("robot:\n  body: [[1, 2]]\n", "l.yaml", c); },
                           {"l.yaml:2:", "robot.body", "a list of numbers"}));
}

}  // namespace
}  // namespace relief::io
