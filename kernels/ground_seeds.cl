// Where a ground tile's lowest point representative (LPR) is taken from, written once in the
// common subset of C++ and OpenCL C: src/ground/ground_segmentation.cpp includes it (through
// src/ground/ground_seeds.hpp) and the ground program is built with it.
//
// The side that includes this file defines RELIEF_GLOBAL (an address-space qualifier) and `real`.

// First index of the ascending `sorted[0, m)` whose value is not below `value` (m when none).
inline int ground_lower_bound(RELIEF_GLOBAL const real* sorted, int m, real value) {
  int first = 0, last = m;
  while (first < last) {
    const int mid = (first + last) / 2;
    if (sorted[mid] < value)
      first = mid + 1;
    else
      last = mid;
  }
  return first;
}

// The residual (height less the predicted ground) that the LPR is anchored at: the LPR is the
// mean of the n_lpr lowest residuals no lower than th_seeds under it. `sorted` holds a tile's
// candidate residuals in ascending order.
//
// Where at least min_support candidates lie within th_seeds of the prediction, the ground is
// there, continuous with the tiles nearer the robot, and the anchor is their median: a tile that
// a low box (or a pit floor) mostly covers keeps the ground around it. Taking the median of all
// candidates instead made the top of a box 0.12 m tall, covering more than half of a tile, that
// tile's ground, and the box vanished. Where the ground is not at the prediction (a change of
// grade, a step), the anchor is the median of all candidates, which belongs to the ground wherever
// most of the tile is ground.
inline real ground_lpr_anchor(RELIEF_GLOBAL const real* sorted, int m, real th_seeds, int min_support) {
  const int lo = ground_lower_bound(sorted, m, -th_seeds), hi = ground_lower_bound(sorted, m, th_seeds);
  return hi - lo >= min_support ? sorted[(lo + hi) / 2] : sorted[m / 2];
}
