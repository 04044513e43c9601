#include "io/lzf.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

namespace relief::io {
namespace {

std::string random_bytes(std::size_t n, unsigned seed, int alphabet) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng() % static_cast<unsigned>(alphabet));
  return s;
}

TEST(Lzf, RoundTripsEmptyShortRandomAndRepetitiveData) {
  std::vector<std::string> inputs = {"",
                                     "a",
                                     "ab",
                                     "abc",
                                     "aaaa",
                                     std::string(31, 'x'),
                                     std::string(32, 'x'),
                                     std::string(33, 'y'),
                                     std::string(100000, '\0')};
  for (std::size_t n : {7u, 64u, 1000u, 70000u}) {
    inputs.push_back(random_bytes(n, static_cast<unsigned>(n), 256));    // incompressible
    inputs.push_back(random_bytes(n, static_cast<unsigned>(n) + 1, 3));  // many matches
  }
  for (const auto& in : inputs) {
    const std::string packed = lzf_compress(in);
    const auto out = lzf_decompress(packed, in.size());
    ASSERT_TRUE(out.has_value()) << "size " << in.size();
    EXPECT_EQ(*out, in) << "size " << in.size();
    EXPECT_LE(packed.size(), in.size() + in.size() / 32 + 1);
  }
}

TEST(Lzf, CompressesRepetitiveData) {
  const std::string in(100000, 'z');
  EXPECT_LT(lzf_compress(in).size(), in.size() / 50);
}

TEST(Lzf, DecodesAHandAssembledStream) {
  // "abc" as a literal run, then a reference 3 back of length 7 (code 5) overlapping itself.
  const std::string stream = std::string(
                                 "\x02"
                                 "abc",
                                 4) +
                             std::string("\xa0\x02", 2);
  const auto out = lzf_decompress(stream, 10);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(*out, "abcabcabca");
}

TEST(Lzf, RejectsCorruptStreams) {
  EXPECT_FALSE(lzf_decompress(std::string("\x05"
                                          "ab",
                                          3),
                              6));                              // literal past the input
  EXPECT_FALSE(lzf_decompress(std::string("\x20\x00", 2), 3));  // reference before start
  EXPECT_FALSE(lzf_decompress(std::string("\x00"
                                          "a\x20",
                                          3),
                              4));  // reference missing a byte
  EXPECT_FALSE(lzf_decompress(std::string("\x00"
                                          "a\xe0",
                                          3),
                              20));  // long length byte missing
  EXPECT_FALSE(lzf_decompress(std::string("\x02"
                                          "abc",
                                          4),
                              2));  // output longer than declared
  EXPECT_FALSE(lzf_decompress(std::string("\x02"
                                          "abc",
                                          4),
                              5));  // output shorter than declared
  EXPECT_FALSE(lzf_decompress(std::string("\x00"
                                          "a\x20\x00",
                                          4),
                              2));  // reference past the output
}

TEST(Lzf, MaxExpansionBoundsTheLongestReferences) {
  // One literal byte then references of the maximum length (264 bytes from 3 bytes each).
  std::string stream(
      "\x00"
      "q",
      2);
  const int references = 100;
  for (int i = 0; i < references; ++i) stream += std::string("\xe0\xff\x00", 3);
  const std::size_t size = 1 + 264 * references;
  const auto out = lzf_decompress(stream, size);
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(*out, std::string(size, 'q'));
  EXPECT_LE(size, stream.size() * lzf_max_expansion);
}

}  // namespace
}  // namespace relief::io
