#pragma once
// A thin layer over the OpenCL 1.2 C API: owning handles, status checks that throw relief::Error,
// device selection and program building. Nothing here knows about elevation maps.
#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace relief::opencl {

// "CL_OUT_OF_RESOURCES" for -5, and so on.
const char* status_name(cl_int status);
// Throws relief::Error("OpenCL: <what> failed: <status name> (<status>)") unless CL_SUCCESS.
void check(cl_int status, const char* what);

// An owning reference to an OpenCL object, released once.
template <class T, cl_int (*Release)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T object) : object_(object) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : object_(std::exchange(other.object_, nullptr)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      object_ = std::exchange(other.object_, nullptr);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  T get() const { return object_; }
  explicit operator bool() const { return object_ != nullptr; }
  void reset() {
    if (object_) Release(object_);
    object_ = nullptr;
  }

 private:
  T object_ = nullptr;
};

using ContextHandle = Handle<cl_context, clReleaseContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue>;
using ProgramHandle = Handle<cl_program, clReleaseProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel>;
using MemHandle = Handle<cl_mem, clReleaseMemObject>;

struct DeviceChoice {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  std::string description;  // "0:0 Portable Computing Language / pthread-... (CPU)"
};

// Every OpenCL device of every platform, as "P:D platform / device (type)" lines.
std::vector<DeviceChoice> list_devices();

// Picks a device by `selector`: "P:D" (platform and device index), "P" (first device of
// platform P), or a case-insensitive substring of "platform / device / vendor" ("pocl",
// "NVIDIA"). An empty selector takes the first GPU, else the first device. Throws relief::Error
// naming the selector and listing the devices when nothing matches, and a clear message when
// the system has no OpenCL platform at all.
DeviceChoice select_device(const std::string& selector);

// Whether the device's extension string names `extension`.
bool has_extension(cl_device_id device, const std::string& extension);
std::string device_string(cl_device_id device, cl_device_info what);

// Builds `source` for `device` with the compiler `options`. Throws relief::Error with the
// program's name, the options and the compiler's build log when it does not build.
ProgramHandle build_program(cl_context context, cl_device_id device, const std::string& name,
                            const std::string& source, const std::string& options);

KernelHandle create_kernel(cl_program program, const char* name);

// One device's context and the programs built on it, shared by every OpenCL backend of the
// process that runs on the device (issue 14: each Pipeline made its own context and built four
// programs; on PoCL that was 118 ms and 9.1 MiB resident a pipeline with a 20 m map, against 21 ms
// and 3.3 MiB now: the new_pipeline benchmark, docs/benchmarks.md). Like Embree's RTCDevice, it is made once;
// unlike it, relief makes it itself, on first use, and keeps it until the process ends. Each
// backend keeps its own queue, kernels and buffers: a kernel holds its arguments, and a queue of
// its own keeps one pipeline's waits off another's work. Thread-safe.
class SharedDevice {
 public:
  explicit SharedDevice(DeviceChoice choice);
  SharedDevice(const SharedDevice&) = delete;
  SharedDevice& operator=(const SharedDevice&) = delete;

  const DeviceChoice& choice() const { return choice_; }
  cl_context context() const { return context_.get(); }
  bool has_fp64() const { return has_fp64_; }
  // CL_DEVICE_HOST_UNIFIED_MEMORY: the device's buffers are the host's memory (a CPU device).
  bool host_unified() const { return host_unified_; }
  // The program built from `source` with `options` (build_program, which names it `name` in an
  // error), built on the first call with that source and those options and kept: backends with
  // the same map size and resolution share their programs.
  cl_program program(const std::string& name, const std::string& source, const std::string& options);
  // How many programs have been built on this device so far.
  int programs_built() const;

 private:
  DeviceChoice choice_;
  ContextHandle context_;
  bool has_fp64_ = false, host_unified_ = false;
  mutable std::mutex mutex_;
  std::map<std::string, ProgramHandle> programs_;  // by options, then source
};

// The process's SharedDevice for the device that `selector` picks (select_device).
SharedDevice& shared_device(const std::string& selector);

// Sets the arguments of `kernel` in order. cl_mem handles, scalars and LocalBytes.
struct LocalBytes {
  std::size_t bytes;
};
inline void set_arg(cl_kernel kernel, cl_uint index, const LocalBytes& local) {
  check(clSetKernelArg(kernel, index, local.bytes, nullptr), "clSetKernelArg (local)");
}
template <class T>
void set_arg(cl_kernel kernel, cl_uint index, const T& value) {
  check(clSetKernelArg(kernel, index, sizeof(T), &value), "clSetKernelArg");
}
template <class... Args>
void set_args(cl_kernel kernel, const Args&... args) {
  cl_uint index = 0;
  (set_arg(kernel, index++, args), ...);
}

}  // namespace relief::opencl
