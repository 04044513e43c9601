// Eq. 3 and eq. 4 for one lidar return, written once in the common subset of C++ and OpenCL C:
// src/map/point_measure.hpp includes it for the CPU mapper and the mapping program is built with
// it, so both backends place and weigh every point alike. The pose's terms come in the mapping
// parameter block P (kernels/layouts.cl: P_ROT, P_TRANS, P_DZ_DROLL, P_DZ_DPITCH, P_SIGMA_RP,
// P_SIGMA_Z2, P_RANGE_SIGMA, P_BEAM_DIVERGENCE), which the host fills from one pose
// (write_measure_terms in src/map/point_measure.hpp).
//
// The side that includes this file defines `real`, sqrt for it, and RELIEF_PARAMS (the address
// space of P).

// The squared range of the return (x y z in the sensor frame, m).
inline real measure_range2(real x, real y, real z) { return (x * x + y * y) + z * z; }

// The return in the world frame, m (z from the map's height origin): R p + t.
inline void measure_world(RELIEF_PARAMS const real* P, real x, real y, real z, real* wx, real* wy, real* wz) {
  *wx = ((P[P_ROT + 0] * x + P[P_ROT + 1] * y) + P[P_ROT + 2] * z) + P[P_TRANS + 0];
  *wy = ((P[P_ROT + 3] * x + P[P_ROT + 4] * y) + P[P_ROT + 5] * z) + P[P_TRANS + 1];
  *wz = (P[P_ROT + 6] * x + (P[P_ROT + 7] * y + P[P_ROT + 8] * z)) + P[P_TRANS + 2];
}

// Eq. 4: the variance of the return's height, with r2 its squared range, is the sum of three
// terms. The first is the sensor's, J_S Σ_S J_Sᵀ with J_S = P R and
// Σ_S = σ_r² u uᵀ + (r σ_θ)² (I − u uᵀ): range noise along the beam direction u, divergence
// across it; c is the z of u in the map. It is each return's own.
inline real measure_sensor_variance(RELIEF_PARAMS const real* P, real x, real y, real z, real r2) {
  const real zdot = P[P_ROT + 6] * x + (P[P_ROT + 7] * y + P[P_ROT + 8] * z);
  const real c = r2 > 0 ? zdot / sqrt(r2) : (real)0;
  return P[P_RANGE_SIGMA] * P[P_RANGE_SIGMA] * c * c +
         r2 * P[P_BEAM_DIVERGENCE] * P[P_BEAM_DIVERGENCE] * ((real)1 - c * c);
}

// The pose's terms of eq. 4 at sensor-frame (x, y, z): the rotation, J_R Σ_R J_Rᵀ over roll and
// pitch (yaw does not move a height), and the translation, J_r Σ_r J_rᵀ with J_r = P = [0 0 1]:
// Σ_r(z, z). Every return of one scan shares the scan's pose error, so this part is common to
// them: averaging a cell's returns does not shrink it (kernels/cell_fusion.cl).
inline real measure_pose_variance(RELIEF_PARAMS const real* P, real x, real y, real z) {
  const real j0 = (P[P_DZ_DROLL + 0] * x + P[P_DZ_DROLL + 1] * y) + P[P_DZ_DROLL + 2] * z;
  const real j1 = (P[P_DZ_DPITCH + 0] * x + P[P_DZ_DPITCH + 1] * y) + P[P_DZ_DPITCH + 2] * z;
  const real s0 = P[P_SIGMA_RP + 0] * j0 + P[P_SIGMA_RP + 1] * j1;
  const real s1 = P[P_SIGMA_RP + 2] * j0 + P[P_SIGMA_RP + 3] * j1;
  return (j0 * s0 + j1 * s1) + P[P_SIGMA_Z2];
}

// The same at world point (wx, wy, wz) (z from the map's height origin): its sensor-frame
// coordinates are Rᵀ (w − t).
inline real measure_pose_variance_at(RELIEF_PARAMS const real* P, real wx, real wy, real wz) {
  const real dx = wx - P[P_TRANS + 0], dy = wy - P[P_TRANS + 1], dz = wz - P[P_TRANS + 2];
  return measure_pose_variance(P, (P[P_ROT + 0] * dx + P[P_ROT + 3] * dy) + P[P_ROT + 6] * dz,
                               (P[P_ROT + 1] * dx + P[P_ROT + 4] * dy) + P[P_ROT + 7] * dz,
                               (P[P_ROT + 2] * dx + P[P_ROT + 5] * dy) + P[P_ROT + 8] * dz);
}

// The same for the measurement of a cell: storage slot `slot` of the n x n circular buffer whose
// local (0, 0) is world cell (ox, oy) (the slot holds world cell ox + ix modulo n), the
// measurement (dx, dy) from the cell's centre and z high. The CPU mapper and the fusion kernel
// both ask this.
inline real measure_cell_pose_variance(RELIEF_PARAMS const real* P, int slot, int n, int ox, int oy, real resolution,
                                       real dx, real dy, real z) {
  const int rx = (slot % n - ox) % n, ry = (slot / n - oy) % n;
  const int ix = rx < 0 ? rx + n : rx, iy = ry < 0 ? ry + n : ry;
  return measure_pose_variance_at(P, ((real)(ox + ix) + (real)0.5) * resolution + dx,
                                  ((real)(oy + iy) + (real)0.5) * resolution + dy, z);
}

// The whole of eq. 4.
inline real measure_variance(RELIEF_PARAMS const real* P, real x, real y, real z, real r2) {
  return measure_sensor_variance(P, x, y, z, r2) + measure_pose_variance(P, x, y, z);
}
