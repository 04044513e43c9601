// 2-D Euclidean clustering of the "above" cells (paper section 3.3) by parallel union-find
// (Playne and Hawick 2018). Every link points from a larger cell index to a smaller one, so the
// root of a component is its smallest index: the CPU's canonical label, whatever the order in
// which work-items merge.

// Root of i. Links only ever decrease (atomic_min), so reading a stale parent still leads to
// an ancestor.
inline int find_root(volatile __global int* parent, int i) {
  int p = parent[i];
  while (p != i) {
    i = p;
    p = parent[i];
  }
  return i;
}

__kernel void cluster_init(__global const uchar* cls, __global int* parent, __global int* size) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  parent[i] = i;
  size[i] = 0;
}

// Links every member with the members at the given offsets (half of the disc of the radius;
// the other half sees this cell from the other side).
__kernel void cluster_merge(__global const uchar* cls, volatile __global int* parent, __constant int2* offsets,
                            int offset_count) {
  const int i = get_global_id(0);
  if (i >= N * N || cls[i] != CLASS_ABOVE) return;
  const int ix = i % N, iy = i / N;
  for (int o = 0; o < offset_count; ++o) {
    const int jx = ix + offsets[o].x, jy = iy + offsets[o].y;
    if (jx < 0 || jy < 0 || jx >= N || jy >= N) continue;
    const int j = jy * N + jx;
    if (cls[j] != CLASS_ABOVE) continue;
    int a = find_root(parent, i), b = find_root(parent, j);
    while (a != b) {
      if (a < b) {
        const int t = a;
        a = b;
        b = t;
      }
      // a > b: hang root a under b, unless a stopped being a root meanwhile.
      const int old = atomic_min(&parent[a], b);
      if (old == a) break;
      a = find_root(parent, old);
      b = find_root(parent, b);
    }
  }
}

// Every member's root and its component's size.
__kernel void cluster_resolve(__global const uchar* cls, volatile __global int* parent, __global int* root,
                              __global int* size) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  if (cls[i] != CLASS_ABOVE) {
    root[i] = -1;
    return;
  }
  const int r = find_root(parent, i);
  root[i] = r;
  atomic_inc(&size[r]);
}

// Labels: the root of a kept component (at least min_cells cells), -1 otherwise. The host reads
// the kept roots off them (the cells that are their own label), in increasing order.
__kernel void cluster_label(__global const int* root, __global const int* size, int min_cells, __global int* label) {
  const int i = get_global_id(0);
  if (i >= N * N) return;
  const int r = root[i];
  label[i] = r >= 0 && size[r] >= min_cells ? r : -1;
}
