// Scans: ray directions from the beam table, Embree packets on all threads, counter-based noise.
#include <omp.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "relief/error.hpp"
#include "relief/sim/lidar.hpp"
#include "sim/embree_scene.hpp"
#include "sim/hedges.hpp"
#include "sim/movers.hpp"
#include "sim/oriented_box.hpp"
#include "sim/random.hpp"

namespace relief::sim {

namespace {

// Mesh order in the Embree scene; a hit's geometry index is its Surface.
constexpr double kReflectivity[] = {0.3, 0.6, 0.5, 0.6};  // terrain, obstacle, body, moving

// Names the stream of the hedges' depth draws, apart from the range noise and dropout streams.
constexpr std::uint64_t kHedgeStream = 0x6865646765735f31ULL;

// The nearest analytic return along one ray, if nearer than `best`.
struct AnalyticHit {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Surface surface = Surface::obstacle;
};

LidarModel validated(LidarModel model) {
  model.validate();
  return model;
}

}  // namespace

struct Scanner::Impl {
  LidarModel model;
  EmbreeScene embree;
  std::vector<double> directions;  // sensor frame, unit, 3 per ray, ray = ring * columns + column
  int threads = 0;
  std::vector<HedgeVolume> hedges;
  std::vector<OrientedBox> body;  // sensor frame; boxes around the origin left out
  // The scene again, only when it has movers: their boxes at a scan's time need its ground.
  std::unique_ptr<const Scene> mover_scene;

  Impl(const Scene& scene, LidarModel m)
      : model(validated(std::move(m))),
        embree({&scene.terrain(), &scene.obstacles()}),
        hedges(hedge_volumes(scene)) {
    for (const Eigen::AlignedBox3d& box : model.body)
      if (!box.contains(Eigen::Vector3d::Zero())) body.push_back(from_aligned(box));
    if (!scene.spec().movers.empty()) mover_scene = std::make_unique<const Scene>(scene);
    const std::size_t rays = std::size_t(model.beams()) * model.columns;
    directions.resize(3 * rays);
    for (int ring = 0; ring < model.beams(); ++ring) {
      const double elevation = model.elevations_deg[ring] * std::numbers::pi / 180;
      for (int column = 0; column < model.columns; ++column) {
        const double azimuth = 2 * std::numbers::pi * column / model.columns;
        double* d = &directions[3 * (std::size_t(ring) * model.columns + column)];
        d[0] = std::cos(elevation) * std::cos(azimuth);
        d[1] = std::cos(elevation) * std::sin(azimuth);
        d[2] = std::sin(elevation);
      }
    }
  }
};

Scanner::Scanner(const Scene& scene, LidarModel model)
    : impl_(std::make_unique<Impl>(scene, std::move(model))) {}
Scanner::~Scanner() = default;
Scanner::Scanner(Scanner&&) noexcept = default;
Scanner& Scanner::operator=(Scanner&&) noexcept = default;

const LidarModel& Scanner::model() const { return impl_->model; }

void Scanner::set_threads(int threads) {
  if (threads < 0)
    throw Error("Scanner::set_threads: threads must be >= 0, got " + std::to_string(threads));
  impl_->threads = threads;
}

Scan Scanner::scan(const Pose& pose, std::uint64_t seed, std::uint64_t frame) const {
  return scan(pose.T_world_sensor, seed, frame);
}

Scan Scanner::scan(const Eigen::Isometry3d& T_world_sensor, std::uint64_t seed,
                   std::uint64_t frame) const {
  if (!T_world_sensor.matrix().allFinite())
    throw Error("Scanner::scan: the sensor pose is not finite");
  const LidarModel& model = impl_->model;
  const int columns = model.columns;
  const int packets_per_ring = (columns + 15) / 16;
  const int packets = model.beams() * packets_per_ring;
  const std::size_t rays = std::size_t(model.beams()) * columns;

  // Per ray: the noisy range (NaN: no point), intensity and surface; compacted in ray order
  // afterwards, so the output never depends on which thread traced what.
  std::vector<float> ranges(rays, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> intensities(rays);
  std::vector<Surface> surfaces(rays);
  const Eigen::Matrix3d R = T_world_sensor.linear();
  const Eigen::Vector3f origin = T_world_sensor.translation().cast<float>();
  const std::uint64_t noise_key = stream_key(seed, 2 * frame);
  const std::uint64_t dropout_key = stream_key(seed, 2 * frame + 1);
  const double* directions = impl_->directions.data();
  const EmbreeScene& embree = impl_->embree;
  const int threads = impl_->threads > 0 ? impl_->threads : omp_get_max_threads();

  // What is met analytically: hedges, movers where they are at this scan's time, the body.
  const std::vector<HedgeVolume>& hedges = impl_->hedges;
  const std::vector<OrientedBox>& body = impl_->body;
  std::vector<OrientedBox> movers;
  if (impl_->mover_scene) {
    const double time = double(frame) / model.rotation_hz;
    for (const MoverSpec& mover : impl_->mover_scene->spec().movers)
      append_mover_boxes(*impl_->mover_scene, mover, time, movers);
  }
  const bool analytic = !hedges.empty() || !movers.empty() || !body.empty();
  // One stream per hedge, so that overlapping hedges draw independent depths.
  std::vector<std::uint64_t> hedge_keys;
  for (std::size_t h = 0; h < hedges.size(); ++h)
    hedge_keys.push_back(stream_key(stream_key(seed ^ kHedgeStream, frame), h));
  const Eigen::Vector3d world_origin = T_world_sensor.translation();
  // The first analytic surface nearer than t_max along one ray.
  const auto analytic_hit = [&](std::size_t ray, double t_max) {
    AnalyticHit hit;
    hit.t = t_max;
    bool found = false;
    const Eigen::Vector3d sensor_d = Eigen::Map<const Eigen::Vector3d>(directions + 3 * ray);
    const Eigen::Vector3d world_d = R * sensor_d;
    for (std::size_t h = 0; h < hedges.size(); ++h) {
      Eigen::Vector3d normal;
      const auto t =
          hedge_return(hedges[h], world_origin, world_d, hit.t, hedge_keys[h], ray, &normal);
      if (t && *t < hit.t) hit = {*t, normal, Surface::obstacle}, found = true;
    }
    for (const OrientedBox& box : movers) {
      const auto crossing = cross_box(box, world_origin, world_d, 0, hit.t);
      if (crossing && crossing->enter < hit.t)
        hit = {crossing->enter, crossing->normal, Surface::moving}, found = true;
    }
    for (const OrientedBox& box : body) {  // in the sensor frame, where the body is fixed
      const auto crossing = cross_box(box, Eigen::Vector3d::Zero(), sensor_d, 0, hit.t);
      if (crossing && crossing->enter < hit.t)
        hit = {crossing->enter, R * crossing->normal, Surface::body}, found = true;
    }
    if (!found) hit.t = std::numeric_limits<double>::infinity();
    return hit;
  };

#pragma omp parallel num_threads(threads)
  {
    TracingThreadScope fp_mode;
    RayPacket16 packet;
    HitPacket16 hits;
    // Dynamic chunks: a thread that the OS delays does not hold up the others. Every ray writes
    // only its own slot, so the result is the same under any schedule.
#pragma omp for schedule(dynamic, 8)
    for (int p = 0; p < packets; ++p) {
      const int ring = p / packets_per_ring, first_column = (p % packets_per_ring) * 16;
      for (int k = 0; k < 16; ++k) {
        // Lanes past the last column repeat it and are masked off.
        const int column = std::min(first_column + k, columns - 1);
        const Eigen::Vector3d d = R * Eigen::Map<const Eigen::Vector3d>(
                                          directions + 3 * (std::size_t(ring) * columns + column));
        packet.origin_x[k] = origin.x();
        packet.origin_y[k] = origin.y();
        packet.origin_z[k] = origin.z();
        packet.direction_x[k] = float(d.x());
        packet.direction_y[k] = float(d.y());
        packet.direction_z[k] = float(d.z());
        packet.t_near[k] = 0;
        packet.t_far[k] = float(model.max_range);
        packet.valid[k] = first_column + k < columns ? -1 : 0;
      }
      embree.intersect16(packet, hits);
      for (int k = 0; k < 16; ++k) {
        if (!packet.valid[k]) continue;
        const std::size_t ray = std::size_t(ring) * columns + first_column + k;
        const bool mesh_hit = hits.geometry[k] != kNoGeometry;
        AnalyticHit other;
        if (analytic)
          other = analytic_hit(ray, mesh_hit ? double(hits.t[k]) : model.max_range);
        const bool from_mesh = mesh_hit && !(other.t < double(hits.t[k]));
        if (!from_mesh && std::isinf(other.t)) continue;
        if (model.dropout > 0 && counter_uniform(dropout_key, ray) < model.dropout) continue;
        double range = from_mesh ? double(hits.t[k]) : other.t;
        if (model.range_sigma > 0) range += model.range_sigma * counter_gaussian(noise_key, ray);
        if (range < model.min_range || range > model.max_range) continue;
        const Eigen::Vector3d d(packet.direction_x[k], packet.direction_y[k],
                                packet.direction_z[k]);
        double cosine = 0;
        Surface surface = other.surface;
        if (from_mesh) {
          const Eigen::Vector3d normal(hits.normal_x[k], hits.normal_y[k], hits.normal_z[k]);
          cosine = std::abs(normal.dot(d)) / std::max(normal.norm() * d.norm(), 1e-30);
          surface = Surface(hits.geometry[k]);
        } else {
          cosine = std::abs(other.normal.dot(d)) / std::max(d.norm(), 1e-30);
        }
        ranges[ray] = float(range);
        intensities[ray] = float(kReflectivity[int(surface)] * cosine);
        surfaces[ray] = surface;
      }
    }
  }

  Scan scan;
  std::size_t count = 0;
  for (float r : ranges) count += !std::isnan(r);
  scan.xyzi.reserve(4 * count);
  scan.ring.reserve(count);
  scan.column.reserve(count);
  scan.surface.reserve(count);
  for (std::size_t ray = 0; ray < rays; ++ray) {
    if (std::isnan(ranges[ray])) continue;
    const double* d = directions + 3 * ray;
    for (int axis = 0; axis < 3; ++axis) scan.xyzi.push_back(float(ranges[ray] * d[axis]));
    scan.xyzi.push_back(intensities[ray]);
    scan.ring.push_back(std::uint16_t(ray / columns));
    scan.column.push_back(std::uint16_t(ray % columns));
    scan.surface.push_back(surfaces[ray]);
  }
  return scan;
}

std::optional<RayHit> Scanner::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                    double max_distance) const {
  if (!origin.allFinite() || !direction.allFinite() || direction.norm() == 0)
    throw Error("Scanner::cast: origin and direction must be finite, direction non-zero");
  const Eigen::Vector3d unit = direction.normalized();
  const float o[3] = {float(origin.x()), float(origin.y()), float(origin.z())};
  const float d[3] = {float(unit.x()), float(unit.y()), float(unit.z())};
  const float t_far = max_distance >= double(std::numeric_limits<float>::max())
                          ? std::numeric_limits<float>::infinity()
                          : float(max_distance);
  SingleHit hit;
  {
    TracingThreadScope fp_mode;
    hit = impl_->embree.intersect1(o, d, 0.0f, t_far);
  }
  // Hedges as solid boxes: their outer envelope, nearer than the mesh hit.
  double hedge_t = hit.geometry == kNoGeometry ? max_distance : double(hit.t);
  std::optional<BoxCrossing> hedge_hit;
  for (const HedgeVolume& hedge : impl_->hedges) {
    const auto crossing = cross_box(hedge.box, origin, unit, 0, hedge_t);
    if (crossing && (!hedge_hit || crossing->enter < hedge_hit->enter))
      hedge_hit = crossing, hedge_t = crossing->enter;
  }
  RayHit result;
  if (hedge_hit) {
    result.distance = hedge_hit->enter;
    result.point = origin + hedge_hit->enter * unit;
    result.normal = hedge_hit->normal;
    result.surface = Surface::obstacle;
    return result;
  }
  if (hit.geometry == kNoGeometry) return std::nullopt;
  result.distance = hit.t;
  result.point = origin + hit.t * unit;
  result.normal = Eigen::Vector3d(hit.normal[0], hit.normal[1], hit.normal[2]).normalized();
  if (result.normal.dot(unit) > 0) result.normal = -result.normal;
  result.surface = Surface(hit.geometry);
  return result;
}

}  // namespace relief::sim
