# relief configuration: every parameter, its value and its meaning.

map:
  resolution: 0.1  # m per cell (default 0.1)
  length: 20  # m, side of the square robot-centric map (default 20)
  max_cells: 25000000  # largest map allowed, in cells (memory guard) (default 25000000)

mapper:
  mahalanobis_gate: 3  # σ beyond which a scan's cell height is an outlier: higher resets the cell, lower is ignored (default 3)
  top_band_sigmas: 5  # within one scan, points this many σ (the sensor's noise) below a cell's highest point are fused with it (default 5)
  min_variance: 1e-06  # m², floor of a cell's variance (default 1e-06)
  max_variance: 1  # m², cap of a cell's variance; the cell keeps its height (default 1)
  movement_update_period: 0  # s between movement updates (eq. 5); 0 = every frame (default 0)
  free_margin: 0  # m below the base height from which rays are traced as free space (default 0)

sensor:
  name: generic  # sensor model name (informational; presets set the numbers) (default generic)
  range_sigma: 0.02  # m, 1-σ range noise along the beam (default 0.02)
  beam_divergence: 0.003  # rad, 1-σ angular spread of the beam (default 0.003)
  min_range: 0.3  # m, closer returns are skipped (default 0.3)
  max_range: 100  # m, farther returns are skipped (default 100)

ground:
  tile_size: 1  # m, side of one ground-plane segment (default 1)
  n_iter: 3  # GPF plane refinements per segment (N_iter) (default 3)
  n_lpr: 20  # cells averaged into the lowest point representative (N_LPR) (default 20)
  th_seeds: 0.08  # m above the LPR that a seed may lie (Th_seeds), or mapper.mahalanobis_gate σ of a noisier cell's height (default 0.08)
  th_dist: 0.05  # m from the plane that a cell counts as ground (Th_dist), or mapper.mahalanobis_gate σ of a noisier cell's height (default 0.05)
  seed_band: 0.2  # m around the predicted ground that seed candidates must lie in (default 0.2)
  max_grade: 0.2  # extra seed band per metre of distance from ground already found (default 0.2)
  above_threshold: 0.1  # m above the ground that a cell is an obstacle, and mapper.mahalanobis_gate σ of its height (default 0.1)
  below_threshold: 0.1  # m below the ground that a cell is a hole, and mapper.mahalanobis_gate σ of its height (default 0.1)
  min_support: 8  # ground cells a segment needs to fit a plane of its own (default 8)

cluster:
  radius: 0.25  # m between cell centres that joins two obstacle cells (default 0.25)
  min_cells: 3  # smallest cluster reported as an obstacle (default 3)

negative:
  detection_radius: 8  # m from the robot searched for holes (Th_dist of section 3.4) (default 8)
  blind_radius: 0  # m around the robot never searched (0: none) (default 0)
  min_cells: 4  # hole cells a negative obstacle needs (default 4)
  hole_depth: 0.08  # m below the ground that a ray must prove before an unseen cell is a hole (default 0.08)
  edge_margin: 0.02  # m below the ground that an unseen cell crossed by a ray joins a proven hole (default 0.02)
  th_height: 0.1  # m, Th: far-side cells within base ± Th make a trench (default 0.1)
  trench_min_cells: 5  # N: far-side cells that confirm a trench (default 5)
  max_trench_span: 1.5  # m beyond the edge that a trench's far side may lie (default 1.5)

robot:
  sensor_height: 0.8  # m, sensor origin above the ground under the robot (the base height) (default 0.8)
  wheelbase: 0.6  # m, front to rear axle (default 0.6)
  track_width: 0.5  # m, left to right wheel (default 0.5)
  wheel_radius: 0.15  # m (default 0.15)
  ground_clearance: 0.15  # m under the chassis (default 0.15)
  max_step_height: 0.15  # m, tallest step the robot climbs (default 0.15)
  max_gap: 0.3  # m, widest gap the robot spans (default 0.3)
  max_drop: 0.15  # m, deepest drop the robot drives down and out of (default 0.15)

backend: cpu  # cpu | opencl | auto (env RELIEF_BACKEND overrides auto) (default cpu)
