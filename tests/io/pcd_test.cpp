#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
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

const std::string kHeaderXyz =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";

std::string floats_le(std::initializer_list<float> values) {
  std::string out;
  for (float v : values) out.append(reinterpret_cast<const char*>(&v), sizeof(v));
  return out;
}

class PcdRoundTrip : public ::testing::TestWithParam<PcdEncoding> {};

TEST_P(PcdRoundTrip, KeepsEveryValueAndField) {
  ScratchDir dir;
  for (std::size_t points : {0u, 1u, 50u, 3000u}) {
    const Cloud cloud = sample_cloud(points);
    const auto path = dir / ("cloud_" + std::to_string(points) + ".pcd");
    write_pcd(path, cloud, GetParam());
    expect_same_cloud(cloud, read_pcd(path));
    expect_same_cloud(cloud, read_cloud(path));
  }
}

TEST_P(PcdRoundTrip, KeepsNanAndInfinity) {
  ScratchDir dir;
  Cloud cloud;
  cloud.data = {NAN, 1.0f, INFINITY, -INFINITY, 2.0f, 3.0f};
  write_pcd(dir / "special.pcd", cloud, GetParam());
  expect_same_cloud(cloud, read_pcd(dir / "special.pcd"));
}

// Issue 15, item 11: the map PCD keeps float32 coordinates relative to its VIEWPOINT, so the
// viewpoint must come back with every digit (it was written as 0 0 0 1 0 0 0 and never read).
TEST_P(PcdRoundTrip, KeepsTheViewpointWithEveryDigit) {
  ScratchDir dir;
  Cloud cloud = sample_cloud(5);
  cloud.viewpoint = {99999744.0, -1e8 - 0.1, 1000448.0, 1, 0, 0, 0};
  write_pcd(dir / "far.pcd", cloud, GetParam());
  const Cloud back = read_pcd(dir / "far.pcd");
  expect_same_cloud(cloud, back);
  EXPECT_EQ(back.viewpoint, cloud.viewpoint);
}

std::string encoding_name(const ::testing::TestParamInfo<PcdEncoding>& info) {
  switch (info.param) {
    case PcdEncoding::ascii:
      return "ascii";
    case PcdEncoding::binary:
      return "binary";
    case PcdEncoding::binary_compressed:
      return "binary_compressed";
  }
  return "unknown";
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, PcdRoundTrip,
                         ::testing::Values(PcdEncoding::ascii, PcdEncoding::binary,
                                           PcdEncoding::binary_compressed),
                         encoding_name);

TEST(Pcd, WritesTheHeaderPclWrites) {
  ScratchDir dir;
  Cloud cloud;
  cloud.fields = {"x", "y", "z", "intensity"};
  cloud.data = {1.0f, 2.0f, 3.0f, 0.5f};
  write_pcd(dir / "a.pcd", cloud, PcdEncoding::ascii);
  EXPECT_EQ(test::read_bytes(dir / "a.pcd"),
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            "FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
            "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3 0.5\n");
}

// Reference files: hand-written ascii in PCL's layout, binary ones written by
// tests/data/io/make_reference_files.py (Python's struct module, LZF assembled by hand).
TEST(Pcd, ReadsPclAsciiFile) {
  const Cloud c = read_pcd(data_file("pcl_ascii_xyzi.pcd"));
  ASSERT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "intensity"}));
  ASSERT_EQ(c.size(), 3u);
  EXPECT_FLOAT_EQ(c.data[0], 0.93773f);
  EXPECT_FLOAT_EQ(c.data[3], 4.2108e+06f);
  EXPECT_FLOAT_EQ(c.data[5], 0.35641f);
  EXPECT_TRUE(std::isnan(c.data[8]));
  EXPECT_EQ(c.data[11], 0.0f);
}

TEST(Pcd, ReadsOldPclBinaryWithPaddingField) {
  const Cloud c = read_pcd(data_file("pcl_binary_xyz_padded.pcd"));
  EXPECT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z"}));  // "_" is dropped
  EXPECT_EQ(c.data, (std::vector<float>{1, 2, 3, -1.5f, 0.25f, 8, 100, -200, 0.5f}));
}

TEST(Pcd, ReadsOrganizedPclBinaryXyzrgb) {
  const Cloud c = read_pcd(data_file("pcl_binary_xyzrgb_organized.pcd"));
  ASSERT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "rgb"}));
  ASSERT_EQ(c.size(), 4u);  // WIDTH 2 * HEIGHT 2
  EXPECT_TRUE(std::isnan(c.data[4]));
  std::uint32_t green = 0;
  std::memcpy(&green, &c.data[2 * 4 + 3], sizeof(green));  // PCL's packed float colour
  EXPECT_EQ(green, 0x00ff00u);
  EXPECT_EQ(c.data[12], 0.0f);
  EXPECT_EQ(c.data[14], 4.0f);
}

TEST(Pcd, ReadsPclBinaryCompressed) {
  const Cloud c = read_pcd(data_file("pcl_binary_compressed_xyzi.pcd"));
  ASSERT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "intensity"}));
  ASSERT_EQ(c.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const float k = static_cast<float>(i + 1);
    EXPECT_EQ(c.data[i * 4 + 0], k);
    EXPECT_EQ(c.data[i * 4 + 1], -k);
    EXPECT_EQ(c.data[i * 4 + 2], std::ldexp(1.0f, -static_cast<int>(i) - 1));
    EXPECT_EQ(c.data[i * 4 + 3], 7.0f);
  }
}

TEST(Pcd, ReadsOldV06HeaderWithoutCount) {
  const Cloud c = read_pcd(data_file("old_v06_header.pcd"));
  ASSERT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "rgba"}));
  EXPECT_EQ(c.data, (std::vector<float>{1, 2, 3, 4278190080.0f, -4.5f, 0.5f, 6, 255}));
}

TEST(Pcd, PutsXyzFirstAndKeepsOtherFieldsInFileOrder) {
  const std::string text =
      "FIELDS intensity z ring x y\nSIZE 4 4 2 4 4\nTYPE F F U F F\nCOUNT 1 1 1 1 1\n"
      "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n9 3 7 1 2\n";
  const Cloud c = parse_pcd(text, "reordered.pcd");
  EXPECT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "intensity", "ring"}));
  EXPECT_EQ(c.data, (std::vector<float>{1, 2, 3, 9, 7}));
}

TEST(Pcd, ReadsEveryTypeSizeAndCountInBinary) {
  // x:F4 y:F8 z:I2 a:U1 b:I1 c:U2 d:I4 e:U4 f:I8 g:U8 h:F4 COUNT 3
  std::string body;
  auto put = [&body](auto v) { body.append(reinterpret_cast<const char*>(&v), sizeof(v)); };
  put(1.5f);
  put(-2.25);
  put(std::int16_t{-3});
  put(std::uint8_t{200});
  put(std::int8_t{-100});
  put(std::uint16_t{60000});
  put(std::int32_t{-70000});
  put(std::uint32_t{4000000000u});
  put(std::int64_t{-(std::int64_t{1} << 40)});
  put(std::uint64_t{1} << 63);
  put(1.0f);
  put(2.0f);
  put(3.0f);
  const std::string text =
      "VERSION 0.7\nFIELDS x y z a b c d e f g h\nSIZE 4 8 2 1 1 2 4 4 8 8 4\n"
      "TYPE F F I U I U I U I U F\nCOUNT 1 1 1 1 1 1 1 1 1 1 3\nWIDTH 1\nHEIGHT 1\n"
      "POINTS 1\nDATA binary\n" +
      body;
  const Cloud c = parse_pcd(text, "types.pcd");
  EXPECT_EQ(c.fields, (std::vector<std::string>{"x", "y", "z", "a", "b", "c", "d", "e", "f", "g",
                                                "h_0", "h_1", "h_2"}));
  EXPECT_EQ(c.data, (std::vector<float>{1.5f, -2.25f, -3, 200, -100, 60000, -70000, 4e9f,
                                        -1099511627776.0f, 9223372036854775808.0f, 1, 2, 3}));
}

TEST(Pcd, ClampsDoublesBeyondFloatRangeToInfinity) {
  std::string body;
  for (double v : {1e300, -1e300, 1.0}) body.append(reinterpret_cast<const char*>(&v), 8);
  const Cloud c = parse_pcd(
      "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA binary\n" + body, "big.pcd");
  EXPECT_EQ(c.data, (std::vector<float>{INFINITY, -INFINITY, 1.0f}));
}

TEST(Pcd, AsciiValuesBeyondFloatRangeBecomeInfinityOrZero) {
  const Cloud c = parse_pcd(
      "FIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nWIDTH 1\nDATA ascii\n1e300 -1e300 1e-300\n", "r.pcd");
  EXPECT_EQ(c.data, (std::vector<float>{INFINITY, -INFINITY, 0.0f}));
}

TEST(Pcd, IgnoresCommentsAndCrlf) {
  const Cloud c = parse_pcd(
      "# a comment\r\nFIELDS x y z\r\nSIZE 4 4 4\r\nTYPE F F F\r\nWIDTH 1\r\nDATA ascii\r\n"
      "1 2 3\r\n\r\n",
      "crlf.pcd");
  EXPECT_EQ(c.data, (std::vector<float>{1, 2, 3}));
}

// --- bad files: relief::Error naming the file and the position -----------------------------

TEST(PcdErrors, TruncatedBinary) {
  const std::string bytes = kHeaderXyz + "DATA binary\n" + floats_le({1, 2, 3, 4, 5});
  EXPECT_TRUE(throws_error([&] { parse_pcd(bytes, "short.pcd"); }, {"short.pcd", "byte"}));
}

TEST(PcdErrors, HeaderClaimsATrillionPoints) {
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string bytes =
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\nHEIGHT 1\n"
        "POINTS 1000000000000\nDATA " +
        std::string(data) + "\n" + floats_le({1, 2, 3, 0, 0});
    EXPECT_TRUE(throws_error([&] { parse_pcd(bytes, "huge.pcd"); }, {"huge.pcd"})) << data;
  }
  // WIDTH * HEIGHT that overflows 64 bits.
  EXPECT_TRUE(throws_error(
      [] {
        parse_pcd(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967297\n"
            "DATA binary\n",
            "overflow.pcd");
      },
      {"overflow.pcd", "overflows"}));
}

TEST(PcdErrors, Garbage) {
  EXPECT_TRUE(
      throws_error([] { parse_pcd("\x89PNG\r\n\x1a\n\0\0\0", "image.pcd"); }, {"image.pcd:1:"}));
  EXPECT_TRUE(throws_error([] { parse_pcd("", "empty.pcd"); }, {"empty.pcd", "no DATA"}));
}

TEST(PcdErrors, MissingX) {
  EXPECT_TRUE(throws_error(
      [] { parse_pcd("FIELDS y z i\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nDATA ascii\n", "nox.pcd"); },
      {"nox.pcd:1:", "no x field"}));
}

TEST(Pcd, AHeaderWithoutViewpointIsAtTheOrigin) {
  const Cloud c = parse_pcd("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                            "old.pcd");
  EXPECT_EQ(c.viewpoint, (std::array<double, 7>{0, 0, 0, 1, 0, 0, 0}));
}

TEST(PcdErrors, AViewpointNeedsSevenFiniteNumbers) {
  for (const std::string viewpoint : {"VIEWPOINT 0 0 0 1 0 0", "VIEWPOINT 0 0 x 1 0 0 0", "VIEWPOINT nan 0 0 1 0 0 0",
                                      "VIEWPOINT 0 0 0 1 0 0 0 0"}) {
    const std::string text = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n" + viewpoint +
                             "\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
    EXPECT_TRUE(throws_error([&] { parse_pcd(text, "vp.pcd"); }, {"vp.pcd:5", "VIEWPOINT needs 7 finite numbers"}))
        << viewpoint;
  }
  ScratchDir dir;
  Cloud cloud;
  cloud.data = {1, 2, 3};
  cloud.viewpoint[0] = INFINITY;
  EXPECT_TRUE(throws_error([&] { write_pcd(dir / "inf.pcd", cloud); }, {"inf.pcd", "VIEWPOINT that is not finite"}));
}

TEST(PcdErrors, NonNumberGivesTheLine) {
  const std::string bytes = kHeaderXyz + "DATA ascii\n1 2 3\n4 five 6\n";
  EXPECT_TRUE(throws_error([&] { parse_pcd(bytes, "word.pcd"); }, {"word.pcd:12:", "'five'"}));
}

TEST(PcdErrors, WrongValueCountGivesTheLine) {
  const std::string bytes = kHeaderXyz + "DATA ascii\n1 2 3\n4 5\n";
  EXPECT_TRUE(
      throws_error([&] { parse_pcd(bytes, "count.pcd"); }, {"count.pcd:12:", "expected 3"}));
}

TEST(PcdErrors, AsciiWithFewerOrMorePointsThanDeclared) {
  EXPECT_TRUE(throws_error([&] { parse_pcd(kHeaderXyz + "DATA ascii\n1 2 3\n", "few.pcd"); },
                           {"few.pcd", "truncated"}));
  EXPECT_TRUE(
      throws_error([&] { parse_pcd(kHeaderXyz + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n", "many.pcd"); },
                   {"many.pcd:13:", "more points"}));
}

TEST(PcdErrors, HeaderInconsistencies) {
  auto parse = [](const std::string& header) {
    return [header] { parse_pcd(header + "DATA ascii\n", "h.pcd"); };
  };
  EXPECT_TRUE(
      throws_error(parse("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 0\n"), {"h.pcd:1:", "SIZE"}));
  EXPECT_TRUE(throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F\nWIDTH 0\n"), {"TYPE"}));
  EXPECT_TRUE(
      throws_error(parse("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 0\n"), {"unsupported"}));
  EXPECT_TRUE(
      throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 0\n"), {"unsupported"}));
  EXPECT_TRUE(throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 3\n"),
                           {"h.pcd:6:", "WIDTH * HEIGHT"}));
  EXPECT_TRUE(
      throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\n"), {"h.pcd:4:"}));
  EXPECT_TRUE(throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"), {"neither POINTS"}));
  EXPECT_TRUE(
      throws_error(parse("FIELDS x y z x\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 0\n"), {"twice"}));
  EXPECT_TRUE(throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 2 1 1\nWIDTH 0\n"),
                           {"COUNT 1"}));
  EXPECT_TRUE(throws_error(
      parse("FIELDS x y z f\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 99999999999\nWIDTH 0\n"),
      {"larger than the file"}));
  EXPECT_TRUE(throws_error(parse("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nFOO 1\n"),
                           {"h.pcd:5:", "'FOO'"}));
  EXPECT_TRUE(throws_error([] { parse_pcd("FIELDS x y z\nDATA lzma\n", "h.pcd"); }, {"h.pcd:2:"}));
}

TEST(PcdErrors, CompressedSizesThatLie) {
  const std::string header =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA binary_compressed\n";
  auto sizes = [](std::uint32_t compressed, std::uint32_t uncompressed) {
    std::string s(8, '\0');
    std::memcpy(s.data(), &compressed, 4);
    std::memcpy(s.data() + 4, &uncompressed, 4);
    return s;
  };
  const std::string literal = std::string(1, '\x0b') + floats_le({1, 2, 3});  // 12-byte literal
  // Correct file first, so that the failures below are the lies and not the test.
  EXPECT_EQ(parse_pcd(header + sizes(13, 12) + literal, "ok.pcd").data,
            (std::vector<float>{1, 2, 3}));
  EXPECT_TRUE(throws_error([&] { parse_pcd(header + sizes(13, 24) + literal, "c.pcd"); },
                           {"c.pcd: byte", "uncompressed size"}));
  EXPECT_TRUE(throws_error([&] { parse_pcd(header + sizes(100, 12) + literal, "c.pcd"); },
                           {"c.pcd: byte", "truncated"}));
  EXPECT_TRUE(throws_error([&] { parse_pcd(header + sizes(12, 12) + literal, "c.pcd"); },
                           {"c.pcd: byte", "corrupt LZF"}));
  EXPECT_TRUE(throws_error([&] { parse_pcd(header + "\x01\x02", "c.pcd"); }, {"c.pcd: byte"}));
  const std::string huge_header =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 300000000\nDATA binary_compressed\n";
  // Past input.max_points's default too: lifted, so that the LZF check is what refuses it.
  ReadLimits unlimited;
  unlimited.max_points = std::size_t(-1);
  EXPECT_TRUE(throws_error(
      [&] { parse_pcd(huge_header + sizes(13, 3600000000u) + literal, "c.pcd", unlimited); },
      {"c.pcd: byte", "impossible"}));
}

TEST(PcdErrors, ReadErrorsNameTheFile) {
  EXPECT_TRUE(throws_error([] { read_pcd("/nonexistent/dir/cloud.pcd"); },
                           {"/nonexistent/dir/cloud.pcd", "no such file"}));
}

TEST(PcdErrors, WriterRejectsCloudsWithoutXyzFirst) {
  ScratchDir dir;
  Cloud cloud;
  cloud.fields = {"y", "x", "z"};
  cloud.data = {1, 2, 3};
  EXPECT_TRUE(throws_error([&] { write_pcd(dir / "bad.pcd", cloud); }, {"bad.pcd", "x y z"}));
  cloud.fields = {"x", "y", "z", "has space"};
  cloud.data = {1, 2, 3, 4};
  EXPECT_TRUE(throws_error([&] { write_pcd(dir / "bad.pcd", cloud); }, {"'has space'"}));
  cloud.fields = {"x", "y", "z"};
  EXPECT_TRUE(throws_error([&] { write_pcd(dir / "bad.pcd", cloud); }, {"multiple"}));
}

}  // namespace
}  // namespace relief::io
