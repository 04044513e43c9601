#pragma once
// The unwrapped grid every detection stage works on: cell (ix, iy) at index iy * size + ix.
#include <Eigen/Core>

namespace relief {

struct Grid {
  int size = 0;
  double resolution = 0.1;
  Eigen::Vector2i origin{0, 0};  // world cell index of (0, 0)

  int index(int ix, int iy) const { return iy * size + ix; }
  bool contains(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < size && iy < size; }
  Eigen::Vector2d center(int ix, int iy) const {
    return {(origin.x() + ix + 0.5) * resolution, (origin.y() + iy + 0.5) * resolution};
  }
  Eigen::Vector2d center(int index) const { return center(index % size, index / size); }
  // Local cell of world xy; may lie outside [0, size).
  Eigen::Vector2i cell_of(const Eigen::Vector2d& xy) const {
    return {int(std::floor(xy.x() / resolution)) - origin.x(),
            int(std::floor(xy.y() / resolution)) - origin.y()};
  }
};

}  // namespace relief
