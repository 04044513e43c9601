// Prepended to every relief program. Build options set by the host:
//   RELIEF_N        cells per side of the map          RELIEF_RES  m per cell (double literal)
//   RELIEF_WG       work-group size of the plain kernels
//   RELIEF_SCAN_WG  work-group size of the prefix sum  RELIEF_GROUND_WG  of the tile fits
//   RELIEF_FP64     defined when the device has cl_khr_fp64: `real` is double, as on the CPU
//
// Products are never contracted into fused multiply-adds: the CPU code does not contract
// either, and the same rounding is what keeps the two backends' answers equal.
#pragma OPENCL FP_CONTRACT OFF

#ifdef RELIEF_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double3 real3;
#define convert_real3 convert_double3
#else
typedef float real;
typedef float3 real3;
#define convert_real3 convert_float3
#endif

#define N RELIEF_N
#define RES ((real)RELIEF_RES)

// Storage slot of local cell (ix, iy) in the circular buffer whose local (0, 0) is world cell
// (ox, oy): world cell (gx, gy) lives at (gx mod N, gy mod N).
inline int wrap_index(int g) {
  const int r = g % N;
  return r < 0 ? r + N : r;
}
inline int map_slot(int ox, int oy, int ix, int iy) { return wrap_index(oy + iy) * N + wrap_index(ox + ix); }

// World xy of the centre of local cell (ix, iy) (Grid::center).
inline real cell_center_x(int ox, int ix) { return ((real)(ox + ix) + (real)0.5) * RES; }

// An order-independent minimum of a float in global memory, through the integer atomics of
// OpenCL 1.2. Non-negative floats order like their bit patterns read as signed ints (and the
// positive quiet NaN of an empty cell lies above +inf, so any number replaces it); negative
// floats order in reverse as unsigned ints and lie above every non-negative one.
inline float load_float(volatile __global const float* address) { return *address; }

inline void atomic_min_float(volatile __global float* address, float value) {
  if (as_int(value) >= 0)
    atomic_min((volatile __global int*)address, as_int(value));
  else
    atomic_max((volatile __global uint*)address, as_uint(value));
}

// In-place heap sorts in global memory, for one work-item (a cluster's members, a tile's
// residuals); NaN-free input.
#define RELIEF_HEAP_SORT(NAME, T)                                   \
  inline void NAME(__global T* v, int n) {                          \
    for (int start = n / 2 - 1, end = n; end > 1;) {                \
      int root;                                                     \
      if (start >= 0) {                                             \
        root = start--;                                             \
      } else {                                                      \
        --end;                                                      \
        const T t = v[0];                                           \
        v[0] = v[end];                                              \
        v[end] = t;                                                 \
        root = 0;                                                   \
      }                                                             \
      for (;;) {                                                    \
        int child = 2 * root + 1;                                   \
        if (child >= end) break;                                    \
        if (child + 1 < end && v[child] < v[child + 1]) ++child;    \
        if (!(v[root] < v[child])) break;                           \
        const T t = v[root];                                        \
        v[root] = v[child];                                         \
        v[child] = t;                                               \
        root = child;                                               \
      }                                                             \
    }                                                               \
  }
RELIEF_HEAP_SORT(sort_ints, int)
RELIEF_HEAP_SORT(sort_reals, real)

// What the files shared with the C++ code (ray_walk.cl, point_measure.cl, cell_fusion.cl,
// ground_seed.cl, ground_fit.cl, hull.cl, side_model.cl) ask of the side that includes them.
#define RELIEF_GLOBAL __global
#define RELIEF_PARAMS __constant
// Many rays may mark one cell; they all write the same 1.
inline void mark_seen_through(__global int* flag) { *flag = 1; }
