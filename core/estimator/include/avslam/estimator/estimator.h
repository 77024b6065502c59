#pragma once
/// \file
/// The Estimator facade: a sliding-window smoother over keyframes whose
/// factors are chosen at runtime by the mode and by the health of the sensors.
///
/// Modes (factor subsets):
///   imu  : IMU preintegration + non-holonomic + zero velocity when stationary
///          + priors; starts from a known attitude and velocity (SetInitialState).
///   rgbd : reprojection (inverse-depth landmarks) + Lidar depth priors; no IMU.
///   vi   : all of them, once the gravity initialiser has seeded roll/pitch
///          (until then the window runs as rgbd and gathers the data).
///   auto : the health monitor picks vi, rgbd or imu from the data.
/// A forced mode restricts the sensors that may be used; the active factor set
/// is that restriction intersected with the sensors the health monitor finds
/// usable, so `vi` with a dead camera runs the `imu` factors. Every change of
/// the active set is a ModeSwitch (time, from, to, reason), reported through
/// the callback and ModeSwitches(). The state carries over a switch: the same
/// keyframes stay in the window, only the factors change.
///
/// Frames: states are T_W_B (B = IMU), v_W, biases [bg, ba]; W is gravity
/// aligned, z up (vi, imu) or the frame of the first keyframe (rgbd without a
/// known initial attitude). Landmarks are inverse depths along the bearing of
/// their first observation in their host keyframe's camera.
///
/// Threads: none inside. Call the Add* functions from one thread, in time
/// order (IMU samples up to a frame's time before the frame).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "avslam/core/calibration.h"
#include "avslam/core/measurements.h"
#include "avslam/core/types.h"
#include "avslam/estimator/config.h"

namespace avslam {

/// The factor subset in use.
enum class EstimatorMode { kImu, kRgbd, kVi, kNone };

/// "imu", "rgbd", "vi", "none".
const char* EstimatorModeName(EstimatorMode mode);

/// One change of the active mode.
struct ModeSwitch {
  TimeNs t_ns = 0;
  EstimatorMode from = EstimatorMode::kNone;
  EstimatorMode to = EstimatorMode::kNone;
  std::string reason;  ///< e.g. "camera: no frame for 0.6 s"
};

/// A re-initialisation by the divergence monitor.
struct DivergenceEvent {
  TimeNs t_ns = 0;
  std::string reason;  ///< e.g. "speed 95.3 m/s > health.max_speed"
};

/// A change of one sensor's health as the health monitor sees it: a fault
/// (frozen camera, empty Lidar scan, NaN IMU sample, timeout, IMU implausible
/// against the camera...) or its end. Mode switches caused by it carry the
/// same reason.
struct HealthEvent {
  TimeNs t_ns = 0;
  std::string sensor;     ///< "camera", "imu" or "lidar"
  bool healthy = false;   ///< false: the fault starts; true: the sensor is back
  std::string reason;     ///< e.g. "camera: frozen (the same image 3 frames in a row)"
};

/// The newest estimate.
struct EstimatorState {
  bool valid = false;  ///< false until the first keyframe exists
  TimeNs t_ns = 0;
  FullState state;
  /// 15x15 covariance of [dtheta, dp, dv, dbg, dba] of the newest keyframe
  /// (tangent space), from the last window solve; has_covariance is false when
  /// not requested (WindowStats) or not computable.
  Eigen::Matrix<double, 15, 15> covariance = Eigen::Matrix<double, 15, 15>::Zero();
  bool has_covariance = false;
  EstimatorMode mode = EstimatorMode::kNone;
};

/// A keyframe as reported to callbacks and in the history.
struct KeyframeInfo {
  long id = 0;
  TimeNs t_ns = 0;
  FullState state;
  EstimatorMode mode = EstimatorMode::kNone;  ///< mode when it was created
  int num_landmarks = 0;                      ///< landmarks observed in it
};

/// One pose of the output trajectory (a camera frame or a keyframe).
struct TrajectoryPoint {
  TimeNs t_ns = 0;
  Eigen::Isometry3d T_W_B = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  EstimatorMode mode = EstimatorMode::kNone;
  bool is_keyframe = false;
};

/// Counters and timings.
struct EstimatorStats {
  long frames = 0;
  long keyframes = 0;
  long imu_samples = 0;
  long solves = 0;
  long marginalizations = 0;
  long outliers_removed = 0;    ///< observations above the chi-square gate
  long landmarks_removed = 0;   ///< behind the camera / out of depth range
  long imu_rejected = 0;        ///< NaN or saturated samples
  long imu_gaps_bridged = 0;    ///< IMU gaps bridged in `imu` mode (health.imu_bridge_max_gap_s)
  long frames_frozen = 0;       ///< frames identical to the previous one (not used)
  long lidar_scans_rejected = 0;  ///< scans with fewer than health.min_lidar_points finite points
  long health_events = 0;       ///< every HealthEvent (HealthEvents() keeps the first 1000)
  long nonholonomic_vertical_gated = 0;  ///< keyframes without the vertical row (noise.nonholonomic_vertical_gate)
  double solve_time_s = 0.0;
  double marginalization_time_s = 0.0;
  double total_time_s = 0.0;    ///< in the Add* calls
  /// Per keyframe update (solve + marginalisation): the only per-keyframe
  /// growth when window.keep_history is off (8 bytes a keyframe).
  std::vector<double> update_times_s;
};

/// A snapshot of the window for inspection and tests.
struct WindowSnapshot {
  std::vector<KeyframeInfo> keyframes;
  int num_landmarks = 0;
  int num_reprojection_residuals = 0;
  int num_imu_factors = 0;
  bool has_marginalization_prior = false;
};

class EstimatorImpl;

/// See the file comment.
class Estimator {
 public:
  /// Throws ConfigError if the config is invalid.
  Estimator(const Config& config, const Calibration& calib);
  ~Estimator();
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  /// The known initial state (attitude, velocity, optionally biases) at or
  /// before the first measurement: needed by `imu` mode; in `vi` and `auto`
  /// it seeds the first keyframe (the gravity initialiser still runs unless
  /// `skip_gravity_init`).
  void SetInitialState(const FullState& state, bool skip_gravity_init = false);

  /// One IMU sample, in time order. In `imu` mode the sample that ends a
  /// bridged gap (health.imu_bridge_max_gap_s) takes effect with the next
  /// one (the bridge needs the yaw rate's slope after the gap): until then
  /// Latest() is predicted from before the gap (the last sample held for at
  /// most 2.5 sample periods), and the frames meanwhile are predicted again
  /// once the bridge is in.
  void AddImu(const ImuSample& sample);
  /// Pre-tracked features of one camera frame (as the simulator or a front
  /// end gives them). An empty frame is a frame in which nothing was tracked.
  void AddFeatures(const FeatureFrame& frame);
  /// A grey camera image: tracked by the KLT front end
  /// (avslam/frontends/feature_tracker.h, created on first use with the
  /// calibration's camera), then as AddFeatures. `data` is row-major with
  /// `stride` bytes a row.
  void AddImage(TimeNs t_ns, const std::uint8_t* data, int width, int height, std::ptrdiff_t stride);
  /// Records a trajectory point at a camera trigger that delivered nothing
  /// (camera-clock t_ns): no measurement, the pose is predicted. Lets a caller
  /// keep one output pose per camera frame through an outage.
  void MarkFrameTime(TimeNs t_ns);
  /// Lidar depths of features in the frame at t_ns (from the association
  /// front end or the simulator); call before AddFeatures of that frame.
  void AddFeatureDepths(TimeNs t_ns, const std::vector<FeatureDepth>& depths);
  /// A Lidar sweep: used by the health monitor (empty / implausible scans);
  /// feature depths come from AddFeatureDepths.
  void AddLidarScan(const LidarScan& scan);

  /// Runs the BatchSmoother over every keyframe so far (from the window's
  /// estimates) and updates the trajectory; returns false if unusable, or
  /// without window.keep_history (the history was not kept).
  bool SmoothBatch();

  EstimatorState Latest() const;
  /// Computes the 15x15 marginal covariance of the newest keyframe now
  /// (ceres::Covariance on the current window); false if not computable.
  bool LatestCovariance(Eigen::Matrix<double, 15, 15>* covariance) const;

  /// The mode currently active (factor subset).
  EstimatorMode mode() const;
  const std::vector<ModeSwitch>& ModeSwitches() const;
  const std::vector<DivergenceEvent>& DivergenceEvents() const;
  /// Sensor faults and recoveries, in time order (the first 1000; the
  /// callback sees all).
  const std::vector<HealthEvent>& HealthEvents() const;
  /// Every camera frame (AddFeatures, MarkFrameTime) and every keyframe, in
  /// time order, with the latest estimates (keyframes at their final window
  /// values, frames relative to their keyframe). Points already passed to the
  /// trajectory callback are not repeated here: with a callback, Trajectory()
  /// holds only the points whose keyframe is still in the window.
  std::vector<TrajectoryPoint> Trajectory() const;
  /// Every keyframe still held: with window.keep_history every keyframe ever
  /// created, otherwise the window (and the few keyframes kept for the gravity
  /// initialiser), at their last estimates.
  std::vector<KeyframeInfo> KeyframeHistory() const;
  WindowSnapshot Window() const;
  const EstimatorStats& Stats() const;
  /// Whether the gravity initialiser has run successfully (vi possible).
  bool GravityInitialized() const;

  void SetKeyframeCallback(std::function<void(const KeyframeInfo&)> callback);
  void SetModeCallback(std::function<void(const ModeSwitch&)> callback);
  void SetDivergenceCallback(std::function<void(const DivergenceEvent&)> callback);
  void SetHealthCallback(std::function<void(const HealthEvent&)> callback);
  /// Streams the output trajectory: each point is passed once, when it is
  /// final (its keyframe has left the window and will not change), and is
  /// then not stored, so a long run's memory stays bounded. Call Trajectory()
  /// at the end for the points still in the window. Points are held back
  /// (up to 4 initializer_window_s + 5 s) while the gravity initialiser may
  /// still rotate them into the gravity-aligned frame.
  void SetTrajectoryCallback(std::function<void(const TrajectoryPoint&)> callback);

 private:
  std::unique_ptr<EstimatorImpl> impl_;
};

}  // namespace avslam
