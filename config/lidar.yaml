# Spinning multi-beam LiDAR, sensor frame (x forward, y left, z up).
ground:
  up: [0, 0, 1]
  max_tilt_deg: 30      # a LiDAR on a robot is mounted near level
  distance_threshold: 0.05
  noise_growth: 0       # range noise does not grow with the square of range
grid:
  cell_size: 0.02
  max_range: 12.0
