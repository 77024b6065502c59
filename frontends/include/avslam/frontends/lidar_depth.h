#pragma once
/// \file
/// Lidar depth for tracked image features (LIMO-style; Graeter, Wilczynski
/// and Lauer, "LIMO: Lidar-Monocular Visual Odometry", IROS 2018, Sec. III-B).
///
/// Per scan: every point p_L is moved into the image's camera frame,
///   p_C = T_Cimg_Cscan * T_C_L * p_L,
/// where T_Cimg_Cscan is the camera motion between the scan's reference
/// instant and the image's (identity when they coincide, as in KITTI where
/// scans are referenced to the camera trigger), and projected with the
/// camera's intrinsics and distortion into a grid of image cells.
/// Per feature:
///  1. gather the projected points within `search_radius_px` (nearest first,
///     at most `max_points`);
///  2. foreground/background test: if the depths of the gathered points
///     spread more than `max_depth_spread_m + max_depth_spread_rel * depth`,
///     the neighbourhood straddles a depth edge and no depth is given;
///  3. if most of the points are on the scan's ground plane (one RANSAC plane
///     per scan, normal near the Lidar's up axis) the ray is intersected with
///     that plane: sparse rings far away still give a good depth;
///  4. otherwise fit a local plane (PCA; LIMO Eq. (1)-(3)), reject it if the
///     points are not planar or are nearly collinear (one scan ring), and
///     intersect the feature's undistorted ray with it;
///  5. the depth is z of the intersection in C; its sigma follows from the
///     plane's residual, the distance of the intersection from the points'
///     centroid and the incidence angle, plus the depth change that a
///     `pixel_sigma_px` shift of the feature causes on that plane.
/// Each feature gets a depth and a sigma or a DepthFailure reason.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "avslam/core/calibration.h"
#include "avslam/core/camera.h"
#include "avslam/core/measurements.h"
#include "avslam/core/status.h"

namespace avslam {

/// Options of LidarDepthAssociator.
struct LidarDepthOptions {
  double search_radius_px = 8.0;      ///< neighbourhood in the image
  int min_points = 4;                 ///< fewer -> kTooFewPoints
  int max_points = 16;                ///< nearest in the image
  double max_depth_spread_m = 0.5;    ///< foreground/background test: absolute part
  double max_depth_spread_rel = 0.05; ///< ... plus this fraction of the median depth
  double max_plane_rms_m = 0.08;      ///< local plane residual
  double min_plane_extent_m = 0.03;   ///< 2nd PCA sigma; below -> one ring (kDegenerate)
  double max_incidence_deg = 88.0;    ///< angle between ray and plane normal (sigma grows as 1/cos)
  double min_depth_m = 0.5;
  double max_depth_m = 120.0;
  double range_sigma_m = 0.02;        ///< Lidar range noise, added to every sigma
  double pixel_sigma_px = 0.5;        ///< feature position noise: its effect on the depth enters sigma
  double max_sigma_m = 1.0;           ///< larger -> kUncertain
  // Ground plane.
  bool use_ground_plane = true;
  Eigen::Vector3d up_L = Eigen::Vector3d::UnitZ();  ///< Lidar's up axis
  double ground_max_tilt_deg = 10.0;  ///< normal vs up_L
  double ground_inlier_m = 0.10;
  double ground_min_inlier_fraction = 0.10;  ///< of the points in the camera's view
  double ground_min_drop_m = 0.3;     ///< the plane must lie at least this far below the Lidar
  double ground_point_fraction = 0.75;  ///< of a neighbourhood on the ground -> ground case
  int ground_ransac_iterations = 200;  ///< at most
  /// RANSAC stops once this is the probability that a hypothesis drawn so far
  /// is all inliers of the best plane (adaptive count, Hartley & Zisserman,
  /// "Multiple View Geometry", 2nd ed., sec. 4.7.1); 1 = always
  /// ground_ransac_iterations.
  double ground_ransac_confidence = 0.999;
  int ground_max_samples = 4000;
  std::uint32_t seed = 1;             ///< RANSAC sampling (deterministic)
  double max_time_difference_s = 0.06;  ///< |t_image - t_scan| above this without a motion -> kTimeGap

  /// Message names `frontend.lidar_depth.<field>`.
  Status Validate() const;
};

/// Why a feature got no depth.
enum class DepthFailure {
  kNone = 0,        ///< a depth was given
  kNoPoints,        ///< no Lidar point within the search radius
  kTooFewPoints,    ///< some, fewer than min_points
  kDepthSpread,     ///< foreground/background mixture (a depth edge)
  kNotPlanar,       ///< local plane residual too large
  kDegenerate,      ///< points (nearly) collinear: plane undetermined
  kGrazing,         ///< ray nearly parallel to the plane
  kOutOfRange,      ///< intersection behind the camera / outside [min, max] depth or far from the points
  kUncertain,       ///< sigma above max_sigma_m
  kTimeGap,         ///< scan and image too far apart in time and no motion given
};
const char* DepthFailureName(DepthFailure f);

/// The association result for one feature.
struct DepthAssociation {
  std::uint64_t id = 0;
  DepthFailure failure = DepthFailure::kNoPoints;
  double depth_m = 0.0;   ///< along C's z axis (valid only if ok())
  double sigma_m = 0.0;
  bool from_ground = false;  ///< the ground-plane case
  int num_points = 0;        ///< Lidar points used
  bool ok() const { return failure == DepthFailure::kNone; }
};

/// Per-scan statistics.
struct DepthAssociationStats {
  int scan_points = 0;
  int projected_points = 0;  ///< in front of the camera and inside the image
  bool ground_found = false;
  Eigen::Vector4d ground_plane_C = Eigen::Vector4d::Zero();  ///< n_C (unit), d: n.p + d = 0
  int ground_inliers = 0;
  int ground_hypotheses = 0;  ///< RANSAC planes drawn (adaptive count, at most ground_ransac_iterations)
  int features = 0;
  int with_depth = 0;
  int ground_depths = 0;
  std::vector<int> failures;  ///< count per DepthFailure value
};

/// Associates Lidar depth with image features (see the file comment).
/// Not thread-safe; holds the projected scan between SetScan and Associate.
class LidarDepthAssociator {
 public:
  /// Throws ConfigError on invalid options or a camera without size.
  LidarDepthAssociator(const PinholeCamera& camera, const Eigen::Isometry3d& T_C_L,
                       const LidarDepthOptions& options);
  /// From a Calibration: camera, T_C_L() and the two time offsets.
  LidarDepthAssociator(const Calibration& calib, const LidarDepthOptions& options);
  ~LidarDepthAssociator();
  LidarDepthAssociator(const LidarDepthAssociator&) = delete;
  LidarDepthAssociator& operator=(const LidarDepthAssociator&) = delete;

  /// Projects a scan for images near `scan.t_ns` (camera-clock time of the
  /// image is compared with the scan time through the two time offsets).
  /// T_Cimg_Cscan: camera motion from the scan instant to the image instant
  /// (use identity when they coincide).
  void SetScan(const LidarScan& scan, const Eigen::Isometry3d& T_Cimg_Cscan = Eigen::Isometry3d::Identity());
  /// Depth for every observation of `frame`, in the same order. Uses the last
  /// scan set; all kTimeGap if |t_image - t_scan| > max_time_difference_s and
  /// the scan was set with an identity motion.
  std::vector<DepthAssociation> Associate(const FeatureFrame& frame);
  /// SetScan + Associate.
  std::vector<DepthAssociation> Associate(const FeatureFrame& frame, const LidarScan& scan,
                                          const Eigen::Isometry3d& T_Cimg_Cscan = Eigen::Isometry3d::Identity());
  /// Statistics of the last Associate call.
  const DepthAssociationStats& stats() const;

  /// The successful associations as the Estimator's FeatureDepth list.
  static std::vector<FeatureDepth> ToFeatureDepths(const std::vector<DepthAssociation>& results);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avslam
