# Spinning multi-beam LiDAR, sensor frame (x forward, y left, z up; z is the spin axis).
# Keys not given keep the defaults of gppc::DetectorConfig (`gppc config` prints them all).
ground:
  up: [0, 0, 1]
  max_tilt_deg: 30      # a LiDAR on a robot is mounted near level
  # 3 cm, with projection.min_height also 3 cm: a lying person's legs are 5-14 cm high, and
  # a 5 cm band took most of them for floor (seed 5000 lidar and seed 77 makehuman_lidar
  # scans: recall 0.865 -> 0.904 and 0.795 -> 0.812, axis error on the MakeHuman body 20.5 ->
  # 10.9 deg, precision 0.935 -> 0.927 and 0.927 -> 0.948; 2.5 cm changed nothing more).
  distance_threshold: 0.03
  noise_growth: 0       # range noise does not grow with the square of range
  # The refit's sample of 20000, not the camera's 10000: with the 3 cm band the plane must be
  # finer (10000 on the seed 9100 lidar scans: precision 0.942 -> 0.920, recall 0.936 -> 0.930).
  refit_size: 20000
grid:
  cell_size: 0.02
  max_range: 12.0
scan:
  fill_surface: true    # rings are up to a metre apart on a far body: fill between them
match:
  # The sensor sees a body's near half; its far half lies in the body's own shadow.
  occluded_credit: 0.3
  # The refinement turns up to 10 deg from a coarse hypothesis, not the camera's 5: with 5
  # (refine_angle_steps 1) the seed 9100 scans' precision fell 0.942 -> 0.931.
  refine_angle_steps: 2
  # Every template over the whole coarse turn (the camera's first round stops at 15 deg): a
  # scan's regions are as often round, where turns do not apply, and 15 gained only 3 % of the
  # 128-beam scan's instructions.
  coarse_turn_first_deg: 25
  # Statures 1.85 m only: with the near half seen, a short template fits it as well as a
  # whole-body one, and its centre lands off the body's (seed 5000, 500 lidar scenes).
  template_bank: templates_lidar.txt
  score_threshold: 0.45
