// Porous hedges. Foliage is modelled as a medium of small scatterers: the distance a beam travels
// into it before a leaf returns it is exponential (Beer-Lambert), with the mean free path as its
// mean; a beam that gets through the hedge goes on to whatever lies behind it.
#include "sim/hedges.hpp"

#include <cmath>
#include <numbers>

#include "sim/random.hpp"
#include "sim/scene_parts.hpp"

namespace relief::sim {

double HedgeVolume::inset(const Eigen::Vector3d& p) const {
  double wave = 0;
  for (int i = 0; i < 3; ++i) wave += std::sin(wave_vectors[i].dot(p) + phases[i]);
  return surface_noise * 0.5 * (1 + wave / 3);
}

std::vector<HedgeVolume> hedge_volumes(const Scene& scene) {
  std::vector<HedgeVolume> volumes;
  for (const HedgeSpec& hedge : scene.spec().hedges) {
    const Rectangle rectangle = segment_rectangle(hedge.start, hedge.end, hedge.thickness);
    HedgeVolume volume;
    // Sunk below the ground like a box, so the lowest foliage meets the ground without a gap.
    volume.box = upright_box(rectangle, lowest_ground(scene, corners(rectangle)) - 0.3,
                             scene.ground_height(rectangle.center) + hedge.height);
    volume.mean_free_path = hedge.mean_free_path;
    volume.surface_noise = hedge.surface_noise;
    // Bumps 0.2-0.6 m across, the size of a clump of twigs.
    SceneRng rng(hedge.seed);
    for (int i = 0; i < 3; ++i) {
      const double z = rng.uniform(-1, 1), azimuth = rng.uniform(0, 2 * std::numbers::pi);
      const double r = std::sqrt(1 - z * z);
      const Eigen::Vector3d unit(r * std::cos(azimuth), r * std::sin(azimuth), z);
      volume.wave_vectors[i] = unit * (2 * std::numbers::pi / rng.uniform(0.2, 0.6));
      volume.phases[i] = rng.uniform(0, 2 * std::numbers::pi);
    }
    volumes.push_back(volume);
  }
  return volumes;
}

std::optional<double> hedge_return(const HedgeVolume& hedge, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double t_max,
                                   std::uint64_t key, std::uint64_t counter,
                                   Eigen::Vector3d* normal) {
  const auto crossing = cross_box(hedge.box, origin, direction, 0, t_max);
  if (!crossing) return std::nullopt;
  const double u = counter_uniform(key, counter);
  const double surface = crossing->enter + hedge.inset(origin + crossing->enter * direction);
  const double t = surface - hedge.mean_free_path * std::log1p(-u);  // -log(1 - u) >= 0
  if (t > crossing->exit) return std::nullopt;
  if (normal) *normal = crossing->normal;
  return t;
}

}  // namespace relief::sim
