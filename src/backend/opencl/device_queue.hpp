#pragma once
// What every stage of the OpenCL backend stands on: the shared device, a queue of the backend's
// own, its buffers, the programs' build options, and the transfers and launches (docs/opencl.md).
#include <cstddef>
#include <exception>
#include <initializer_list>
#include <string>
#include <vector>

#include "backend/opencl/cl_runtime.hpp"

namespace relief::opencl {

// Where buffers are made. On a device that shares the host's memory (a CPU device such as PoCL's,
// an integrated GPU) they are asked for with CL_MEM_ALLOC_HOST_PTR, which makes the runtime
// allocate them at once and report a failure; without it PoCL allocates on first use and aborts
// the process on an assertion when memory has run out (issue 14, "Faults"). A discrete GPU
// reports its failure from the first command that touches the buffer, which the mapping stage's
// constructor waits for.
struct BufferHome {
  cl_context context = nullptr;
  cl_mem_flags flags = CL_MEM_READ_WRITE;
  const std::string* device = nullptr;  // DeviceChoice::description, for the error
};

// A device buffer that only ever grows; its contents do not survive growth.
class Buffer {
 public:
  void ensure(const BufferHome& home, std::size_t bytes);
  cl_mem get() const { return mem_.get(); }
  std::size_t bytes() const { return bytes_; }

 private:
  MemHandle mem_;
  std::size_t bytes_ = 0;
};

// The device (shared by every backend of the process), this backend's in-order queue on it, and
// the constants the programs are built with: the map's size and resolution and the work-group
// sizes.
class DeviceQueue {
 public:
  // `selector` as select_device's; `force_fp32` builds the float path where the device has doubles.
  DeviceQueue(const std::string& selector, bool force_fp32, int cells_per_side, double resolution);

  SharedDevice& device() const { return *device_; }
  const BufferHome& home() const { return home_; }
  bool fp64() const { return fp64_; }
  std::size_t real_size() const;  // bytes of a `real` on the device
  int n() const { return n_; }    // cells per side
  std::size_t cells() const { return cells_; }
  std::size_t wg() const { return wg_; }              // plain per-point / per-cell kernels
  std::size_t scan_wg() const { return scan_wg_; }    // prefix sum
  std::size_t ground_wg() const { return ground_wg_; }  // one work-group per ground tile
  std::size_t divergent_wg() const { return divergent_wg_; }  // for work-items that branch apart

  // Program `name` (mapping, ground, cluster, boxes): common.cl, layouts.cl and its own files,
  // built with this queue's options on the first call in the process and shared after.
  cl_program program(const std::string& name) const;

  template <class T>
  void fill(const Buffer& b, T value, std::size_t count) const {
    if (count == 0) return;
    check(clEnqueueFillBuffer(queue_.get(), b.get(), &value, sizeof(T), 0, count * sizeof(T), 0, nullptr, nullptr),
          "clEnqueueFillBuffer");
  }
  void write(const Buffer& b, const void* data, std::size_t bytes) const;
  // Without waiting: `data` must stay as it is until the queue's next wait (finish(), a blocking
  // read), which every stage reaches before it returns (and WritesInFlight on an exception). Each
  // wait is a round trip to the device.
  void write_async(const Buffer& b, const void* data, std::size_t bytes) const;
  void read(const Buffer& b, void* data, std::size_t bytes, bool blocking = true) const;
  // Reals in the device's precision.
  void write_reals(const Buffer& b, const double* values, std::size_t count) const;
  // As write_async where the device has doubles; a float device waits (its copy is converted).
  void write_reals_async(const Buffer& b, const double* values, std::size_t count) const;
  std::vector<double> read_reals(const Buffer& b, std::size_t count) const;
  void launch(cl_kernel kernel, std::size_t global, std::size_t local) const;
  void finish() const;
  cl_command_queue queue() const { return queue_.get(); }

 private:
  SharedDevice* device_ = nullptr;
  QueueHandle queue_;
  BufferHome home_;
  bool fp64_ = false;
  int n_ = 0;
  std::size_t cells_ = 0;
  std::size_t wg_ = 0, scan_wg_ = 0, ground_wg_ = 0, divergent_wg_ = 0;
  std::string options_;
};

// Held in a scope that enqueues asynchronous writes of data the scope owns: if the scope is left
// by an exception before its own wait, the queue is finished first, so that the runtime never
// reads the data after it is gone.
class WritesInFlight {
 public:
  explicit WritesInFlight(const DeviceQueue& queue) : queue_(queue), exceptions_(std::uncaught_exceptions()) {}
  ~WritesInFlight() {
    // Its status is not checked: the error already on its way says more.
    if (std::uncaught_exceptions() > exceptions_) clFinish(queue_.queue());
  }
  WritesInFlight(const WritesInFlight&) = delete;
  WritesInFlight& operator=(const WritesInFlight&) = delete;

 private:
  const DeviceQueue& queue_;
  int exceptions_;
};

// out = exclusive prefix sum of in (count ints): the mapping program's scan kernels, which the
// measurement update and the box stage both use.
class PrefixSum {
 public:
  explicit PrefixSum(const DeviceQueue& queue);
  void run(const Buffer& in, const Buffer& out, int count);

 private:
  const DeviceQueue& q_;
  KernelHandle blocks_, sums_, add_;
  Buffer block_sums_;
};

// The unwrapped frame on the device (row-major from the map's minimum corner): the mapping stage
// writes it (load), the detection stages read it and add the ground and the classes.
struct FrameBuffers {
  Buffer height, variance, free_height, free_crossing, offset_x, offset_y, moment_xx, moment_xy, moment_yy, ground,
      cls;
  explicit FrameBuffers(const DeviceQueue& queue);
};

}  // namespace relief::opencl
