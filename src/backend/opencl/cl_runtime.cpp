#include "backend/opencl/cl_runtime.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <memory>

#include "relief/error.hpp"

namespace relief::opencl {

const char* status_name(cl_int status) {
  switch (status) {
#define RELIEF_CL_STATUS(name) \
  case name:                   \
    return #name;
    RELIEF_CL_STATUS(CL_SUCCESS)
    RELIEF_CL_STATUS(CL_DEVICE_NOT_FOUND)
    RELIEF_CL_STATUS(CL_DEVICE_NOT_AVAILABLE)
    RELIEF_CL_STATUS(CL_COMPILER_NOT_AVAILABLE)
    RELIEF_CL_STATUS(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    RELIEF_CL_STATUS(CL_OUT_OF_RESOURCES)
    RELIEF_CL_STATUS(CL_OUT_OF_HOST_MEMORY)
    RELIEF_CL_STATUS(CL_PROFILING_INFO_NOT_AVAILABLE)
    RELIEF_CL_STATUS(CL_MEM_COPY_OVERLAP)
    RELIEF_CL_STATUS(CL_IMAGE_FORMAT_MISMATCH)
    RELIEF_CL_STATUS(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    RELIEF_CL_STATUS(CL_BUILD_PROGRAM_FAILURE)
    RELIEF_CL_STATUS(CL_MAP_FAILURE)
    RELIEF_CL_STATUS(CL_MISALIGNED_SUB_BUFFER_OFFSET)
    RELIEF_CL_STATUS(CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST)
    RELIEF_CL_STATUS(CL_COMPILE_PROGRAM_FAILURE)
    RELIEF_CL_STATUS(CL_LINKER_NOT_AVAILABLE)
    RELIEF_CL_STATUS(CL_LINK_PROGRAM_FAILURE)
    RELIEF_CL_STATUS(CL_DEVICE_PARTITION_FAILED)
    RELIEF_CL_STATUS(CL_KERNEL_ARG_INFO_NOT_AVAILABLE)
    RELIEF_CL_STATUS(CL_INVALID_VALUE)
    RELIEF_CL_STATUS(CL_INVALID_DEVICE_TYPE)
    RELIEF_CL_STATUS(CL_INVALID_PLATFORM)
    RELIEF_CL_STATUS(CL_INVALID_DEVICE)
    RELIEF_CL_STATUS(CL_INVALID_CONTEXT)
    RELIEF_CL_STATUS(CL_INVALID_QUEUE_PROPERTIES)
    RELIEF_CL_STATUS(CL_INVALID_COMMAND_QUEUE)
    RELIEF_CL_STATUS(CL_INVALID_HOST_PTR)
    RELIEF_CL_STATUS(CL_INVALID_MEM_OBJECT)
    RELIEF_CL_STATUS(CL_INVALID_IMAGE_FORMAT_DESCRIPTOR)
    RELIEF_CL_STATUS(CL_INVALID_IMAGE_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_SAMPLER)
    RELIEF_CL_STATUS(CL_INVALID_BINARY)
    RELIEF_CL_STATUS(CL_INVALID_BUILD_OPTIONS)
    RELIEF_CL_STATUS(CL_INVALID_PROGRAM)
    RELIEF_CL_STATUS(CL_INVALID_PROGRAM_EXECUTABLE)
    RELIEF_CL_STATUS(CL_INVALID_KERNEL_NAME)
    RELIEF_CL_STATUS(CL_INVALID_KERNEL_DEFINITION)
    RELIEF_CL_STATUS(CL_INVALID_KERNEL)
    RELIEF_CL_STATUS(CL_INVALID_ARG_INDEX)
    RELIEF_CL_STATUS(CL_INVALID_ARG_VALUE)
    RELIEF_CL_STATUS(CL_INVALID_ARG_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_KERNEL_ARGS)
    RELIEF_CL_STATUS(CL_INVALID_WORK_DIMENSION)
    RELIEF_CL_STATUS(CL_INVALID_WORK_GROUP_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_WORK_ITEM_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_GLOBAL_OFFSET)
    RELIEF_CL_STATUS(CL_INVALID_EVENT_WAIT_LIST)
    RELIEF_CL_STATUS(CL_INVALID_EVENT)
    RELIEF_CL_STATUS(CL_INVALID_OPERATION)
    RELIEF_CL_STATUS(CL_INVALID_GL_OBJECT)
    RELIEF_CL_STATUS(CL_INVALID_BUFFER_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_MIP_LEVEL)
    RELIEF_CL_STATUS(CL_INVALID_GLOBAL_WORK_SIZE)
    RELIEF_CL_STATUS(CL_INVALID_PROPERTY)
    RELIEF_CL_STATUS(CL_INVALID_IMAGE_DESCRIPTOR)
    RELIEF_CL_STATUS(CL_INVALID_COMPILER_OPTIONS)
    RELIEF_CL_STATUS(CL_INVALID_LINKER_OPTIONS)
    RELIEF_CL_STATUS(CL_INVALID_DEVICE_PARTITION_COUNT)
#undef RELIEF_CL_STATUS
    case -1001:
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "unknown OpenCL status";
  }
}

void check(cl_int status, const char* what) {
  if (status != CL_SUCCESS)
    throw Error(std::string("OpenCL: ") + what + " failed: " + status_name(status) + " (" +
                std::to_string(status) + ")");
}

namespace {

std::string platform_string(cl_platform_id platform, cl_platform_info what) {
  std::size_t size = 0;
  check(clGetPlatformInfo(platform, what, 0, nullptr, &size), "clGetPlatformInfo");
  std::string text(size, '\0');
  check(clGetPlatformInfo(platform, what, size, text.data(), nullptr), "clGetPlatformInfo");
  while (!text.empty() && text.back() == '\0') text.pop_back();
  return text;
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return text;
}

std::vector<cl_platform_id> platforms() {
  cl_uint count = 0;
  const cl_int status = clGetPlatformIDs(0, nullptr, &count);
  if (status == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (status == CL_SUCCESS && count == 0)) return {};
  check(status, "clGetPlatformIDs");
  std::vector<cl_platform_id> ids(count);
  check(clGetPlatformIDs(count, ids.data(), nullptr), "clGetPlatformIDs");
  return ids;
}

struct Listed {
  DeviceChoice choice;
  int platform_index, device_index;
  bool gpu;
  std::string match_text;  // lower-case "platform / device / device vendor / platform vendor"
};

std::vector<Listed> enumerate() {
  std::vector<Listed> out;
  const std::vector<cl_platform_id> ids = platforms();
  for (std::size_t p = 0; p < ids.size(); ++p) {
    cl_uint count = 0;
    const cl_int status = clGetDeviceIDs(ids[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &count);
    if (status == CL_DEVICE_NOT_FOUND || count == 0) continue;
    check(status, "clGetDeviceIDs");
    std::vector<cl_device_id> devices(count);
    check(clGetDeviceIDs(ids[p], CL_DEVICE_TYPE_ALL, count, devices.data(), nullptr), "clGetDeviceIDs");
    const std::string platform_name = platform_string(ids[p], CL_PLATFORM_NAME);
    // "The pocl project", "NVIDIA Corporation": PoCL's devices name the CPU's vendor, not PoCL.
    const std::string platform_vendor = platform_string(ids[p], CL_PLATFORM_VENDOR);
    for (std::size_t d = 0; d < devices.size(); ++d) {
      cl_device_type type = 0;
      check(clGetDeviceInfo(devices[d], CL_DEVICE_TYPE, sizeof(type), &type, nullptr), "clGetDeviceInfo");
      const std::string device_name = device_string(devices[d], CL_DEVICE_NAME);
      const std::string vendor = device_string(devices[d], CL_DEVICE_VENDOR);
      const bool gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
      const char* kind = gpu ? "GPU" : (type & CL_DEVICE_TYPE_CPU) ? "CPU" : "accelerator";
      Listed l;
      l.choice = {ids[p], devices[d],
                  std::to_string(p) + ":" + std::to_string(d) + " " + platform_name + " / " + device_name + " (" +
                      kind + ")"};
      l.platform_index = int(p);
      l.device_index = int(d);
      l.gpu = gpu;
      l.match_text = lower(platform_name + " / " + device_name + " / " + vendor + " / " + platform_vendor);
      out.push_back(std::move(l));
    }
  }
  return out;
}

bool parse_index(std::string_view text, int& value) {
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

std::string device_string(cl_device_id device, cl_device_info what) {
  std::size_t size = 0;
  check(clGetDeviceInfo(device, what, 0, nullptr, &size), "clGetDeviceInfo");
  std::string text(size, '\0');
  check(clGetDeviceInfo(device, what, size, text.data(), nullptr), "clGetDeviceInfo");
  while (!text.empty() && text.back() == '\0') text.pop_back();
  return text;
}

bool has_extension(cl_device_id device, const std::string& extension) {
  std::string all = device_string(device, CL_DEVICE_EXTENSIONS);
  std::replace(all.begin(), all.end(), '\t', ' ');
  std::size_t at = 0;
  while ((at = all.find(extension, at)) != std::string::npos) {
    const std::size_t end = at + extension.size();
    if ((at == 0 || all[at - 1] == ' ') && (end == all.size() || all[end] == ' ')) return true;
    at = end;
  }
  return false;
}

std::vector<DeviceChoice> list_devices() {
  std::vector<DeviceChoice> out;
  for (Listed& l : enumerate()) out.push_back(std::move(l.choice));
  return out;
}

DeviceChoice select_device(const std::string& selector) {
  const std::vector<Listed> all = enumerate();
  if (all.empty())
    throw Error(
        "backend 'opencl': no OpenCL platform or device found (install an OpenCL driver, e.g. Debian's "
        "pocl-opencl-icd, and check `clinfo`)");
  std::string known;
  for (const Listed& l : all) known += "\n  " + l.choice.description;
  if (selector.empty()) {
    for (const Listed& l : all)
      if (l.gpu) return l.choice;
    return all.front().choice;
  }
  int p = -1, d = -1;
  const std::size_t colon = selector.find(':');
  const bool by_index = colon == std::string::npos
                            ? parse_index(selector, p)
                            : parse_index(std::string_view(selector).substr(0, colon), p) &&
                                  parse_index(std::string_view(selector).substr(colon + 1), d);
  if (by_index) {
    for (const Listed& l : all)
      if (l.platform_index == p && (d < 0 || l.device_index == d)) return l.choice;
  } else {
    const std::string wanted = lower(selector);
    for (const Listed& l : all)
      if (l.match_text.find(wanted) != std::string::npos) return l.choice;
  }
  throw Error("backend 'opencl': RELIEF_OPENCL_DEVICE='" + selector +
              "' names no OpenCL device (use \"P:D\" indices or a name substring); the devices are:" + known);
}

ProgramHandle build_program(cl_context context, cl_device_id device, const std::string& name,
                            const std::string& source, const std::string& options) {
  const char* text = source.c_str();
  const std::size_t length = source.size();
  cl_int status = CL_SUCCESS;
  ProgramHandle program(clCreateProgramWithSource(context, 1, &text, &length, &status));
  check(status, "clCreateProgramWithSource");
  status = clBuildProgram(program.get(), 1, &device, options.c_str(), nullptr, nullptr);
  if (status != CL_SUCCESS) {
    std::string log;
    std::size_t size = 0;
    if (clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size) == CL_SUCCESS &&
        size > 0) {
      log.resize(size);
      clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr);
      while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    }
    throw Error("OpenCL: program '" + name + "' does not build (" + status_name(status) + ", options \"" + options +
                "\"); build log:\n" + (log.empty() ? "(empty)" : log));
  }
  return program;
}

KernelHandle create_kernel(cl_program program, const char* name) {
  cl_int status = CL_SUCCESS;
  KernelHandle kernel(clCreateKernel(program, name, &status));
  check(status, (std::string("clCreateKernel ") + name).c_str());
  return kernel;
}

SharedDevice::SharedDevice(DeviceChoice choice) : choice_(std::move(choice)) {
  cl_int status = CL_SUCCESS;
  context_ = ContextHandle(clCreateContext(nullptr, 1, &choice_.device, nullptr, nullptr, &status));
  check(status, "clCreateContext");
  has_fp64_ = has_extension(choice_.device, "cl_khr_fp64");
  cl_bool unified = CL_FALSE;
  check(clGetDeviceInfo(choice_.device, CL_DEVICE_HOST_UNIFIED_MEMORY, sizeof(unified), &unified, nullptr),
        "clGetDeviceInfo");
  host_unified_ = unified == CL_TRUE;
}

cl_program SharedDevice::program(const std::string& name, const std::string& source, const std::string& options) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ProgramHandle& built = programs_[options + '\n' + source];
  // A build that throws leaves the entry empty, and the next call tries again.
  if (!built) built = build_program(context(), choice_.device, name, source, options);
  return built.get();
}

int SharedDevice::programs_built() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return int(std::count_if(programs_.begin(), programs_.end(), [](const auto& p) { return bool(p.second); }));
}

SharedDevice& shared_device(const std::string& selector) {
  static std::mutex mutex;
  // Never destroyed: a context released while the process exits, after the OpenCL runtime may
  // have torn itself down, could crash the exit (and a pointer held in a static is reachable, so
  // no leak checker reports it).
  static auto* devices = new std::map<cl_device_id, std::unique_ptr<SharedDevice>>;
  const DeviceChoice choice = select_device(selector);
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<SharedDevice>& device = (*devices)[choice.device];
  if (!device) device = std::make_unique<SharedDevice>(choice);
  return *device;
}

}  // namespace relief::opencl
