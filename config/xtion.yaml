# ASUS Xtion / Kinect-type RGB-D camera, optical frame (x right, y down, z forward).
# Keys not given keep the defaults of gppc::DetectorConfig (`gppc config` prints them all).
ground:
  up: [0, -1, 0]
  max_tilt_deg: 65
  distance_threshold: 0.02
  noise_growth: 0.003   # structured-light noise grows with depth^2
grid:
  cell_size: 0.02
  max_range: 5.0
