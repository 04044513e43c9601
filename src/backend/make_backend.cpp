#include <cstdlib>
#include <iostream>
#include <mutex>

#include "backend/backend.hpp"
#include "relief/error.hpp"

namespace relief {

#ifndef RELIEF_HAS_OPENCL
std::unique_ptr<Backend> make_opencl_backend(const Config&) {
  throw Error("backend 'opencl': this build of relief has no OpenCL support (configure with OpenCL present)");
}
#endif

std::unique_ptr<Backend> make_backend(const Config& config) {
  std::string choice = config.backend;
  if (choice == "auto") {
    if (const char* env = std::getenv("RELIEF_BACKEND"); env && *env) choice = env;
  }
  if (choice == "cpu") return make_cpu_backend(config);
  if (choice == "opencl") return make_opencl_backend(config);
  if (choice != "auto") throw Error("backend '" + choice + "' (from RELIEF_BACKEND) is not one of cpu, opencl, auto");
  try {
    return make_opencl_backend(config);
  } catch (const Error& e) {
    // Once per process: a stack that builds a pipeline per sensor or per thread hears it once.
    static std::once_flag noticed;
    std::call_once(noticed, [&] {
      std::cerr << "relief: notice: backend auto: no usable OpenCL device (" << e.what() << "); using the CPU\n";
    });
    return make_cpu_backend(config);
  }
}

}  // namespace relief
