// Exclusive prefix sum of an int array in three launches: scan_blocks (each work-group scans
// RELIEF_SCAN_WG elements in local memory and writes its total), scan_block_sums (one
// work-group scans the totals) and scan_add. Integer sums: the result is exact.
#define SWG RELIEF_SCAN_WG

// Inclusive scan of `v` over the work-group (Hillis and Steele), returned per work-item.
inline int group_inclusive_scan(int v, __local int* tmp) {
  const int lid = get_local_id(0);
  tmp[lid] = v;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int offset = 1; offset < SWG; offset <<= 1) {
    const int add = lid >= offset ? tmp[lid - offset] : 0;
    barrier(CLK_LOCAL_MEM_FENCE);
    tmp[lid] += add;
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  return tmp[lid];
}

__kernel __attribute__((reqd_work_group_size(SWG, 1, 1))) void scan_blocks(__global const int* in,
                                                                           __global int* out,
                                                                           __global int* block_sums, int count) {
  __local int tmp[SWG];
  const int i = get_global_id(0);
  const int v = i < count ? in[i] : 0;
  const int inclusive = group_inclusive_scan(v, tmp);
  if (i < count) out[i] = inclusive - v;
  if (get_local_id(0) == SWG - 1) block_sums[get_group_id(0)] = inclusive;
}

// One work-group: exclusive scan of `count` block totals, in place, chunk by chunk.
__kernel __attribute__((reqd_work_group_size(SWG, 1, 1))) void scan_block_sums(__global int* sums, int count) {
  __local int tmp[SWG];
  const int lid = get_local_id(0);
  int carry = 0;
  for (int base = 0; base < count; base += SWG) {
    const int i = base + lid;
    const int v = i < count ? sums[i] : 0;
    const int inclusive = group_inclusive_scan(v, tmp);
    if (i < count) sums[i] = carry + inclusive - v;
    carry += tmp[SWG - 1];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
}

__kernel void scan_add(__global int* out, __global const int* block_sums, int count) {
  const int i = get_global_id(0);
  if (i < count) out[i] += block_sums[i / SWG];
}
