// The one configuration of the detector. Every default and unit lives here; the CLI's YAML
// keys and the ROS parameters carry the same names and take these values as their defaults.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace gppc {

/// Ground plane by RANSAC (paper, Sec. IV-A and Alg. 2).
struct GroundConfig {
  float distance_threshold = 0.02f;  ///< inlier band t of Alg. 2 at zero range [m]
  /// Growth of the band with range r: t(r) = distance_threshold + noise_growth * r^2 [1/m].
  /// Structured-light depth noise grows with the square of depth (~17 mm at 3 m for an Xtion);
  /// a fixed band leaves far floor points outside it as striped "obstacles". 0 for LiDAR.
  float noise_growth = 0.003f;
  float probability = 0.99f;  ///< p of Eq. (1)-(2): chance that one sample is outlier-free
  int max_iterations = 2000;  ///< cap on N from Eq. (2) per plane hypothesis search
  /// Expected up direction in the sensor frame (need not be unit). Optical frames (x right,
  /// y down, z forward) have up = -y; LiDAR frames (x forward, y left, z up) have up = +z.
  std::array<float, 3> up = {0.0f, -1.0f, 0.0f};
  /// Largest angle between the floor normal and `up` [deg]. 65 admits a camera pitched down
  /// 60 deg; walls facing a level camera (90 deg) are never taken for the floor.
  float max_tilt_deg = 65.0f;
  float min_ground_fraction = 0.02f;  ///< least share of valid points on the floor [0..1]
  int min_ground_points = 200;        ///< least number of floor points
  int sample_size = 4096;   ///< points that score each hypothesis (a seeded subsample) [count]
  /// Points the least-squares refit and the floor test use [count]. 10000 for a camera's
  /// frame (20000 cost a VGA frame 8 % more instructions and changed no held-out figure beyond
  /// 1 mm of centre error); a LiDAR preset keeps 20000: its thin ground band needs the finer
  /// plane (10000 cost the seed 9100 scans 2.2 points of precision).
  int refit_size = 10000;
  float normal_voxel_size = 0.15f;  ///< voxel for the local-normal prefilter [m]
  int max_planes = 3;       ///< admissible planes compared before choosing the floor
  std::uint64_t seed = 1;   ///< seed of the random sampling: same seed, same plane
};

/// Removal of the plane's points and orthogonal projection of the rest (paper, Sec. IV-B).
struct ProjectionConfig {
  /// Lowest height above the floor that is kept [m]. The ground band of each point
  /// (GroundConfig t(r)) is also removed, whichever is higher.
  float min_height = 0.03f;
  /// Highest height kept [m]. A lying body is below ~0.5 m; walls above it, table tops and
  /// chair seats (0.45 m and up) are mostly outside. The matcher rejects what remains.
  float max_height = 0.6f;
};

/// Grid map on the ground plane (paper, Sec. IV-C, Eq. (9)).
struct GridConfig {
  float cell_size = 0.02f;  ///< edge of a square cell [m]
  float max_range = 10.0f;  ///< points farther than this from the sensor's foot are dropped [m]
};

/// Filling a sparse scan's surface between neighbouring returns (not in the paper; see
/// scan_surface.hpp). For spinning LiDARs, whose rings are far apart on the floor.
struct ScanConfig {
  bool fill_surface = false;     ///< fill the triangles of neighbouring returns into the grid
  float max_ring_gap = 0.8f;     ///< longest edge across rings that is filled, on the plane [m]
  float max_column_gap = 0.3f;   ///< longest edge along a ring that is filled, on the plane [m]
  float max_step = 0.2f;         ///< largest rise of a filled edge longer than 0.1 m [m]
};

/// Body detection on the grid map by rotated template matching (paper, Sec. IV-D).
struct MatchConfig {
  float angle_step_deg = 5.0f;    ///< rotation step of the templates [deg]
  float score_threshold = 0.4f;   ///< least score of a reported casualty [0..1]
  float nms_distance = 0.6f;      ///< a weaker detection whose centre is closer is dropped [m]
  float min_blob_area = 0.08f;    ///< least occupied area of a candidate region [m^2]
  float max_blob_extent = 3.2f;   ///< largest diagonal of a candidate region [m]
  float join_radius = 0.06f;      ///< gaps narrower than this join one region [m]
  /// What a body cell hidden in the shadow of a low obstacle (seen from the sensor) earns, on
  /// the scale of an occupied cell's 1 [0..1]. 0: such cells are unknown, no evidence. A
  /// LiDAR sees the near half of a body and nothing behind it; without credit the best
  /// template is a short one over the near half, its centre pulled toward the sensor.
  float occluded_credit = 0.0f;
  /// Rotation steps the refinement tries on each side of a coarse hypothesis [count]. The
  /// coarse search steps two rotations (10 deg): 1 covers every rotation within 5 deg of a
  /// coarse one, 2 lets the refinement turn 10 deg from it. 1 for a camera's frames (2 cost a VGA
  /// frame 3-5 % more instructions and changed no detection on the seed 5000 comparison
  /// scenes); the LiDAR preset keeps 2 (1 cost the seed 9100 scans 1.1 points of precision).
  int refine_angle_steps = 1;
  /// How far the coarse search turns a template from an elongated region's principal axis, each
  /// way [deg]: bent poses, and bodies seen in part, lie off the axis of what is seen of them.
  /// The turns are the odd rotation steps (with 5 deg steps: 5, 15, 25 deg), one at least.
  float coarse_turn_deg = 25.0f;
  /// The coarse search turns every template up to this far from the axis [deg] (one rotation
  /// step either way at least), and only the four best of them the rest of the way
  /// to coarse_turn_deg (a second round). Equal to
  /// coarse_turn_deg: every template the whole way. 15 for a camera's frames: 10-11 % fewer
  /// instructions on a VGA frame, and on the seed 5000 scenes 3 of 500 random ones changed
  /// their detections (one person missed: recall 0.996 -> 0.993), the other protocols none;
  /// with 5, 21 changed, 14 of them losing a score over 0.03 (a pose ranked below the 16th best
  /// template on the axis, for one). The LiDAR preset keeps 25: its scans search round regions
  /// as much as long ones, where the turns do not apply, and gain 3 %.
  float coarse_turn_first_deg = 15.0f;
  /// Template bank file written by `gppc templates`; empty: the bank built into the library.
  std::string template_bank;
  int threads = 1;  ///< worker threads for matching; 1: none. Results do not depend on it.
};

/// How the work is done on this machine; the results do not depend on it.
struct ComputeConfig {
  /// Use the AVX2 kernels (eight points a time) where the build has them (x86-64) and the CPU
  /// runs them, else the baseline ones (SSE2, four a time). Either way the output is the same
  /// bit for bit; false is for comparing the two, or for ruling the wide kernels out.
  bool avx2 = true;
};

struct DetectorConfig {
  GroundConfig ground;
  ProjectionConfig projection;
  GridConfig grid;
  ScanConfig scan;
  MatchConfig match;
  ComputeConfig compute;
};

/// Throws gppc::InvalidArgument naming the first absurd value (negative sizes, p outside
/// (0,1), a zero up vector, ...).
void validate(const DetectorConfig& config);

}  // namespace gppc
