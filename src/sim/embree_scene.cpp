// Every Embree call of relief::sim.
#include "sim/embree_scene.hpp"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <cstring>
#include <limits>
#include <string>

#include "relief/error.hpp"

namespace relief::sim {

namespace {

// Embree reports errors through a callback; the first message is kept for the exception.
struct ErrorLog {
  std::string first;
};

void record_error(void* user, RTCError, const char* message) {
  auto* log = static_cast<ErrorLog*>(user);
  if (log->first.empty() && message) log->first = message;
}

}  // namespace

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ErrorLog errors;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void check(const char* step) const {
    const RTCError code = rtcGetDeviceError(device);
    if (code != RTC_ERROR_NONE)
      throw Error(std::string("Embree: ") + step + " failed (error " + std::to_string(int(code)) +
                  (errors.first.empty() ? "" : ": " + errors.first) + ")");
  }
};

EmbreeScene::EmbreeScene(const std::vector<const Mesh*>& meshes) : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw Error("Embree: rtcNewDevice failed (error " +
                std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(impl_->device, record_error, &impl_->errors);
  impl_->scene = rtcNewScene(impl_->device);
  // Robust traversal keeps rays from slipping through the shared edges of the terrain's many
  // adjacent triangles (watertight intersection).
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  impl_->check("creating the scene");

  for (unsigned id = 0; id < meshes.size(); ++id) {
    const Mesh& mesh = *meshes[id];
    if (mesh.triangles.empty()) continue;
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // rtcSetNewGeometryBuffer pads the buffers as Embree's SIMD loads need.
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertices.size()));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    impl_->check("allocating geometry buffers");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      std::memcpy(vertices + 3 * i, mesh.vertices[i].data(), 3 * sizeof(float));
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) indices[3 * i + k] = unsigned(mesh.triangles[i][k]);
    // This Embree is built with ray masks: a geometry is seen by rays whose mask shares a bit.
    rtcSetGeometryMask(geometry, 0xFFFFFFFFu);
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(impl_->scene, geometry, id);
    rtcReleaseGeometry(geometry);
    impl_->check("adding a mesh");
  }
  rtcCommitScene(impl_->scene);
  impl_->check("building the BVH");
}

EmbreeScene::~EmbreeScene() = default;

void EmbreeScene::intersect16(const RayPacket16& rays, HitPacket16& hits) const {
  alignas(64) RTCRayHit16 packet;
  for (int k = 0; k < 16; ++k) {
    packet.ray.org_x[k] = rays.origin_x[k];
    packet.ray.org_y[k] = rays.origin_y[k];
    packet.ray.org_z[k] = rays.origin_z[k];
    packet.ray.dir_x[k] = rays.direction_x[k];
    packet.ray.dir_y[k] = rays.direction_y[k];
    packet.ray.dir_z[k] = rays.direction_z[k];
    packet.ray.tnear[k] = rays.t_near[k];
    packet.ray.tfar[k] = rays.t_far[k];
    packet.ray.time[k] = 0;
    packet.ray.mask[k] = 0xFFFFFFFFu;
    packet.ray.id[k] = unsigned(k);
    packet.ray.flags[k] = 0;
    packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // a packet is 16 neighbouring azimuths
  rtcIntersect16(rays.valid, impl_->scene, &context, &packet);
  for (int k = 0; k < 16; ++k) {
    const bool hit = rays.valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    hits.geometry[k] = hit ? packet.hit.geomID[k] : kNoGeometry;
    hits.t[k] = hit ? packet.ray.tfar[k] : std::numeric_limits<float>::infinity();
    hits.normal_x[k] = packet.hit.Ng_x[k];
    hits.normal_y[k] = packet.hit.Ng_y[k];
    hits.normal_z[k] = packet.hit.Ng_z[k];
  }
}

SingleHit EmbreeScene::intersect1(const float origin[3], const float direction[3], float t_near,
                                  float t_far) const {
  RTCRayHit ray_hit;
  ray_hit.ray.org_x = origin[0];
  ray_hit.ray.org_y = origin[1];
  ray_hit.ray.org_z = origin[2];
  ray_hit.ray.dir_x = direction[0];
  ray_hit.ray.dir_y = direction[1];
  ray_hit.ray.dir_z = direction[2];
  ray_hit.ray.tnear = t_near;
  ray_hit.ray.tfar = t_far;
  ray_hit.ray.time = 0;
  ray_hit.ray.mask = 0xFFFFFFFFu;
  ray_hit.ray.id = 0;
  ray_hit.ray.flags = 0;
  ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(impl_->scene, &context, &ray_hit);
  SingleHit hit;
  if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.t = ray_hit.ray.tfar;
  hit.normal[0] = ray_hit.hit.Ng_x;
  hit.normal[1] = ray_hit.hit.Ng_y;
  hit.normal[2] = ray_hit.hit.Ng_z;
  hit.geometry = ray_hit.hit.geomID;
  return hit;
}

TracingThreadScope::TracingThreadScope() : saved_mxcsr_(_mm_getcsr()) {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

TracingThreadScope::~TracingThreadScope() { _mm_setcsr(saved_mxcsr_); }

}  // namespace relief::sim
