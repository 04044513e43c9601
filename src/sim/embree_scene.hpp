#pragma once
// The simulator's only door to Embree: every Embree call lives in embree_scene.cpp, behind
// these plain structs, so the rest of relief::sim (and every header) stays free of Embree.
#include <memory>
#include <vector>

#include "relief/sim/scene.hpp"

namespace relief::sim {

inline constexpr unsigned kNoGeometry = ~0u;

// Sixteen rays in structure-of-arrays form, the shape of Embree's RTCRay16.
struct alignas(64) RayPacket16 {
  float origin_x[16], origin_y[16], origin_z[16];
  float direction_x[16], direction_y[16], direction_z[16];
  float t_near[16], t_far[16];
  int valid[16];  // -1: trace this lane, 0: skip it
};

struct alignas(64) HitPacket16 {
  float t[16];  // distance along the direction (in units of its length)
  float normal_x[16], normal_y[16], normal_z[16];  // geometric normal, not normalised
  unsigned geometry[16];  // index of the mesh that was hit, kNoGeometry when none
};

struct SingleHit {
  float t = 0;
  float normal[3] = {0, 0, 1};
  unsigned geometry = kNoGeometry;
};

class EmbreeScene {
 public:
  // One triangle geometry per non-empty mesh; a hit reports the mesh's index in `meshes`.
  // Throws relief::Error with Embree's message when the device or the BVH cannot be built.
  explicit EmbreeScene(const std::vector<const Mesh*>& meshes);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Thread-safe; callers should hold a TracingThreadScope on the calling thread.
  void intersect16(const RayPacket16& rays, HitPacket16& hits) const;
  SingleHit intersect1(const float origin[3], const float direction[3], float t_near,
                       float t_far) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Embree asks for flush-to-zero and denormals-are-zero on every thread that traces (denormals
// slow traversal a hundredfold). The previous mode comes back at the end of the scope, because
// OpenMP's worker threads are shared with the rest of relief, which must not inherit it.
class TracingThreadScope {
 public:
  TracingThreadScope();
  ~TracingThreadScope();
  TracingThreadScope(const TracingThreadScope&) = delete;
  TracingThreadScope& operator=(const TracingThreadScope&) = delete;

 private:
  unsigned int saved_mxcsr_;
};

}  // namespace relief::sim
