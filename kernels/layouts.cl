// What the host and the kernels exchange, written once in the common subset of C++ and OpenCL C:
// every relief program is built with this file after common.cl, and the OpenCL backend includes
// it (src/backend/opencl/layouts.hpp), so an index, a count or a code cannot differ between the
// two sides. Enumerations, not macros: the host includes them inside its namespace.

// The mapping program's per-scan parameters, P[...] (real): the pose terms of eq. 4 and the
// mapper's configuration.
enum MappingParameter {
  P_ROT = 0,           // 9: row-major 3x3 rotation of T_world_sensor
  P_TRANS = 9,         // 3
  P_DZ_DROLL = 12,     // 3: d(height)/d(roll) of eq. 4
  P_DZ_DPITCH = 15,    // 3
  P_SIGMA_RP = 18,     // 4: row-major 2x2 roll/pitch covariance
  P_SIGMA_Z2 = 22,
  P_RANGE_SIGMA = 23,
  P_BEAM_DIVERGENCE = 24,
  P_MIN_R2 = 25,
  P_MAX_R2 = 26,
  P_TRACE_BELOW = 27,
  P_GATE2 = 28,
  P_BAND = 29,
  P_MIN_VAR = 30,
  P_MAX_VAR = 31,
  P_BODY = 32,         // 6: robot.body, min corner then max corner (sensor frame)
  P_HAS_BODY = 38,     // 1 when robot.body is set
  P_CLEAR_MARGIN = 39,
  P_GATE = 40,
  P_TRACE_GRADE = 41,
  P_COUNT = 42
};

// counters[...] (int) of the mapping program, read back after every scan.
enum MappingCounter {
  C_NONFINITE = 0,
  C_RANGE,
  C_OUTSIDE,
  C_FUSED,
  C_RESET,
  C_IGNORED,
  C_TRACED,
  C_CLEARED,
  C_BODY,
  C_SEEN_THROUGH,
  C_COUNT
};

// The ground program's parameters: G[...] (real) and I[...] (int).
enum GroundParameter {
  G_TH_SEEDS = 0,
  G_TH_DIST,
  G_SEED_BAND,
  G_MAX_GRADE,
  G_ROBOT_X,
  G_ROBOT_Y,
  G_PRIOR,    // min_support * side^2 / 12: the slope prior's weight
  G_ROBOT_A,  // the robot's plane: z = a (x - robot_x) + b (y - robot_y) + c
  G_ROBOT_B,
  G_ROBOT_C,
  G_ABOVE,
  G_BELOW,
  G_STEP_RISE,  // max_grade over one cell: ground_on_step
  G_GATE,       // mapper.mahalanobis_gate
  G_COUNT
};
enum GroundInteger {
  I_T = 0,  // cells per tile side
  I_NT,     // tiles per side
  I_RTX,    // the robot's tile
  I_RTY,
  I_N_ITER,
  I_N_LPR,
  I_MIN_SUPPORT,
  I_OX,     // world index of local cell (0, 0)
  I_OY,
  I_COUNT
};

// A cell's class, relief::CellClass's values (the host checks that they are).
enum CellClassCode { CLASS_UNKNOWN = 0, CLASS_GROUND = 1, CLASS_ABOVE = 2, CLASS_BELOW = 3 };

// The boxes program: reals per cluster of box_hull's record (axis xy, top, ground sum, the four
// sides' outermost members), of the frame's (sensor x, sensor y, face band), per cluster of
// box_finish's output (center xyz, length, width, height, length axis xy, footprint: 4 corners xy,
// ground_height, cells), and scratch reals per cluster member (box_hull says what for).
enum BoxLayout { BOX_CLUSTER_REALS = 8, BOX_FRAME_REALS = 3, BOX_REALS = 18, BOX_SCRATCH = 13 };
