// Every prefix and many single-byte corruptions of valid files must either parse or throw
// relief::Error: never another exception, a crash or a hang (run under RELIEF_SANITIZE=ON to
// also catch undefined behaviour). A cheap, deterministic stand-in for tests/fuzz.
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>

#include "io/io_test_support.hpp"
#include "relief/config.hpp"
#include "relief/io/cloud_io.hpp"
#include "relief/io/config_io.hpp"
#include "relief/io/sequence_io.hpp"

namespace relief::io {
namespace {

using Parser = std::function<void(const std::string&)>;

// Parses every prefix of `bytes` and 2000 copies with 1-3 random bytes replaced.
void expect_only_relief_errors(const std::string& bytes, const Parser& parse) {
  auto attempt = [&](const std::string& input, const std::string& what) {
    try {
      parse(input);
    } catch (const relief::Error&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << ": " << e.what();
    }
  };
  for (std::size_t n = 0; n < bytes.size(); ++n)
    attempt(bytes.substr(0, n), "prefix " + std::to_string(n));
  std::mt19937 rng(7);
  const char specials[] = {'\0', '\n', ' ', '-', '9', '\xff', '.', 'e'};
  for (int i = 0; i < 2000; ++i) {
    std::string input = bytes;
    for (int k = 0, edits = 1 + static_cast<int>(rng() % 3); k < edits; ++k) {
      const std::size_t at = rng() % input.size();
      input[at] = rng() % 2 ? specials[rng() % sizeof(specials)] : static_cast<char>(rng());
    }
    attempt(input, "mutation " + std::to_string(i));
  }
}

std::string pcd_bytes(PcdEncoding encoding) {
  test::ScratchDir dir;
  write_pcd(dir / "a.pcd", test::sample_cloud(6), encoding);
  return test::read_bytes(dir / "a.pcd");
}

std::string ply_bytes(bool binary) {
  test::ScratchDir dir;
  write_ply(dir / "a.ply", test::sample_cloud(6), binary);
  return test::read_bytes(dir / "a.ply");
}

const Parser parse_pcd_bytes = [](const std::string& b) { parse_pcd(b, "f.pcd"); };
const Parser parse_ply_bytes = [](const std::string& b) { parse_ply(b, "f.ply"); };

TEST(Robustness, PcdAllEncodings) {
  for (auto e : {PcdEncoding::ascii, PcdEncoding::binary, PcdEncoding::binary_compressed})
    expect_only_relief_errors(pcd_bytes(e), parse_pcd_bytes);
  for (const char* f :
       {"pcl_ascii_xyzi.pcd", "pcl_binary_xyz_padded.pcd", "pcl_binary_xyzrgb_organized.pcd",
        "pcl_binary_compressed_xyzi.pcd", "old_v06_header.pcd"})
    expect_only_relief_errors(test::read_bytes(test::data_file(f)), parse_pcd_bytes);
}

TEST(Robustness, Ply) {
  expect_only_relief_errors(ply_bytes(false), parse_ply_bytes);
  expect_only_relief_errors(ply_bytes(true), parse_ply_bytes);
  for (const char* f : {"ply_big_endian_mesh.ply", "meshlab_ascii_mesh.ply"})
    expect_only_relief_errors(test::read_bytes(test::data_file(f)), parse_ply_bytes);
}

TEST(Robustness, KittiPosesAndConfig) {
  expect_only_relief_errors(std::string(64, '\x41'),
                            [](const std::string& b) { parse_kitti_bin(b, "k.bin"); });
  expect_only_relief_errors(test::read_bytes(test::data_file("kitti_poses.txt")),
                            [](const std::string& b) { parse_poses(b, "p.txt"); });
  expect_only_relief_errors(test::read_bytes(test::data_file("config.yaml")),
                            [](const std::string& b) {
                              Config c;
                              apply_config_yaml(b, "c.yaml", c);
                            });
}

}  // namespace
}  // namespace relief::io
