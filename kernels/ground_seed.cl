// Which cells of one ground tile are candidates for its ground, and its lowest point
// representative (GPF, Zermas et al. 2017; the paper's section 3.2), written once in the common
// subset of C++ and OpenCL C: src/ground/ground_seed.hpp includes it for the CPU and the ground
// program is built with it, so both backends seed alike.
//
// Which level of a tile is its ground? Plain GPF takes the lowest cells, which in a tile over a
// pit are its floor. The median of the tile belongs to the ground wherever most of the tile is
// ground, but not where most of what the tile shows stands on it: a kerb top beside a strip of
// road that a parked car hides, whose median is the kerb (and the road beside it a hole). So the
// ground continues at the predicted ground (residual 0, the planes of the tiles nearer the robot)
// wherever the tile shows at least min_support cells within th_seeds of it, and wherever it shows
// fewer but its median lies above them: then most of the tile stands on the ground (with the ego
// vehicle's roof hiding the road near it, the slot beside a kerb showed 1-7 road cells and the
// kerb a dozen). Only a tile that does not show the predicted level at all, or shows a few cells
// of it above a median that lies lower (the ground changed grade or stepped where it was not
// seen), takes its median. Either way, the representative is the mean of the n_lpr lowest
// candidates within th_seeds of that level.
//
// The side that includes this file defines RELIEF_GLOBAL (an address-space qualifier), `real`
// and sqrt for it.

// Whether known cell (ix, iy) of the unwrapped n x n layers stands on a step: higher than a known
// 4-neighbour by more than the ground's grade allows over one cell (`rise`, m) and `gate` σ of the
// two heights' difference (the cells' σ², eq. 2). Such a cell is an obstacle's face or edge, a
// kerb's rim or the top of a step up, and no evidence of the plane the ground lies in: a box at
// the threshold whose face cells (its top-band heights fall between the road and the top) were
// seeds tilted its tile's plane towards it until the box stood under the threshold. The cell at
// the foot of a step is ground and stays a candidate.
inline int ground_on_step(RELIEF_GLOBAL const float* height, RELIEF_GLOBAL const float* variance, int n, int ix,
                          int iy, real rise, real gate) {
  const int i = iy * n + ix;
  const real h = (real)height[i], v = (real)variance[i];
  for (int k = 0; k < 4; ++k) {
    const int jx = ix + (k == 0 ? 1 : k == 1 ? -1 : 0), jy = iy + (k == 2 ? 1 : k == 3 ? -1 : 0);
    if (jx < 0 || jy < 0 || jx >= n || jy >= n) continue;
    const int j = jy * n + jx;
    const float hj = height[j];
    if (hj != hj) continue;
    const real step = h - (real)hj;
    // The square root only for a rise past the grade (gate and root are never negative).
    if (step > rise && step > rise + gate * sqrt(v + (real)variance[j])) return 1;
  }
  return 0;
}

// First index in sorted[first, last) whose value is above `value` (`or_equal`: not below it).
inline int seed_bound(RELIEF_GLOBAL const real* sorted, int first, int last, real value, int or_equal) {
  while (first < last) {
    const int mid = first + (last - first) / 2;
    if (or_equal ? sorted[mid] < value : sorted[mid] <= value)
      first = mid + 1;
    else
      last = mid;
  }
  return first;
}

// The residual (height minus predicted ground) of the tile's ground level; `sorted` holds the
// m > 0 candidates' residuals in increasing order (min_support is at least 3, validated).
inline real seed_level(RELIEF_GLOBAL const real* sorted, int m, real th_seeds, int min_support) {
  const int lo = seed_bound(sorted, 0, m, -th_seeds, 1);
  const int hi = seed_bound(sorted, lo, m, th_seeds, 0);
  const real median = sorted[m / 2];
  if (hi - lo >= min_support || (hi > lo && median > th_seeds)) return (real)0;
  return median;
}

// The lowest point representative, as a residual: the mean of the n_lpr lowest candidates within
// th_seeds of the tile's ground level (at least the level's own cell).
inline real seed_lpr(RELIEF_GLOBAL const real* sorted, int m, real th_seeds, int n_lpr, int min_support) {
  const real level = seed_level(sorted, m, th_seeds, min_support);
  const int first = seed_bound(sorted, 0, m, level - th_seeds, 1);
  const int last = seed_bound(sorted, first, m, level + th_seeds, 0);
  const int k = last - first < n_lpr ? last - first : n_lpr;
  real sum = 0;
  for (int j = 0; j < k; ++j) sum += sorted[first + j];
  return sum / (real)k;
}
