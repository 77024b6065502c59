#pragma once
/// \file
/// 2-D Lidar pose-graph SLAM: odometry-initialised ICP scan matching against a
/// local map of recent keyframes, loop closures (proximity candidates checked
/// at a fixed keyframe interval, verified by ICP fitness, added with a Huber
/// kernel) and pose-graph optimisation of the keyframes (pose_graph.h).
/// Frames: W = the map (the first keyframe's robot pose), O = odometry, R =
/// robot. Poses are (x, y, theta), metres and radians. Graph-based SLAM in
/// the sense of Lu and Milios (1997) and Grisetti et al., "A tutorial on
/// graph-based SLAM" (IEEE ITS Magazine 2010).

#include <Eigen/Core>
#include <functional>
#include <utility>
#include <vector>

#include "avslam/frontends/laser2d/icp2d.h"

namespace avslam {

/// One scan for the SLAM pipeline: returned beam endpoints in the robot frame.
struct LaserScan2D {
  double t_s = 0.0;
  Eigen::Vector3d T_O_R = Eigen::Vector3d::Zero();  ///< odometry pose at t_s
  std::vector<Eigen::Vector2d> points_R;            ///< hits only
};

/// Pipeline settings (defaults tuned on the Freiburg benchmark logs).
struct LaserSlam2DOptions {
  double voxel_m = 0.05;                 ///< scan downsampling cell
  double keyframe_distance_m = 0.25;
  double keyframe_angle_rad = 0.2;
  int local_map_keyframes = 8;
  Icp2DOptions tracking_icp_coarse = {20, 1.0, 0.7, 1e-4, 1e-5, 20};
  Icp2DOptions tracking_icp = {40, 0.3, 0.85, 1e-5, 1e-6, 20};
  /// ICP result vs odometry prediction: at most
  /// tracking_max_jump_m + tracking_max_jump_fraction * |odometry step|.
  double tracking_max_jump_m = 0.5;
  double tracking_max_jump_fraction = 0.0;
  /// Beyond that, up to tracking_wide_jump_m, only a clearly good match.
  double tracking_wide_jump_m = 0.0;
  double tracking_wide_max_rmse_m = 0.04;
  double tracking_wide_min_inlier_ratio = 0.85;
  double tracking_max_jump_rad = 0.35;
  /// A tracking match worse than this also tries tracking_rotation_hypotheses_rad
  /// (off by default: on the Freiburg logs it locks onto symmetric corridors
  /// more often than it rescues a bad odometry rotation).
  double tracking_good_rmse_m = 0.03;
  double tracking_good_inlier_ratio = 0.9;
  std::vector<double> tracking_rotation_hypotheses_rad;
  /// Odometry dropouts: when the odometry position has advanced by less
  /// than tracking_dropout_min_step_m per scan (its heading not at all)
  /// while the scan matching moved the robot by at least
  /// tracking_dropout_min_tracked_m (rad), a first fresh odometry step that
  /// makes up for that motion (at least as long, or turning at least as far
  /// the same way) predicts the position (heading) from the last scan whose
  /// odometry did move, T_W_A * (T_O_A^-1 T_O_R), not from the previous
  /// scan. The MIT CSAIL log freezes its odometry for 3-4 scans and then
  /// jumps by the whole missed motion (0.5-1 m, up to 1.5 rad) four times;
  /// tracked through the frozen scans by constant velocity, the robot would
  /// otherwise get that motion twice. Stops, slow motion the odometry
  /// under-reports without catching up (Intel, ACES: 0.1-0.3 m tracked over
  /// steps of 1-4 cm) and odometry that moves at every scan keep the
  /// previous-scan prediction.
  bool tracking_bridge_odometry_dropouts = true;
  double tracking_dropout_min_step_m = 0.01;
  double tracking_dropout_min_tracked_m = 0.1;
  double tracking_dropout_min_tracked_rad = 0.1;
  double tracking_max_rmse_m = 0.12;
  double tracking_min_inlier_ratio = 0.4;
  /// Scan-matching (odometry) edge noise.
  double odom_sigma_xy_m = 0.02;
  double odom_sigma_theta_rad = 0.005;
  /// Loop closures.
  int loop_interval_keyframes = 3;   ///< search every N-th keyframe
  int loop_min_separation_keyframes = 40;
  double loop_search_radius_m = 4.0;
  int loop_max_candidates = 3;
  int loop_map_half_width = 3;        ///< target = keyframes j-w..j+w
  Icp2DOptions loop_icp_coarse = {40, 1.0, 0.8, 1e-5, 1e-6, 30};
  Icp2DOptions loop_icp_fine = {40, 0.25, 0.85, 1e-5, 1e-6, 30};
  std::vector<double> loop_rotation_hypotheses_rad = {0.0, -0.15, 0.15};
  double loop_max_rmse_m = 0.06;
  double loop_min_inlier_ratio = 0.7;
  double loop_sigma_xy_m = 0.05;
  double loop_sigma_theta_rad = 0.01;
  double huber_delta = 1.0;           ///< whitened units
  /// Global loop search: first revisits that drift has carried beyond
  /// loop_search_radius_m. Every global_interval_keyframes-th keyframe k looks
  /// at keyframes j that are far from k along the graph (shortest path over
  /// the scan-matching chain and accepted loops, >= global_min_graph_distance_m)
  /// yet within global_drift_fraction x that distance of k in the estimate
  /// (capped at global_max_radius_m): a first revisit, as far as the graph
  /// knows. The global_max_candidates most similar by range histogram are
  /// matched by coarse-to-fine ICP from j's position under
  /// global_heading_hypotheses headings; a fit must be tight and its query
  /// not degenerate (below). A match alone is not trusted (a corridor fits
  /// many places): it waits until global_consistent_matches
  /// matches of distinct keyframes within global_consistency_window_keyframes
  /// agree on the correction (their relative poses in the matched map equal
  /// those in the estimate, within global_consistency_xy_m and
  /// global_consistency_theta_rad), as a loop must hold for consecutive
  /// keyframes (the consistency check of place recognition, e.g. Mur-Artal
  /// et al., ORB-SLAM, IEEE T-RO 2015, Sec. VI-A). The agreeing matches are
  /// then added without the Huber kernel, which would not let one edge move a
  /// chain by tens of metres.
  bool global_loops = true;
  int global_interval_keyframes = 3;
  double global_min_graph_distance_m = 30.0;
  double global_drift_fraction = 0.5;
  double global_max_radius_m = 50.0;
  int global_max_candidates = 3;
  int global_heading_hypotheses = 12;
  int global_query_keyframes = 3;     ///< query = keyframes k-q+1..k, in k's frame
  Icp2DOptions global_icp_coarse = {30, 1.5, 0.8, 1e-4, 1e-5, 15};
  double global_coarse_voxel_m = 0.2;  ///< query downsampling for the heading search
  double global_max_rmse_m = 0.03;
  double global_min_inlier_ratio = 0.9;
  /// A fitting query must also pin down translation in every direction:
  /// smaller / larger eigenvalue of sum n n^T over its point normals (PCA
  /// within global_normal_radius_m) at least this (a corridor gives < 0.1;
  /// Zhang et al., ICRA 2016, on degeneracy).
  double global_min_translation_constraint = 0.3;
  double global_normal_radius_m = 0.25;
  int global_consistent_matches = 3;
  int global_consistency_window_keyframes = 30;
  double global_consistency_xy_m = 0.3;
  double global_consistency_theta_rad = 0.05;
  /// After the run: up to this many passes of the proximity search over
  /// every keyframe in the final map (leaving out places a keyframe is
  /// already linked to), each followed by an optimisation, until a pass
  /// adds no loop. Loops missed while the map was still off (by metres
  /// before a global closure, by centimetres before any other) are found.
  int final_loop_passes = 4;
  /// LM stopping rule of each keyframe-graph optimisation.
  double optimizer_function_tolerance = 1e-6;
  /// Called after each scan (scans done, total); for progress display only.
  std::function<void(int, int)> progress;
};

/// Pipeline output.
struct LaserSlam2DResult {
  std::vector<double> t_s;                     ///< per input scan
  std::vector<Eigen::Vector3d> T_W_R;          ///< optimised
  std::vector<Eigen::Vector3d> T_W_R_scan_matching;  ///< scan-matching chain only (no loops)
  std::vector<Eigen::Vector3d> T_W_R_odometry;       ///< raw odometry (aligned at the first scan)
  std::vector<int> keyframes;                  ///< scan index of each keyframe
  std::vector<std::pair<int, int>> loops;      ///< accepted loop edges (keyframe indices)
  int matches_accepted = 0, matches_rejected = 0;  ///< tracking ICP
  int loops_tried = 0, loops_accepted = 0;
  /// Global search: ICP-verified matches, and matches added as loops after
  /// the consistency check (their edges are in loops too).
  int global_matches = 0, global_loops_accepted = 0;
  int global_degenerate = 0;  ///< fitting queries rejected as degenerate (corridors)
  int final_loop_passes = 0;  ///< final proximity passes that added loops
  int optimizations = 0;
  double final_chi2 = 0.0;
};

/// Runs the pipeline over scans in time order.
LaserSlam2DResult RunLaserSlam2D(const std::vector<LaserScan2D>& scans, const LaserSlam2DOptions& options);

/// How well a point set pins down a planar translation: the smaller over the
/// larger eigenvalue of sum n n^T over its points' normals (PCA of the
/// neighbours within radius_m; points with fewer than 4 are skipped). 0 for
/// parallel walls (a corridor: every normal across it, so a shift along it
/// costs a point-to-line alignment nothing), 1 when the normals are spread
/// evenly. The degeneracy measure of Zhang, Kaess and Singh, "On degeneracy
/// of optimization-based state estimation problems" (ICRA 2016), for the
/// translational part. O(n^2): for a few hundred points.
double TranslationConstraint2D(const std::vector<Eigen::Vector2d>& pts, double radius_m);

/// Voxel-grid downsampling (one point, the centroid, per cell).
std::vector<Eigen::Vector2d> VoxelDownsample2D(const std::vector<Eigen::Vector2d>& points, double cell_m);

}  // namespace avslam
