#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "io/io_test_support.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io {
namespace {

using test::data_file;
using test::expect_same_cloud;
using test::sample_cloud;
using test::ScratchDir;
using test::throws_error;

const std::string kAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n";
const std::string kBinaryHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
    "property float y\nproperty float z\nend_header\n";

class PlyRoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(PlyRoundTrip, KeepsEveryValueAndField) {
  ScratchDir dir;
  for (std::size_t points : {0u, 1u, 50u, 3000u}) {
    const Cloud cloud = sample_cloud(points);
    const auto path = dir / ("cloud_" + std::to_string(points) + ".ply");
    write_ply(path, cloud, GetParam());
    expect_same_cloud(cloud, read_ply(path));
    expect_same_cloud(cloud, read_cloud(path));
  }
}

TEST_P(PlyRoundTrip, KeepsNanAndInfinity) {
  ScratchDir dir;
  Cloud cloud;
  cloud.data = {NAN, 1.0f, INFINITY, -INFINITY, 2.0f, 3.0f};
  write_ply(dir / "special.ply", cloud, GetParam());
  expect_same_cloud(cloud, read_ply(dir / "special.ply"));
}

INSTANTIATE_TEST_SUITE_P(AsciiAndBinary, PlyRoundTrip, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "binary" : "ascii"; });

TEST(Ply, WritesAStandardHeader) {
  ScratchDir dir;
  Cloud cloud;
  cloud.fields = {"x", "y", "z", "intensity"};
  cloud.data = {1, 2, 3, 0.5f};
  write_ply(dir / "a.ply", cloud, false);
  EXPECT_EQ(test::read_bytes(dir / "a.ply"),
            "ply\nformat ascii 1.0\ncomment written by relief\nelement vertex 1\n"
            "property float x\nproperty float y\nproperty float z\nproperty float intensity\n"
            "end_header\n1 2 3 0.5\n");
}

// Written by tests/data/io/make_reference_files.py with Python's struct module.
TEST(Ply, ReadsBigEndianWithFacesBeforeAndEdgesAfterVertices) {
  const Cloud c = read_ply(data_file("ply_big_endian_mesh.ply"));
  ASSERT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "ring", "t"}));
  EXPECT_EQ(c.data, (std::vector<float>{1.25f, -2.0f, 0.5f, 3, -7,     //
                                        1e10f, 4.0f, -1.5f, 250, 300,  //
                                        -0.75f, 0.125f, 2.0f, 0, -32768}));
}

TEST(Ply, ReadsMeshLabStyleAsciiWithCrlfAndFaces) {
  const Cloud c = read_ply(data_file("meshlab_ascii_mesh.ply"));
  ASSERT_EQ(c.fields,
            (std::vector<std::string>{"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"}));
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.data[2 * 9 + 2], 0.5f);
  EXPECT_EQ(c.data[3 * 9 + 6], 10.0f);
  EXPECT_EQ(c.data[3 * 9 + 8], 30.0f);
}

TEST(Ply, ReadsEveryScalarTypeName) {
  std::string body;
  auto put = [&body](auto v) { body.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(std::int8_t{-1});
  put(std::uint8_t{2});
  put(std::int16_t{-3});
  put(std::uint16_t{4});
  put(std::int32_t{-5});
  put(std::uint32_t{6});
  put(-7.0f);
  put(8.0);
  put(std::int8_t{-9});
  put(std::uint8_t{10});
  put(std::int16_t{-11});
  put(std::uint16_t{12});
  put(std::int32_t{-13});
  put(std::uint32_t{14});
  put(-15.0f);
  put(16.0);
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
      "property char x\nproperty uchar y\nproperty short z\nproperty ushort a\n"
      "property int b\nproperty uint c\nproperty float d\nproperty double e\n"
      "property int8 f\nproperty uint8 g\nproperty int16 h\nproperty uint16 i\n"
      "property int32 j\nproperty uint32 k\nproperty float32 l\nproperty float64 m\n"
      "end_header\n" +
      body;
  const Cloud c = parse_ply(text, "types.ply");
  ASSERT_EQ(c.channels(), 16u);
  for (std::size_t i = 0; i < 16; ++i)
    EXPECT_EQ(c.data[i], (i % 2 == 0 ? -1.0f : 1.0f) * static_cast<float>(i + 1)) << i;
}

TEST(Ply, SkipsListPropertiesInAsciiVertices) {
  const Cloud c = parse_ply(
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float z\nproperty list uchar int ids\n"
      "property float x\nproperty float y\nend_header\n3 2 7 8 1 2\n6 0 4 5\n",
      "list.ply");
  EXPECT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(c.data, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

// --- bad files ------------------------------------------------------------------------------

TEST(PlyErrors, TruncatedBinary) {
  std::string bytes = kBinaryHeader + std::string(20, '\0');
  EXPECT_TRUE(throws_error([&] { parse_ply(bytes, "short.ply"); }, {"short.ply: byte"}));
  // A face list that claims more indices than the file holds.
  bytes =
      "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar int v\n"
      "element vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "\xff" +
      std::string(8, '\0');
  EXPECT_TRUE(throws_error([&] { parse_ply(bytes, "list.ply"); }, {"list.ply: byte", "list"}));
}

TEST(PlyErrors, HugeDeclaredCounts) {
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    const std::string bytes = "ply\nformat " + std::string(format) +
                              " 1.0\nelement vertex 1000000000000\nproperty float x\n"
                              "property float y\nproperty float z\nend_header\n1 2 3\n";
    EXPECT_TRUE(throws_error([&] { parse_ply(bytes, "huge.ply"); }, {"huge.ply", "1000000000000"}))
        << format;
  }
  // Many faces of zero properties cost nothing and must not loop for ever.
  EXPECT_EQ(parse_ply("ply\nformat binary_little_endian 1.0\nelement nothing 18446744073709551615\n"
                      "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                      "end_header\n",
                      "empty.ply")
                .size(),
            0u);
}

TEST(PlyErrors, Garbage) {
  EXPECT_TRUE(throws_error([] { parse_ply("PK\x03\x04 zip", "archive.ply"); }, {"archive.ply:1:"}));
  EXPECT_TRUE(
      throws_error([] { parse_ply("ply\nformat ascii 1.0\nelement vertex 1\n", "eof.ply"); },
                   {"eof.ply", "end_header"}));
  EXPECT_TRUE(throws_error([] { parse_ply("ply\nformat ascii 1.0\nfoo\nend_header\n", "foo.ply"); },
                           {"foo.ply:3:", "'foo'"}));
  EXPECT_TRUE(throws_error(
      [] {
        parse_ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
                  "t.ply");
      },
      {"t.ply:4:", "'quad'"}));
  EXPECT_TRUE(throws_error(
      [] {
        parse_ply("ply\nformat ascii 1.0\nelement v 1\nproperty list float int x\nend_header\n",
                  "t.ply");
      },
      {"t.ply:4:", "integer"}));
  EXPECT_TRUE(
      throws_error([] { parse_ply("ply\nformat utf8 1.0\nend_header\n", "f.ply"); }, {"f.ply:2:"}));
  EXPECT_TRUE(throws_error([] { parse_ply("ply\nproperty float x\nend_header\n", "p.ply"); },
                           {"p.ply:2:", "before any element"}));
}

TEST(PlyErrors, MissingXOrVertex) {
  EXPECT_TRUE(throws_error(
      [] {
        parse_ply(
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float y\nproperty float z\n"
            "end_header\n",
            "nox.ply");
      },
      {"nox.ply:3:", "no x field"}));
  EXPECT_TRUE(throws_error(
      [] { parse_ply("ply\nformat ascii 1.0\nelement face 0\nend_header\n", "nov.ply"); },
      {"nov.ply", "no vertex"}));
}

TEST(PlyErrors, AsciiBodyProblemsGiveTheLine) {
  EXPECT_TRUE(throws_error([] { parse_ply(kAsciiHeader + "1 2 3\n4 x 6\n", "w.ply"); },
                           {"w.ply:9:", "'x'"}));
  EXPECT_TRUE(
      throws_error([] { parse_ply(kAsciiHeader + "1 2 3\n4 5\n", "c.ply"); }, {"c.ply:9:"}));
  EXPECT_TRUE(throws_error([] { parse_ply(kAsciiHeader + "1 2 3\n4 5 6 7\n", "c.ply"); },
                           {"c.ply:9:", "found 4"}));
  EXPECT_TRUE(
      throws_error([] { parse_ply(kAsciiHeader + "1 2 3\n", "t.ply"); }, {"t.ply", "truncated"}));
  EXPECT_TRUE(throws_error([] { parse_ply(kAsciiHeader + "1 2 3\n4 5 6\n7 8 9\n", "m.ply"); },
                           {"m.ply:10:", "after the last element"}));
  EXPECT_TRUE(throws_error(
      [] {
        parse_ply(
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nproperty list uchar int l\nend_header\n1 2 3 5 1 2\n",
            "l.ply");
      },
      {"l.ply:9:", "list longer"}));
}

}  // namespace
}  // namespace relief::io
