// Maps a flat patch of points with an installed relief and checks the height it reports.
#include <relief/relief.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  std::vector<float> xyz;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) xyz.insert(xyz.end(), {2.0f + 0.05f * i, -1.0f + 0.05f * j, -0.8f});
  relief::Config config;
  relief::Pipeline pipeline(config);
  pipeline.process({xyz.data(), xyz.size() / 3, 3 * sizeof(float)}, relief::Pose::from_xyz_rpy(0, 0, 0.8, 0, 0, 0));
  const auto cell = pipeline.map().index_of({2.5, 0.0});
  const float h = pipeline.map().at(relief::Layer::height, cell->x(), cell->y());
  std::printf("height %.4f\n", h);
  return std::abs(h) < 1e-4 ? 0 : 1;
}
