// Device selection, program building and the documented errors of the OpenCL backend.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>

#include "backend/opencl/kernel_sources.hpp"
#include "opencl_test_support.hpp"
#include "relief/error.hpp"
#include "relief/pipeline.hpp"

using namespace relief;
using namespace relief::opencl;

namespace {

// Sets an environment variable for the scope, restoring the old value after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(OpenClRuntime, ThereIsADevice) {
  const std::vector<DeviceChoice> devices = list_devices();
  ASSERT_FALSE(devices.empty()) << "no OpenCL device: these tests need one (PoCL in CI)";
  for (const DeviceChoice& d : devices) EXPECT_NE(d.description.find(':'), std::string::npos) << d.description;
}

TEST(OpenClRuntime, DevicesAreChosenByIndexOrByNameSubstring) {
  const DeviceChoice first = select_device("0:0");
  EXPECT_EQ(first.description.rfind("0:0 ", 0), 0u) << first.description;
  EXPECT_EQ(select_device("0").device, first.device);
  // A substring of the platform or device name, in any case.
  const std::string platform = first.description.substr(4, 6);
  std::string upper = platform;
  for (char& c : upper) c = char(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_EQ(select_device(upper).device, first.device) << upper;
  EXPECT_NE(select_device("").device, nullptr);
  // Or of the platform's vendor: PoCL's devices carry the CPU's vendor, its platform "The pocl
  // project" (the CI machine's only platform).
  const std::vector<DeviceChoice> devices = list_devices();
  const bool has_pocl = std::any_of(devices.begin(), devices.end(), [](const DeviceChoice& d) {
    return d.description.find("Portable Computing Language") != std::string::npos;
  });
  if (has_pocl) {
    EXPECT_NE(select_device("POCL").description.find("Portable Computing Language"), std::string::npos);
  }
}

TEST(OpenClRuntime, ADeviceThatDoesNotExistIsAClearError) {
  for (const char* selector : {"no-such-device-anywhere", "7:3", "9"}) {
    const std::string what = error_of([&] { select_device(selector); });
    EXPECT_NE(what.find("RELIEF_OPENCL_DEVICE='" + std::string(selector) + "'"), std::string::npos) << what;
    EXPECT_NE(what.find("names no OpenCL device"), std::string::npos) << what;
    EXPECT_NE(what.find("0:0 "), std::string::npos) << "lists the devices: " << what;
  }
  // Through the public entry points: the environment variable, make_backend and the pipeline.
  ScopedEnv env("RELIEF_OPENCL_DEVICE", "no-such-device-anywhere");
  Config config;
  config.backend = "opencl";
  const std::string what = error_of([&] { make_backend(config); });
  EXPECT_NE(what.find("names no OpenCL device"), std::string::npos) << what;
  EXPECT_THROW(Pipeline{config}, Error);
  // "auto" falls back to the CPU with a notice instead.
  config.backend = "auto";
  ScopedEnv backend_env("RELIEF_BACKEND", nullptr);
  EXPECT_EQ(make_backend(config)->name(), "cpu");
}

TEST(OpenClRuntime, TheEnvironmentVariableSelectsTheDevice) {
  ScopedEnv env("RELIEF_OPENCL_DEVICE", "0:0");
  Config config;
  config.backend = "opencl";
  EXPECT_EQ(make_backend(config)->name(), "opencl");
  OpenClBackend backend(config);
  EXPECT_EQ(backend.device_description().rfind("0:0 ", 0), 0u);
}

TEST(OpenClRuntime, AKernelThatDoesNotBuildThrowsWithTheBuildLog) {
  const DeviceChoice d = select_device("");
  cl_int status = CL_SUCCESS;
  ContextHandle context(clCreateContext(nullptr, 1, &d.device, nullptr, nullptr, &status));
  ASSERT_EQ(status, CL_SUCCESS);
  const std::string broken = "__kernel void broken(__global int* out) { out[0] = undeclared_name; }\n";
  const std::string what = error_of([&] { build_program(context.get(), d.device, "broken", broken, "-DX=1"); });
  EXPECT_NE(what.find("program 'broken' does not build"), std::string::npos) << what;
  EXPECT_NE(what.find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << what;
  EXPECT_NE(what.find("-DX=1"), std::string::npos) << what;
  EXPECT_NE(what.find("build log:"), std::string::npos) << what;
  EXPECT_NE(what.find("undeclared_name"), std::string::npos) << "the log names the culprit: " << what;
  // And a program that builds does not throw.
  const std::string fine = "__kernel void fine(__global int* out) { out[0] = X; }\n";
  EXPECT_NO_THROW(build_program(context.get(), d.device, "fine", fine, "-DX=1"));
}

// Issue 14: each backend made its own context and built the four programs again (on PoCL 118 ms
// and 9.1 MiB resident a pipeline with a 20 m map: the new_pipeline benchmark). Now the device is
// the process's: backends with the same map size share its context and programs, and each keeps
// its own queue, kernels and map.
TEST(OpenClRuntime, BackendsOnOneDeviceShareItsContextAndPrograms) {
  Config config;
  config.map.length = 13.7;  // a size no other test uses, so that its programs are built here
  OpenClBackend first(config);
  const SharedDevice& device = first.device();
  const int built = device.programs_built();
  OpenClBackend second(config);
  EXPECT_EQ(&second.device(), &device);
  EXPECT_EQ(device.programs_built(), built) << "the second backend built programs again";
  Config other = config;
  other.map.length = 13.9;
  OpenClBackend third(other);
  EXPECT_EQ(&third.device(), &device);
  EXPECT_EQ(device.programs_built(), built + 4) << "another map size builds its own four programs";
  // Shared programs, separate maps: a scan integrated by one backend is in its map only.
  std::vector<float> scan;
  for (int i = 0; i < 400; ++i) scan.insert(scan.end(), {1.0f + 0.01f * float(i), 0.2f, -0.8f});
  Pose pose;
  first.integrate(PointCloudView(scan.data(), scan.size() / 3, 3 * sizeof(float)), pose);
  const std::vector<float> mapped = first.map().layer(Layer::height);
  EXPECT_GT(std::count_if(mapped.begin(), mapped.end(), [](float h) { return !std::isnan(h); }), 0);
  const std::vector<float> untouched = second.map().layer(Layer::height);
  EXPECT_EQ(std::count_if(untouched.begin(), untouched.end(), [](float h) { return !std::isnan(h); }), 0);
  second.integrate(PointCloudView(scan.data(), scan.size() / 3, 3 * sizeof(float)), pose);
  EXPECT_LAYERS_NEAR(second.map().layer(Layer::height), mapped, 0.0);
}

TEST(OpenClRuntime, AProgramThatFailsToBuildOnTheSharedDeviceIsTriedAgainNextTime) {
  SharedDevice& device = shared_device("");
  const int built = device.programs_built();
  const std::string broken = "__kernel void broken(__global int* out) { out[0] = undeclared_name; }\n";
  for (int attempt = 0; attempt < 2; ++attempt)
    EXPECT_NE(error_of([&] { device.program("broken", broken, "-DX=2"); }).find("undeclared_name"), std::string::npos);
  EXPECT_EQ(device.programs_built(), built);
}

TEST(OpenClRuntime, StatusNamesAreSpelledOut) {
  EXPECT_STREQ(status_name(CL_OUT_OF_RESOURCES), "CL_OUT_OF_RESOURCES");
  const std::string what = error_of([] { check(CL_INVALID_KERNEL_ARGS, "clEnqueueNDRangeKernel"); });
  EXPECT_EQ(what, "OpenCL: clEnqueueNDRangeKernel failed: CL_INVALID_KERNEL_ARGS (-52)");
}

TEST(OpenClRuntime, EveryKernelFileIsEmbedded) {
  for (const char* name : {"common", "scan", "mapping", "ground", "cluster", "boxes"})
    EXPECT_FALSE(kernel_source(name).empty()) << name;
  EXPECT_TRUE(kernel_source("no_such_kernel").empty());
  // When the tests run from CTest the source tree is known: the embedded text is the file.
  if (const char* root = std::getenv("RELIEF_SOURCE_DIR")) {
    std::ifstream file(std::string(root) + "/kernels/mapping.cl");
    std::stringstream text;
    text << file.rdbuf();
    EXPECT_EQ(text.str(), std::string(kernel_source("mapping")));
  }
}
