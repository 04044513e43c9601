#pragma once
// Shared helpers of the relief::io tests: reference files, scratch directories, error checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <random>
#include <string>

#include "relief/error.hpp"
#include "relief/io/cloud_io.hpp"

namespace relief::io::test {

// tests/data/io/<name>. ctest sets RELIEF_SOURCE_DIR (tests/CMakeLists.txt); when the test
// program is run by hand, the repository is found from this header's own path.
inline std::filesystem::path data_file(const std::string& name) {
  const char* root = std::getenv("RELIEF_SOURCE_DIR");
  const std::filesystem::path repo =
      root != nullptr ? std::filesystem::path(root)
                      : std::filesystem::path(__FILE__).parent_path() / ".." / "..";
  return repo / "tests" / "data" / "io" / name;
}

// A fresh directory under the system temp folder, removed with its contents at scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("relief_io_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

// Success when `f` throws relief::Error whose message contains every one of `parts`.
inline ::testing::AssertionResult throws_error(const std::function<void()>& f,
                                               std::initializer_list<std::string> parts) {
  try {
    f();
  } catch (const relief::Error& e) {
    const std::string message = e.what();
    for (const auto& part : parts)
      if (message.find(part) == std::string::npos)
        return ::testing::AssertionFailure()
               << "message \"" << message << "\" lacks \"" << part << "\"";
    return ::testing::AssertionSuccess() << message;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-relief exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

// A cloud with extra channels and awkward values (negative zero, denormal, large, tiny).
inline Cloud sample_cloud(std::size_t points = 50) {
  Cloud c;
  c.fields = {"x", "y", "z", "intensity", "ring", "time"};
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-80.0f, 80.0f);
  for (std::size_t i = 0; i < points; ++i) {
    c.data.insert(c.data.end(), {u(rng), u(rng), u(rng) * 0.1f, static_cast<float>(i % 256),
                                 static_cast<float>(i % 16), 1e-7f * static_cast<float>(i)});
  }
  if (points >= 3) {
    c.data[0] = -0.0f;
    c.data[1] = 1e-40f;  // denormal
    c.data[2 * 6 + 3] = 3.4e38f;
  }
  return c;
}

// Equal bit for bit where both are NaN, exactly equal otherwise.
inline void expect_same_cloud(const Cloud& a, const Cloud& b) {
  EXPECT_EQ(a.fields, b.fields);
  ASSERT_EQ(a.data.size(), b.data.size());
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    if (std::isnan(a.data[i])) {
      EXPECT_TRUE(std::isnan(b.data[i])) << "value " << i;
    } else {
      EXPECT_EQ(a.data[i], b.data[i]) << "value " << i;
      EXPECT_EQ(std::signbit(a.data[i]), std::signbit(b.data[i])) << "value " << i;
    }
  }
}

}  // namespace relief::io::test
