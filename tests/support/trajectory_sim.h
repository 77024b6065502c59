#pragma once
/// \file
/// One analytic, smooth trajectory for factor and estimator tests (in the
/// spirit of GTSAM's Scenario / ScenarioRunner): exact navigation states, body
/// rates and specific force at any time, ideal or noisy IMU samples, landmarks
/// and camera observations, all mutually consistent.
///
/// Frames: W (z up, g_W = (0, 0, -g)), B = IMU. R_W_B = Rz(yaw) Ry(pitch) Rx(roll)
/// with each angle an analytic function of time, so body rates follow from the
/// ZYX Euler kinematics
///   omega_B = [r' - y' sin p;  p' cos r + y' sin r cos p;  -p' sin r + y' cos r cos p].

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "avslam/core/camera.h"
#include "avslam/core/conventions.h"
#include "avslam/core/types.h"

namespace avslam::test {

/// A pose T as the [qx qy qz qw px py pz] block of PoseManifold.
inline void PoseBlock(const Eigen::Isometry3d& T, double* b) {
  const Eigen::Quaterniond q(T.linear());
  b[0] = q.x(), b[1] = q.y(), b[2] = q.z(), b[3] = q.w();
  for (int i = 0; i < 3; ++i) b[4 + i] = T.translation()[i];
}

/// Analytic trajectory; see the file comment.
class TrajectorySim {
 public:
  enum class Kind {
    kDefault,   ///< 4-5 m/s, turning (yaw rate ~0.4 rad/s), rolling and pitching, up to ~2 m/s^2
    kImuChain,  ///< the W1-W3 workload trajectory (docs benchmark-workloads.md)
    kStatic,    ///< at rest, tilted (roll 0.05, pitch -0.03, yaw 0.7)
  };
  explicit TrajectorySim(Kind kind = Kind::kDefault, double gravity = kDefaultGravity);

  double gravity() const { return gravity_; }
  Eigen::Vector3d g_W() const { return GravityVector(gravity_); }

  /// Exact state at t seconds (t_ns = round(t * 1e9)).
  NavState State(double t) const;
  /// Angular velocity of B relative to W, in B (rad/s).
  Eigen::Vector3d OmegaB(double t) const;
  /// Acceleration of B in W (m/s^2).
  Eigen::Vector3d AccelW(double t) const;
  /// Specific force in B: R_W_B^T (a_W - g_W).
  Eigen::Vector3d SpecificForceB(double t) const;
  /// Ideal measurement at t (plus a constant bias).
  ImuSample IdealImu(double t, const ImuBias& bias = ImuBias()) const;

  /// Samples at rate_hz over [t0, t1): sample k at t_k = t0 + k / rate_hz holds the
  /// ideal value at the interval midpoint t_k + dt/2 (as the imu_chain workload),
  /// plus `bias`, plus white noise (sigma = density / sqrt(dt)) when rng != nullptr.
  std::vector<ImuSample> ImuSamples(double t0, double t1, double rate_hz, const ImuBias& bias = ImuBias(),
                                    const ImuNoise* noise = nullptr, std::mt19937* rng = nullptr) const;

  /// Camera looking forward along B's x axis (C: x right, y down, z forward),
  /// 0.1 m ahead of and 0.05 m above the IMU.
  static Eigen::Isometry3d DefaultT_B_C();

  /// n landmarks in W spread 4-40 m ahead of the trajectory over [t0, t1],
  /// 2-12 m to either side, -2..+4 m in height.
  std::vector<Eigen::Vector3d> MakeLandmarks(int n, double t0, double t1, std::mt19937* rng) const;

  /// One landmark seen in a camera frame.
  struct Observation {
    int landmark_id;
    Eigen::Vector2d uv;   ///< pixel
    Eigen::Vector3d p_C;  ///< landmark in the camera frame
  };
  /// Landmarks in front of the camera (z > min_depth) that project inside the image.
  std::vector<Observation> Observe(double t, const Eigen::Isometry3d& T_B_C, const PinholeCamera& camera,
                                   const std::vector<Eigen::Vector3d>& landmarks, double min_depth = 0.5) const;

 private:
  // Position and Euler angles with first and second time derivatives.
  void Evaluate(double t, Eigen::Vector3d* p, Eigen::Vector3d* v, Eigen::Vector3d* a, Eigen::Vector3d* rpy,
                Eigen::Vector3d* rpy_dot) const;
  Kind kind_;
  double gravity_;
};

/// A host and a target view of the same landmarks, for the tests of factors
/// on a host-anchored landmark: the host camera's observations at th (min
/// depth 1 m), the target camera's T_Ct_W at tt, and both body poses as
/// PoseManifold blocks.
struct TwoViews {
  std::vector<TrajectorySim::Observation> host;
  Eigen::Isometry3d T_Ct_W = Eigen::Isometry3d::Identity();
  double pose_host[7], pose_target[7];
};
TwoViews MakeTwoViews(const TrajectorySim& sim, const Eigen::Isometry3d& T_B_C, const PinholeCamera& camera,
                      const std::vector<Eigen::Vector3d>& landmarks, double th, double tt);

}  // namespace avslam::test
