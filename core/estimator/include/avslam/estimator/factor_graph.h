#pragma once
/// \file
/// The factor graph shared by the sliding window and the BatchSmoother:
/// keyframes (pose, velocity, bias blocks), inverse-depth landmarks hosted in
/// keyframes, and the measurements that become factors. Which factors are
/// built is decided per keyframe by flags the Estimator sets from the mode:
///   imu_link     : IMU preintegration factor from the previous keyframe;
///   nonholonomic : zero lateral/vertical vehicle velocity at this keyframe;
///   stationary   : zero velocity at this keyframe;
///   camera       : reprojection factors of its observations (+ Lidar depths).
///
/// Blocks (docs/conventions.md): pose [qx qy qz qw px py pz] of T_W_B with
/// avslam::PoseManifold, v_W (3), bias [bg ba] (6), inverse depth (1) of a
/// landmark along the bearing of its first observation in its host camera.

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "avslam/core/calibration.h"
#include "avslam/core/marginalization.h"
#include "avslam/core/types.h"
#include "avslam/estimator/config.h"
#include "avslam/factors/imu_preintegration.h"

namespace avslam {

/// A Gaussian prior on a keyframe's state, tangent order
/// [dtheta, dp, dv, dbg, dba]; sigmas <= 0 leave that part free.
struct StatePrior {
  FullState value;
  Eigen::Matrix<double, 15, 1> sigmas = Eigen::Matrix<double, 15, 1>::Constant(-1.0);
};

/// One keyframe with its measurements.
struct GraphKeyframe {
  long id = 0;
  TimeNs t_ns = 0;  ///< IMU-clock instant of the state
  std::array<double, 7> pose{{0, 0, 0, 1, 0, 0, 0}};
  std::array<double, 3> vel{{0, 0, 0}};
  std::array<double, 6> bias{{0, 0, 0, 0, 0, 0}};
  /// IMU samples from the previous keyframe to this one (null: none).
  std::shared_ptr<ImuPreintegration> pim;
  bool imu_link = false;
  bool nonholonomic = false;
  /// False: the non-holonomic factor leaves out its vertical row
  /// (noise.nonholonomic_vertical_gate).
  bool nonholonomic_vertical = true;
  /// Bias-corrected body rate at the keyframe (rad/s, in B): the lever-arm
  /// term of the non-holonomic factor.
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();
  bool stationary = false;
  bool camera = false;
  /// Pixel observations (as measured, distorted) by feature id used by the window
  /// (observations of landmarks dropped at marginalisation are erased here)...
  std::map<std::uint64_t, Eigen::Vector2d> observations;
  /// ... and every observation as received (used by the BatchSmoother).
  std::map<std::uint64_t, Eigen::Vector2d> all_observations;
  /// Lidar depth (m, sigma m) by feature id in this keyframe.
  std::map<std::uint64_t, std::pair<double, double>> depths;
  std::optional<StatePrior> prior;  ///< e.g. the anchor on the first keyframe
  /// Absolute position prior (GPS-like): p_W and sigma (m).
  std::optional<std::pair<Eigen::Vector3d, double>> position_prior;
  int mode = 0;  ///< EstimatorMode at creation (as int: no estimator.h dependency)

  FullState State() const;
  void SetState(const FullState& s);
};

/// An inverse-depth landmark.
struct GraphLandmark {
  std::uint64_t key = 0;         ///< unique key in FactorGraph::landmarks
  std::uint64_t feature_id = 0;  ///< the track id of its observations
  long host_id = 0;
  Eigen::Vector2d uv_host = Eigen::Vector2d::Zero();   ///< pixel of the host observation (as measured)
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();  ///< (x/z, y/z, 1) in the host camera (undistorted)
  double inv_depth = 0.1;
  bool initialized = false;
  /// Its host left the window: no longer in window builds (kept for batch).
  bool retired = false;
  /// Point in W from the host's current pose.
  Eigen::Vector3d PointW(const GraphKeyframe& host, const Eigen::Isometry3d& T_B_C) const;
};

/// Keyframes (ordered by time) and landmarks. Storage is stable (addresses of
/// blocks do not move) as required by Ceres and LinearizedPrior.
struct FactorGraph {
  std::vector<std::unique_ptr<GraphKeyframe>> keyframes;
  std::map<std::uint64_t, std::unique_ptr<GraphLandmark>> landmarks;

  GraphKeyframe* Find(long id);
  const GraphKeyframe* Find(long id) const;
};

/// What to build into a ceres::Problem.
struct BuildOptions {
  size_t first = 0;             ///< index of the first keyframe in the graph
  size_t last = ~size_t(0);     ///< one past the last (clamped)
  bool landmarks = true;
  /// Batch: every observation (all_observations), one landmark per feature id
  /// (the earliest-hosted), retired landmarks included.
  bool batch = false;
  /// Window builds: only these landmark keys (nullptr = every landmark).
  const std::vector<std::uint64_t>* landmark_keys = nullptr;
  std::shared_ptr<const LinearizedPrior> marginalization_prior;
  /// The vehicle-frame mounting block [dpitch, dyaw, dx] estimated with the
  /// non-holonomic factors (NonHolonomicMountFactor), with its prior from
  /// the config; nullptr = the calibration's T_B_V is exact.
  double* vehicle_mount = nullptr;
  /// false: leave out the unary factors (priors, position prior,
  /// non-holonomic, zero-velocity) of keyframe `first`; incremental builds
  /// that append keyframes to a problem already holding it use this.
  bool first_unary_factors = true;
};

/// Counts of what a build added.
struct BuildResult {
  int imu_factors = 0;
  int reprojection_residuals = 0;
  int depth_residuals = 0;
  int nonholonomic_factors = 0;
  int zero_velocity_factors = 0;
  int landmarks = 0;
  /// Reprojection residual ids with their landmark and observing keyframe (for gating).
  struct Reproj {
    ceres::ResidualBlockId id;
    std::uint64_t landmark_key;
    std::uint64_t feature_id;
    long keyframe;
  };
  std::vector<Reproj> reprojections;
};

/// Builds the factors of keyframes [first, last) into `problem` (which must
/// not own manifolds: they are static) and returns the counts. Landmarks whose
/// host lies outside the range are skipped, as are uninitialised ones and
/// those with fewer than window.min_observations observations in range.
BuildResult BuildProblem(FactorGraph& graph, const Config& config, const Calibration& calib,
                         const BuildOptions& options, ceres::Problem* problem);

/// Of `keys`, the landmarks with a residual on a block of `kf` (those it
/// hosts and those it observes), retired ones excluded: what a build for
/// marginalising `kf` and the landmarks it hosts needs. Every other
/// landmark's residuals touch neither its blocks nor the hosted landmarks',
/// so a build restricted to these (BuildOptions::landmark_keys) gives the
/// Marginalizer the same residuals as the whole window.
std::vector<std::uint64_t> LandmarksTouching(const FactorGraph& graph, const GraphKeyframe& kf,
                                             const std::vector<std::uint64_t>& keys);

/// The shared PoseManifold instance (static storage).
const ceres::Manifold* PoseManifoldInstance();

/// Ceres options from the config (window or batch flavour).
void FillSolverOptions(const SolverConfig& config, bool batch, ceres::Solver::Options* options);

/// What SolveWindow did.
struct WindowSolveResult {
  bool schur = false;   ///< SchurSolver ran (else ceres::Solve)
  bool usable = false;  ///< the values are usable (Ceres' IsSolutionUsable)
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
};

/// Solves a window problem as the estimator does. With solver.window_solver
/// "schur", linear_solver DENSE_SCHUR and trust_region LEVENBERG_MARQUARDT,
/// SchurSolver runs with the size-1 blocks without a manifold (the landmark
/// inverse depths) eliminated; otherwise, or if the problem does not fit it,
/// ceres::Solve with FillSolverOptions. A window without landmarks
/// (`has_landmarks` false) solves with Ceres' DENSE_QR instead of a Schur
/// solver.
WindowSolveResult SolveWindow(const SolverConfig& config, bool has_landmarks, ceres::Problem* problem);

/// A prior factor as a LinearizedPrior on (pose, vel, bias) with diagonal
/// sqrt information (used for StatePrior and position priors).
std::shared_ptr<LinearizedPrior> MakeStatePrior(GraphKeyframe* kf, const StatePrior& prior, bool with_vel_bias);

}  // namespace avslam
