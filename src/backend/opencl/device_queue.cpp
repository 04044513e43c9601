#include "backend/opencl/device_queue.hpp"

#include <algorithm>
#include <sstream>

#include "backend/opencl/kernel_sources.hpp"
#include "relief/error.hpp"

namespace relief::opencl {

namespace {

constexpr std::size_t kWorkGroup = 64;        // plain per-point / per-cell kernels
constexpr std::size_t kScanWorkGroup = 256;   // prefix sum
constexpr std::size_t kGroundWorkGroup = 64;  // one work-group per ground tile

std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

std::size_t pow2_at_most(std::size_t limit, std::size_t wanted) {
  std::size_t s = 1;
  while (s * 2 <= std::min(limit, wanted)) s *= 2;
  return s;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  std::string text = s.str();
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

void Buffer::ensure(const BufferHome& home, std::size_t bytes) {
  if (bytes <= bytes_ && mem_) return;
  const std::size_t size = std::max<std::size_t>({bytes, bytes_ + bytes_ / 2, 64});
  cl_int status = CL_SUCCESS;
  MemHandle mem(clCreateBuffer(home.context, home.flags, size, nullptr, &status));
  if (status != CL_SUCCESS)
    throw Error("OpenCL: allocating a buffer of " + std::to_string(size) + " bytes on " + *home.device +
                " failed: " + status_name(status) + " (" + std::to_string(status) + ")");
  mem_ = std::move(mem);
  bytes_ = size;
}

DeviceQueue::DeviceQueue(const std::string& selector, bool force_fp32, int cells_per_side, double resolution)
    : device_(&shared_device(selector)),
      n_(cells_per_side),
      cells_(std::size_t(cells_per_side) * std::size_t(cells_per_side)) {
  const cl_device_id id = device_->choice().device;
  cl_int status = CL_SUCCESS;
  queue_ = QueueHandle(clCreateCommandQueue(device_->context(), id, 0, &status));
  check(status, "clCreateCommandQueue");
  fp64_ = !force_fp32 && device_->has_fp64();
  home_ = {device_->context(),
           cl_mem_flags(device_->host_unified() ? CL_MEM_READ_WRITE | CL_MEM_ALLOC_HOST_PTR : CL_MEM_READ_WRITE),
           &device_->choice().description};
  std::size_t max_group = 0;
  check(clGetDeviceInfo(id, CL_DEVICE_MAX_WORK_GROUP_SIZE, sizeof(max_group), &max_group, nullptr),
        "clGetDeviceInfo");
  wg_ = pow2_at_most(max_group, kWorkGroup);
  scan_wg_ = pow2_at_most(max_group, kScanWorkGroup);
  // A CPU device runs a work-group on one thread, so the barriers of a wide tile work-group
  // only cost it; one work-item per tile is fastest there (measured on PoCL, docs/opencl.md).
  cl_device_type type = 0;
  check(clGetDeviceInfo(id, CL_DEVICE_TYPE, sizeof(type), &type, nullptr), "clGetDeviceInfo");
  ground_wg_ = (type & CL_DEVICE_TYPE_CPU) ? 1 : pow2_at_most(max_group, kGroundWorkGroup);
  // Work-items that each take their own path through the side model's solves: a CPU device runs
  // a work-group's items in lockstep lanes, each paying for the others' iterations (box_estimates
  // on PoCL: 333 us a frame with 64 a group, 173 us with 1; docs/opencl.md).
  divergent_wg_ = (type & CL_DEVICE_TYPE_CPU) ? 1 : wg_;
  options_ = "-cl-std=CL1.2 -DRELIEF_N=" + std::to_string(n_) + " -DRELIEF_RES=" + number(resolution) +
             " -DRELIEF_WG=" + std::to_string(wg_) + " -DRELIEF_SCAN_WG=" + std::to_string(scan_wg_) +
             " -DRELIEF_GROUND_WG=" + std::to_string(ground_wg_);
  options_ += fp64_ ? " -DRELIEF_FP64" : " -cl-single-precision-constant";
}

std::size_t DeviceQueue::real_size() const { return fp64_ ? sizeof(double) : sizeof(float); }

cl_program DeviceQueue::program(const std::string& name) const {
  static const std::initializer_list<const char*> mapping = {"scan", "ray_walk", "cell_fusion", "point_measure",
                                                             "mapping"},
                                                  ground = {"ground_seed", "ground_fit", "ground"},
                                                  cluster = {"cluster"},
                                                  boxes = {"side_model", "hull", "boxes"};
  const std::initializer_list<const char*>* files = name == "mapping"   ? &mapping
                                                    : name == "ground"  ? &ground
                                                    : name == "cluster" ? &cluster
                                                    : name == "boxes"   ? &boxes
                                                                        : nullptr;
  if (!files) throw Error("OpenCL: no program '" + name + "'");
  std::string text = std::string(kernel_source("common")) + "\n" + std::string(kernel_source("layouts"));
  for (const char* file : *files) {
    const std::string_view part = kernel_source(file);
    if (part.empty()) throw Error(std::string("OpenCL: kernel source '") + file + "' is not embedded");
    text += "\n";
    text += part;
  }
  return device_->program(name, text, options_);
}

void DeviceQueue::write(const Buffer& b, const void* data, std::size_t bytes) const {
  if (bytes == 0) return;
  check(clEnqueueWriteBuffer(queue_.get(), b.get(), CL_TRUE, 0, bytes, data, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void DeviceQueue::write_async(const Buffer& b, const void* data, std::size_t bytes) const {
  if (bytes == 0) return;
  check(clEnqueueWriteBuffer(queue_.get(), b.get(), CL_FALSE, 0, bytes, data, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void DeviceQueue::read(const Buffer& b, void* data, std::size_t bytes, bool blocking) const {
  if (bytes == 0) return;
  check(clEnqueueReadBuffer(queue_.get(), b.get(), blocking ? CL_TRUE : CL_FALSE, 0, bytes, data, 0, nullptr,
                            nullptr),
        "clEnqueueReadBuffer");
}

void DeviceQueue::write_reals(const Buffer& b, const double* values, std::size_t count) const {
  if (fp64_) return write(b, values, count * sizeof(double));
  std::vector<float> f(values, values + count);
  write(b, f.data(), count * sizeof(float));
}

void DeviceQueue::write_reals_async(const Buffer& b, const double* values, std::size_t count) const {
  if (fp64_) return write_async(b, values, count * sizeof(double));
  write_reals(b, values, count);
}

std::vector<double> DeviceQueue::read_reals(const Buffer& b, std::size_t count) const {
  std::vector<double> out(count);
  if (fp64_) {
    read(b, out.data(), count * sizeof(double));
  } else {
    std::vector<float> f(count);
    read(b, f.data(), count * sizeof(float));
    std::copy(f.begin(), f.end(), out.begin());
  }
  return out;
}

void DeviceQueue::launch(cl_kernel kernel, std::size_t global, std::size_t local) const {
  if (global == 0) return;
  const std::size_t g = round_up(global, local);
  check(clEnqueueNDRangeKernel(queue_.get(), kernel, 1, nullptr, &g, &local, 0, nullptr, nullptr),
        "clEnqueueNDRangeKernel");
}

void DeviceQueue::finish() const { check(clFinish(queue_.get()), "clFinish"); }

PrefixSum::PrefixSum(const DeviceQueue& queue) : q_(queue) {
  const cl_program m = queue.program("mapping");
  blocks_ = create_kernel(m, "scan_blocks");
  sums_ = create_kernel(m, "scan_block_sums");
  add_ = create_kernel(m, "scan_add");
  block_sums_.ensure(queue.home(), (queue.cells() + queue.scan_wg() - 1) / queue.scan_wg() * sizeof(std::int32_t));
}

void PrefixSum::run(const Buffer& in, const Buffer& out, int count) {
  const std::size_t scan_wg = q_.scan_wg();
  const int blocks = int((std::size_t(count) + scan_wg - 1) / scan_wg);
  set_args(blocks_.get(), in.get(), out.get(), block_sums_.get(), count);
  q_.launch(blocks_.get(), std::size_t(count), scan_wg);
  set_args(sums_.get(), block_sums_.get(), blocks);
  q_.launch(sums_.get(), scan_wg, scan_wg);
  set_args(add_.get(), out.get(), block_sums_.get(), count);
  q_.launch(add_.get(), std::size_t(count), q_.wg());
}

FrameBuffers::FrameBuffers(const DeviceQueue& queue) {
  const std::size_t bytes = queue.cells() * sizeof(float);
  for (Buffer* b : {&height, &variance, &free_height, &free_crossing, &offset_x, &offset_y, &moment_xx, &moment_xy,
                    &moment_yy, &ground})
    b->ensure(queue.home(), bytes);
  cls.ensure(queue.home(), queue.cells());
}

}  // namespace relief::opencl
