// Issue 15 ("Hostile inputs, second round"): small files that asked for unbounded work, and
// messages that named the wrong problem. Each test failed before its fix.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "io/io_test_support.hpp"
#include "relief/config.hpp"
#include "relief/io/config_io.hpp"

namespace relief::io {
namespace {

using test::ScratchDir;
using test::throws_error;
using test::write_bytes;

std::string pcd_header(const std::string& counts, std::size_t points, const char* data) {
  return "VERSION 0.7\nFIELDS x y z w\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT " + counts + "\nWIDTH " +
         std::to_string(points) + "\nHEIGHT 1\nPOINTS " + std::to_string(points) + "\nDATA " + data + "\n";
}

// Item 8: a header of 0 points whose last field has COUNT 20,000,000 laid out 20 M channel names
// and slots (1.8-3.2 GB, 13-58 s). The values per point are now capped before any is laid out.
TEST(HostileInput, ACountPastTheValuesPerPointCapIsRefusedAtOnce) {
  const std::string count = std::to_string(kMaxValuesPerPoint);  // + 3 for x y z: one too many
  const std::string file = pcd_header("1 1 1 " + count, 0, "binary") + std::string(8 * kMaxValuesPerPoint, ' ');
  EXPECT_TRUE(throws_error([&] { parse_pcd(file, "wide.pcd"); }, {"wide.pcd:2", "COUNT " + count, "4096"}));
  // A file that is truly 20 MB: refused in well under a second.
  const std::string huge = pcd_header("1 1 1 20000000", 0, "binary") + std::string(20'000'000, '\0');
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(throws_error([&] { parse_pcd(huge, "huge.pcd"); }, {"huge.pcd:2", "COUNT 20000000"}));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  // Just under the cap is still read.
  const std::string widest = std::to_string(kMaxValuesPerPoint - 3);
  EXPECT_EQ(parse_pcd(pcd_header("1 1 1 " + widest, 0, "binary") + std::string(8 * kMaxValuesPerPoint, ' '), "ok.pcd")
                .channels(),
            kMaxValuesPerPoint);
}

// The same cap for PLY: the properties of one element.
TEST(HostileInput, APlyElementPastTheValuesPerPointCapIsRefused) {
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                       "property float y\nproperty float z\n";
  for (std::size_t k = 3; k < kMaxValuesPerPoint; ++k) header += "property float p" + std::to_string(k) + "\n";
  EXPECT_EQ(parse_ply(header + "end_header\n", "ok.ply").channels(), kMaxValuesPerPoint);
  EXPECT_TRUE(throws_error([&] { parse_ply(header + "property float one_more\nend_header\n", "wide.ply"); },
                           {"wide.ply:" + std::to_string(4 + kMaxValuesPerPoint), "more than 4096 properties"}));
}

Cloud zeros(std::size_t points) {
  Cloud c;
  c.data.assign(points * 3, 0.0f);
  return c;
}

// Item 9: a 13.6 MB binary_compressed PCD decoded to 100 M points (4.7 GB, 133 s). Every reader
// now refuses a cloud over ReadLimits::max_points (input.max_points) before decoding it.
TEST(HostileInput, CloudsOverMaxPointsAreRefusedBeforeDecoding) {
  ScratchDir dir;
  ReadLimits limits;
  limits.max_points = 999;
  const Cloud cloud = zeros(1000);
  for (const auto encoding : {PcdEncoding::ascii, PcdEncoding::binary, PcdEncoding::binary_compressed}) {
    write_pcd(dir / "c.pcd", cloud, encoding);
    EXPECT_TRUE(throws_error([&] { read_cloud(dir / "c.pcd", limits); },
                             {"c.pcd:", "1000 points is more than input.max_points = 999", "--max-points"}));
    EXPECT_EQ(read_cloud(dir / "c.pcd").size(), 1000u);  // the default cap is far above
  }
  for (const bool binary : {false, true}) {
    write_ply(dir / "c.ply", cloud, binary);
    EXPECT_TRUE(throws_error([&] { read_cloud(dir / "c.ply", limits); }, {"c.ply:", "1000 points"}));
  }
  write_kitti_bin(dir / "c.bin", cloud);
  EXPECT_TRUE(throws_error([&] { read_cloud(dir / "c.bin", limits); }, {"c.bin", "1000 points"}));
  EXPECT_TRUE(throws_error([&] { parse_kitti_bin(std::string(16000, '\0'), "m.bin", limits); }, {"m.bin", "1000"}));
  limits.max_points = 1000;
  EXPECT_EQ(read_cloud(dir / "c.bin", limits).size(), 1000u);

  // The case in small: 100 M points of zeros compress to a few hundred kilobytes of LZF;
  // the header alone is refused with the default cap, without allocating the 1.2 GB.
  const std::string header = pcd_header("1 1 1 1", 100'000'000, "binary_compressed");
  EXPECT_TRUE(throws_error([&] { parse_pcd(header + std::string(64, '\0'), "big.pcd"); },
                           {"big.pcd:9", "100000000 points is more than input.max_points = 10000000"}));
}

TEST(HostileInput, TheDefaultCapIsTheConfigDefaultAndAbove128BeamScans) {
  Config c;
  EXPECT_EQ(ReadLimits{}.max_points, std::size_t(c.input.max_points));
  EXPECT_GT(ReadLimits{}.max_points, 2u * 7200u * 128u);  // dual returns, 0.05° steps, 128 beams
  EXPECT_TRUE(throws_error([&] { set_parameter(c, "input.max_points", "0"); }, {"input.max_points"}));
}

// Item 14: a list length of 2^40 was reported as "negative list length".
TEST(HostileInput, APlyListPast32BitsSaysSo) {
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int v\nend_header\n";
  EXPECT_TRUE(throws_error([&] { parse_ply(header + "1099511627776 1 2 3\n", "l.ply"); },
                           {"l.ply:10", "more than 2^32 - 1"}));
  EXPECT_TRUE(throws_error([&] { parse_ply(header + "-3 1 2 3\n", "n.ply"); }, {"n.ply:10", "negative list length"}));
  const std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\nproperty list uint64 int v\n"
                             "end_header\n";
  std::string count(8, '\0');
  count[5] = 1;  // 2^40, little-endian
  EXPECT_TRUE(throws_error([&] { parse_ply(binary + count + std::string(16, '\0'), "b.ply"); },
                           {"b.ply: byte", "more than 2^32 - 1"}));
}

// Item 12: duplicate keys and a second document were taken without a word (the last value won,
// the second document was dropped).
TEST(HostileInput, YamlKeysGivenTwiceAndSecondDocumentsAreRefused) {
  Config c;
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist: 0.1\n  th_dist: 0.2\n", "d.yaml", c); },
                           {"d.yaml:3", "ground.th_dist", "twice", "line 2"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist: 0.1\nground.th_dist: 0.2\n", "e.yaml", c); },
                           {"e.yaml:3", "ground.th_dist", "twice"}));
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("ground:\n  th_dist: 0.1\n---\nmap:\n  length: 30\n", "s.yaml", c); },
                           {"s.yaml", "second YAML document"}));
  // A key in two different groups is no duplicate.
  apply_config_yaml("ground:\n  min_support: 9\ncluster:\n  min_cells: 9\nnegative:\n  min_cells: 7\n", "ok.yaml", c);
  EXPECT_EQ(c.negative.min_cells, 7);
}

// yaml-cpp 0.7's LoadAll loops on a lone "," pushing null documents until memory runs out (found
// by fuzz_config after the second-document check came in); relief asks for two documents at most.
TEST(HostileInput, ALoneCommaIsRefusedInsteadOfFillingMemory) {
  Config c;
  EXPECT_TRUE(throws_error([&] { apply_config_yaml("\n,\n", "comma.yaml", c); }, {"comma.yaml:"}));
  apply_config_yaml("map:\n  length: 30\n...\n", "end.yaml", c);  // an explicit end is one document
  EXPECT_EQ(c.map.length, 30);
}

// Item 14: brackets nested 100,000 deep were reported as "bad file" (or overflowed the stack).
TEST(HostileInput, DeeplyNestedYamlIsRefusedNamingTheLine) {
  Config c;
  const std::string deep = "ground:\n  th_dist: " + std::string(100000, '[') + "\n";
  EXPECT_TRUE(throws_error([&] { apply_config_yaml(deep, "deep.yaml", c); }, {"deep.yaml:2", "nested deeper than 64"}));
  // Brackets in comments and quoted text do not count.
  apply_config_yaml("# " + std::string(100, '[') + "\nsensor:\n  name: \"" + std::string(100, '{') + "\"\n", "q.yaml", c);
  EXPECT_EQ(c.sensor.name, std::string(100, '{'));
  // Nor after an escaped quote inside double quotes, as the dump writes a name that holds one
  // (found by fuzz_config: an accepted config whose dump was refused on reading it back).
  Config named;
  named.sensor.name = "a\"" + std::string(100, '[');
  Config back;
  apply_config_yaml(dump_config_yaml(named), "dump.yaml", back);
  EXPECT_EQ(back.sensor.name, named.sensor.name);
}

}  // namespace
}  // namespace relief::io
