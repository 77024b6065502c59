#include "avslam/estimator/estimator.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <sstream>

#include "avslam/core/ceres_log.h"
#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/log.h"
#include "avslam/core/marginalization.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/estimator/divergence_monitor.h"
#include "avslam/estimator/batch_smoother.h"
#include "avslam/estimator/factor_graph.h"
#include "avslam/factors/imu_preintegration.h"
#include "avslam/factors/nonholonomic_factor.h"
#include "avslam/frontends/feature_tracker.h"
#include "avslam/frontends/image.h"
#include "factor_adapters.h"
#include "gravity_seed.h"

namespace avslam {

const char* EstimatorModeName(EstimatorMode mode) {
  switch (mode) {
    case EstimatorMode::kImu:
      return "imu";
    case EstimatorMode::kRgbd:
      return "rgbd";
    case EstimatorMode::kVi:
      return "vi";
    case EstimatorMode::kNone:
      return "none";
  }
  return "none";
}

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string Fmt(double v, int prec = 2) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}

// Health of one sensor stream. Reported (on_change, a HealthEvent): a fault
// when the sensor was usable or the fault differs from the one reported, and
// the recovery once the sensor is usable again (after the recovery hold;
// CheckRecovered), so that a flapping sensor gives one fault and one recovery.
struct SensorHealth {
  bool ever = false;     // any good message yet
  bool ok = false;       // currently healthy
  TimeNs last_good = 0;  // last good message
  TimeNs ok_since = 0;   // healthy since (for the recovery hold)
  std::string reason;    // why it last changed
  bool reported_bad = false;
  std::string reported_reason;
  std::function<void(bool healthy, TimeNs t, const std::string& reason)> on_change;

  void Good(TimeNs t, double hold_s, const std::string& why_back) {
    if (!ever) {
      ever = true;
      ok = true;
      ok_since = t - SecToNs(hold_s) - 1;
      reason = why_back;
    } else if (!ok) {
      ok = true;
      ok_since = t;
      reason = why_back;
    }
    last_good = t;
  }
  void Bad(TimeNs t, const std::string& why) {
    if (ok) reason = why;
    if (!reported_bad || (ok && why != reported_reason)) {
      reported_bad = true;
      reported_reason = why;
      if (on_change) on_change(false, t, why);
    }
    ok = false;
  }
  void CheckRecovered(TimeNs now, double hold_s) {
    if (!reported_bad || !Usable(now, hold_s)) return;
    reported_bad = false;
    if (on_change) on_change(true, now, reason);
  }
  bool Usable(TimeNs now, double hold_s) const { return ok && DtSec(ok_since, now) >= hold_s; }
};

struct FrameRecord {
  TimeNs t_ns = 0;
  long kf_id = -1;
  Eigen::Isometry3d T_kf_B = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  EstimatorMode mode = EstimatorMode::kNone;
  bool is_keyframe = false;
};

bool UsesImu(EstimatorMode m) { return m == EstimatorMode::kImu || m == EstimatorMode::kVi; }
bool UsesCamera(EstimatorMode m) { return m == EstimatorMode::kRgbd || m == EstimatorMode::kVi; }

}  // namespace

class EstimatorImpl {
 public:
  EstimatorImpl(const Config& config, const Calibration& calib) : cfg_(config), calib_(calib) {
    cfg_.Validate().ThrowIfError();
    allow_imu_ = cfg_.mode != "rgbd";
    allow_camera_ = cfg_.mode != "imu";
    auto hook = [this](SensorHealth* h, const char* sensor) {
      h->on_change = [this, sensor](bool healthy, TimeNs t, const std::string& why) {
        ReportHealth(sensor, healthy, t, why);
      };
    };
    hook(&camera_health_, "camera");
    hook(&imu_health_, "imu");
    hook(&lidar_health_, "lidar");
  }

  // ---- input -------------------------------------------------------------
  void SetInitialState(const FullState& s, bool skip_gravity_init) {
    AVSLAM_CHECK(graph_.keyframes.empty()) << "SetInitialState must be called before the first keyframe";
    const bool finite = s.nav.R_W_B.allFinite() && s.nav.p_W.allFinite() && s.nav.v_W.allFinite() &&
                        s.bias.Vector().allFinite();
    if (!finite) throw InputError("initial state", 0, "state", "non-finite value in the initial state");
    initial_ = s;
    have_initial_ = true;
    if (skip_gravity_init) gravity_init_ = true;
  }

  void AddImu(const ImuSample& s) {
    const auto t0 = Clock::now();
    ++stats_.imu_samples;
    const bool finite = s.gyro.allFinite() && s.accel.allFinite();
    const bool saturated = finite && (s.gyro.cwiseAbs().maxCoeff() >= cfg_.health.gyro_saturation ||
                                      s.accel.cwiseAbs().maxCoeff() >= cfg_.health.accel_saturation);
    const TimeNs newest = pending_bridge_ ? pending_bridge_->t_ns : last_imu_.t_ns;
    if (have_imu_ && s.t_ns <= newest)
      throw InputError("imu", 0, "t_ns", "IMU timestamps must increase (" + std::to_string(s.t_ns) +
                                             " after " + std::to_string(newest) + ")");
    // A bridged gap waits for the sample after its end (the yaw rate's slope
    // there, BridgeGap); an invalid sample or another gap leaves it without.
    if (pending_bridge_) {
      const ImuSample end = *pending_bridge_;
      pending_bridge_.reset();
      const bool slope = finite && !saturated && DtSec(end.t_ns, s.t_ns) <= ImuMaxGap();
      FinishBridge(end, slope ? &s : nullptr);
    }
    if (!finite || saturated) {
      ++stats_.imu_rejected;
      imu_health_.Bad(s.t_ns, finite ? "imu: saturated sample" : "imu: non-finite sample");
      interval_clean_ = false;
      Advance(s.t_ns);
      stats_.total_time_s += Seconds(t0, Clock::now());
      return;
    }
    // The nominal period (median of the first intervals) scales the gap and
    // timeout thresholds: KITTI's raw OXTS runs at 10 Hz, simulators at 100.
    // It is updated before the timeout check below, so that the first
    // interval of a 10 Hz stream is not taken for an outage.
    if (have_imu_ && imu_periods_.size() < 21 && s.t_ns > last_imu_.t_ns) {
      imu_periods_.push_back(DtSec(last_imu_.t_ns, s.t_ns));
      std::vector<double> p = imu_periods_;
      std::nth_element(p.begin(), p.begin() + p.size() / 2, p.end());
      imu_period_ = p[p.size() / 2];
    }
    // A gap longer than the IMU timeout with no other message meanwhile (every
    // sensor lost) is noticed here, before the sample counts as good, so that
    // the recovery hold applies to it as to any other outage.
    if (have_imu_ && imu_health_.ok && DtSec(imu_health_.last_good, s.t_ns) > ImuTimeout()) Advance(s.t_ns);
    bool contiguous = false;  // integrated from last_imu_
    if (have_imu_) {
      const double gap = DtSec(last_imu_.t_ns, s.t_ns);
      if (gap > ImuMaxGap() && last_imu_valid_ && Bridging() && gap <= cfg_.health.imu_bridge_max_gap_s) {
        pending_bridge_ = s;
        bridge_kf_id_ = LastKfId();
        imu_health_.Good(s.t_ns, cfg_.health.recovery_hold_s, "imu: samples are back");
        stats_.total_time_s += Seconds(t0, Clock::now());
        return;
      } else if (gap > ImuMaxGap() || !last_imu_valid_) {
        SkipToSample(s);
      } else {
        IntegrateTo(s.t_ns, &s);
        contiguous = true;
      }
    } else {
      imu_time_ = s.t_ns;
    }
    AcceptImu(s, contiguous);
    stats_.total_time_s += Seconds(t0, Clock::now());
  }

  void AddFeatureDepths(TimeNs t_ns, const std::vector<FeatureDepth>& depths) {
    pending_depth_t_ = t_ns;
    pending_depths_.clear();
    int good = 0;
    for (const FeatureDepth& d : depths) {
      if (!(std::isfinite(d.depth_m) && d.depth_m > 0.0)) continue;
      const double sigma = d.sigma_m > 0.0 ? d.sigma_m
                                           : cfg_.noise.depth_sigma_m + cfg_.noise.depth_sigma_relative * d.depth_m;
      pending_depths_[d.id] = {d.depth_m, sigma};
      ++good;
    }
    const TimeNs t = t_ns + SecToNs(calib_.time_offset_lidar_s);
    if (good > 0) lidar_health_.Good(t, cfg_.health.recovery_hold_s, "lidar: depths are back");
  }

  void AddLidarScan(const LidarScan& scan) {
    const TimeNs t = scan.t_ns + SecToNs(calib_.time_offset_lidar_s);
    int finite = 0;
    for (const auto& p : scan.points)
      if (p.allFinite()) ++finite;
    if (finite < cfg_.health.min_lidar_points) {
      ++stats_.lidar_scans_rejected;
      lidar_health_.Bad(t, finite == 0 ? "lidar: empty scan (0 points < health.min_lidar_points)"
                                       : "lidar: scan with " + std::to_string(finite) +
                                             " points < health.min_lidar_points");
      lidar_scan_bad_ = true;
    } else {
      lidar_scan_bad_ = false;
      lidar_health_.Good(t, cfg_.health.recovery_hold_s, "lidar: scans are back");
    }
  }

  void AddFeatures(const FeatureFrame& frame) { AddFeatures(frame, false); }

  // image_repeated: AddImage saw the same pixels as in the previous image.
  void AddFeatures(const FeatureFrame& frame, bool image_repeated) {
    const auto t0 = Clock::now();
    ++stats_.frames;
    const TimeNs t = frame.t_ns + SecToNs(calib_.time_offset_camera_s);
    std::map<std::uint64_t, Eigen::Vector2d> obs;
    for (const FeatureObservation& o : frame.observations)
      if (std::isfinite(o.u) && std::isfinite(o.v)) obs[o.id] = Eigen::Vector2d(o.u, o.v);
    const int n = static_cast<int>(obs.size());
    // A frozen camera: the same image again (or exactly the same pixels of
    // the same tracks, which a live camera's noise never repeats). Such a
    // frame claims zero motion: it is not a measurement.
    const bool repeated = image_repeated || (n > 0 && obs == last_frame_obs_);
    if (!image_repeated) last_frame_obs_ = obs;
    if (repeated) {
      ++frozen_run_;
      ++stats_.frames_frozen;
      if (frozen_run_ >= cfg_.health.frozen_camera_frames) {
        camera_alone_good_ = 0;
        camera_health_.Bad(t, "camera: frozen (the same image " + std::to_string(frozen_run_ + 1) +
                                  " frames in a row)");
      }
      pending_depths_.clear();
      MarkFrameAt(t);
      stats_.total_time_s += Seconds(t0, Clock::now());
      return;
    }
    frozen_run_ = 0;
    camera_alone_good_ = n >= cfg_.health.min_features_alone ? t : 0;
    if (n >= cfg_.health.min_tracked_features) {
      camera_health_.Good(t, cfg_.health.recovery_hold_s, "camera: features are back");
    } else {
      camera_health_.Bad(t, "camera: " + std::to_string(n) + " features < health.min_tracked_features");
    }
    if (pending_depth_t_ != frame.t_ns) pending_depths_.clear();
    Advance(t);

    bool made_kf = false;
    if (UsesCamera(mode_)) {
      if (graph_.keyframes.empty()) {
        CreateFirstKeyframe(t, &obs);
        made_kf = true;
      } else if (IsKeyframe(t, obs)) {
        CreateKeyframe(t, &obs);
        made_kf = true;
      }
    } else if (mode_ == EstimatorMode::kImu && graph_.keyframes.empty()) {
      CreateFirstKeyframe(t, nullptr);
      made_kf = true;
    }
    if (!made_kf) RecordFrame(t, &obs);
    pending_depths_.clear();
    stats_.total_time_s += Seconds(t0, Clock::now());
  }

  void AddImage(TimeNs t_ns, const std::uint8_t* data, int width, int height, std::ptrdiff_t stride) {
    if (!tracker_) tracker_ = std::make_unique<FeatureTracker>(calib_.camera, FeatureTrackerOptions());
    GrayImageView view;
    view.data = data;
    view.width = width;
    view.height = height;
    view.stride = stride;
    if (!view.Valid()) throw InputError("image", 0, "data", "empty or invalid image");
    // FNV-1a over the pixels: a frozen camera repeats the image exactly.
    std::uint64_t hash = 1469598103934665603ull;
    for (int r = 0; r < height; ++r) {
      const std::uint8_t* row = data + r * stride;
      for (int c = 0; c < width; ++c) hash = (hash ^ row[c]) * 1099511628211ull;
    }
    hash ^= (static_cast<std::uint64_t>(width) << 32) ^ static_cast<std::uint64_t>(height);
    const bool repeated = have_image_hash_ && hash == last_image_hash_;
    have_image_hash_ = true;
    last_image_hash_ = hash;
    if (repeated) {
      FeatureFrame empty;
      empty.t_ns = t_ns;
      AddFeatures(empty, true);
      return;
    }
    const TrackerOutput out = tracker_->Track(t_ns, view);
    AddFeatures(out.frame, false);
  }

  bool SmoothBatch() {
    if (!cfg_.window.keep_history) {
      AVSLAM_LOG(kWarning) << "SmoothBatch needs window.keep_history (marginalised keyframes were dropped)";
      return false;
    }
    // The non-holonomic factors take the vehicle frame's mounting the window
    // estimated (held: it is one block on every keyframe, which would end the
    // chain structure). With T_B_V as given, KITTI's OXTS, pitched 0.4-0.8
    // deg against the direction of travel, loses speed wherever the vertical
    // row holds it.
    Calibration calib = calib_;
    if (const double* m = MountBlock()) calib.T_B_V = NonHolonomicMountFactor::Mounted(calib_.T_B_V, m);
    BatchSmoother smoother(cfg_, calib);
    const BatchResult r = smoother.Smooth(&graph_);
    AVSLAM_LOG(kInfo) << "batch smoothing of " << graph_.keyframes.size() << " keyframes: " << r.summary;
    return r.usable;
  }

  void MarkFrameTime(TimeNs t_ns) {
    const auto t0 = Clock::now();
    MarkFrameAt(t_ns + SecToNs(calib_.time_offset_camera_s));
    stats_.total_time_s += Seconds(t0, Clock::now());
  }

  // ---- output ------------------------------------------------------------
  EstimatorState Latest() const { return latest_; }
  EstimatorMode mode() const { return mode_; }
  const std::vector<ModeSwitch>& switches() const { return switches_; }
  const std::vector<DivergenceEvent>& divergences() const { return divergences_; }
  const std::vector<HealthEvent>& health_events() const { return health_events_; }
  const EstimatorStats& stats() const { return stats_; }
  bool gravity_init() const { return gravity_init_; }

  std::vector<TrajectoryPoint> Trajectory() const {
    std::vector<TrajectoryPoint> out(done_.begin(), done_.end());
    for (const FrameRecord& f : frames_) out.push_back(Point(f));
    return out;
  }

  std::vector<KeyframeInfo> History() const {
    std::vector<KeyframeInfo> out;
    for (const auto& kf : graph_.keyframes) out.push_back(Info(*kf));
    return out;
  }

  WindowSnapshot Window() const {
    WindowSnapshot w;
    for (size_t i = win_begin_; i < graph_.keyframes.size(); ++i) w.keyframes.push_back(Info(*graph_.keyframes[i]));
    w.num_landmarks = last_build_.landmarks;
    w.num_reprojection_residuals = last_build_.reprojection_residuals;
    w.num_imu_factors = last_build_.imu_factors;
    w.has_marginalization_prior = marg_prior_ != nullptr;
    return w;
  }

  bool LatestCovariance(Eigen::Matrix<double, 15, 15>* cov) const {
    if (graph_.keyframes.empty()) return false;
    auto* self = const_cast<EstimatorImpl*>(this);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BuildOptions bo;
    bo.first = win_begin_;
    bo.marginalization_prior = marg_prior_;
    bo.vehicle_mount = MountBlock();
    const std::vector<std::uint64_t> keys = ActiveKeys();
    bo.landmark_keys = &keys;
    BuildProblem(self->graph_, cfg_, calib_, bo, &problem);
    GraphKeyframe* kf = self->graph_.keyframes.back().get();
    std::vector<const double*> blocks = {kf->pose.data()};
    const bool full = problem.HasParameterBlock(kf->vel.data()) && problem.HasParameterBlock(kf->bias.data());
    if (full) {
      blocks.push_back(kf->vel.data());
      blocks.push_back(kf->bias.data());
    }
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    ceres::Covariance covariance(co);
    if (!covariance.Compute(blocks, &problem)) return false;
    const int n = full ? 15 : 6;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(n, n);
    if (!covariance.GetCovarianceMatrixInTangentSpace(blocks, C.data())) return false;
    cov->setZero();
    cov->topLeftCorner(n, n) = C;
    if (!cov->allFinite()) return false;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C);
    if (es.eigenvalues().minCoeff() <= 0.0) return false;
    return true;
  }

  std::function<void(const KeyframeInfo&)> kf_callback_;
  std::function<void(const ModeSwitch&)> mode_callback_;
  std::function<void(const DivergenceEvent&)> divergence_callback_;
  std::function<void(const HealthEvent&)> health_callback_;
  std::function<void(const TrajectoryPoint&)> trajectory_callback_;

 private:
  // The vehicle-frame mounting block of the non-holonomic factors (null when
  // the config takes Calibration::T_B_V as exact).
  double* MountBlock() const {
    const NoiseConfig& nz = cfg_.noise;
    if (!(nz.nonholonomic_mount_angle_sigma_rad > 0.0 || nz.nonholonomic_mount_lever_sigma_m > 0.0)) return nullptr;
    return const_cast<double*>(mount_.data());
  }
  double ImuMaxGap() const { return std::max(cfg_.health.imu_max_gap_s, 2.5 * imu_period_); }
  double ImuTimeout() const {
    const double t = std::max(cfg_.health.imu_timeout_s, 3.5 * imu_period_);
    return Bridging() ? std::max(t, cfg_.health.imu_bridge_max_gap_s) : t;
  }

  std::vector<std::uint64_t> ActiveKeys() const {
    std::vector<std::uint64_t> keys;
    keys.reserve(active_.size());
    for (const auto& [fid, key] : active_) keys.push_back(key);
    return keys;
  }
  GraphKeyframe* LastKf() { return graph_.keyframes.empty() ? nullptr : graph_.keyframes.back().get(); }
  long LastKfId() const { return graph_.keyframes.empty() ? -1 : graph_.keyframes.back()->id; }
  size_t WindowSize() const { return graph_.keyframes.size() - win_begin_; }

  TrajectoryPoint Point(const FrameRecord& f) const {
    const GraphKeyframe* kf = graph_.Find(f.kf_id);
    TrajectoryPoint p;
    p.t_ns = f.t_ns;
    p.mode = f.mode;
    p.is_keyframe = f.is_keyframe;
    if (kf) {
      const FullState s = kf->State();
      p.T_W_B = s.nav.T_W_B() * f.T_kf_B;
      p.v_W = f.is_keyframe ? s.nav.v_W : f.v_W;
    }
    return p;
  }

  // Without window.keep_history: drops the keyframes that left the window
  // (but the newest of them, which the velocity fill and the constant-
  // velocity guess use, and, until the gravity initialiser has run, those it
  // may still use), the retired landmarks they host, and finalises the
  // trajectory points of the dropped keyframes. Keeps memory independent of
  // the length of the run.
  void ReleaseHistory() {
    if (cfg_.window.keep_history || graph_.keyframes.empty()) return;
    const TimeNs newest = graph_.keyframes.back()->t_ns;
    size_t drop = 0;
    while (drop + 1 < win_begin_) {
      const GraphKeyframe* k = graph_.keyframes[drop].get();
      if (!gravity_init_ && allow_imu_ && DtSec(k->t_ns, newest) <= cfg_.initializer_window_s + 1.0) break;
      if (marg_prior_ && marg_prior_->IndexOf(k->pose.data()) >= 0) break;  // never: it left the window
      ++drop;
    }
    if (drop == 0) return;
    const long first_kept = graph_.keyframes[drop]->id;
    while (!frames_.empty() && frames_.front().kf_id < first_kept) {
      done_.push_back(Point(frames_.front()));
      frames_.pop_front();
    }
    graph_.keyframes.erase(graph_.keyframes.begin(), graph_.keyframes.begin() + static_cast<std::ptrdiff_t>(drop));
    win_begin_ -= drop;
    for (auto it = graph_.landmarks.begin(); it != graph_.landmarks.end();) {
      const GraphLandmark* lm = it->second.get();
      if (lm->retired && lm->host_id < first_kept && !(marg_prior_ && marg_prior_->IndexOf(&lm->inv_depth) >= 0)) {
        it = graph_.landmarks.erase(it);
      } else {
        ++it;
      }
    }
    FlushTrajectory();
  }

  // Passes the finalised points to the trajectory callback, holding them
  // back while the gravity initialiser may still rotate them (bounded).
  void FlushTrajectory() {
    if (!trajectory_callback_) return;
    const bool hold = !gravity_init_ && allow_imu_;
    const TimeNs horizon = SecToNs(4.0 * cfg_.initializer_window_s + 5.0);
    while (!done_.empty() && (!hold || now_ - done_.front().t_ns > horizon)) {
      trajectory_callback_(done_.front());
      done_.pop_front();
    }
  }

  KeyframeInfo Info(const GraphKeyframe& kf) const {
    KeyframeInfo k;
    k.id = kf.id;
    k.t_ns = kf.t_ns;
    k.state = kf.State();
    k.mode = static_cast<EstimatorMode>(kf.mode);
    k.num_landmarks = static_cast<int>(kf.observations.size());
    return k;
  }

  // Integrates the IMU from imu_time_ up to t (IMU clock). The held model
  // (and any interval past the newest sample: the next is not known yet)
  // holds the last sample; the instant model with the next sample known
  // integrates the mean over [imu_time_, t] of the linear interpolation
  // between the last sample and `next`, its value at the sub-interval's mid
  // time.
  void IntegrateTo(TimeNs t, const ImuSample* next = nullptr) {
    // Without the next sample the last one is held, but not across a gap:
    // that part is bridged (imu mode, BridgeGap) or the interval is dropped.
    if (next == nullptr && have_imu_) t = HeldUntil(t);
    if (!have_imu_ || !last_imu_valid_ || t <= imu_time_) return;
    const double dt = DtSec(imu_time_, t);
    Eigen::Vector3d gyro = last_imu_.gyro, accel = last_imu_.accel;
    if (next != nullptr && instant_samples_ && next->t_ns > last_imu_.t_ns) {
      const double span = DtSec(last_imu_.t_ns, next->t_ns);
      const double u = (DtSec(last_imu_.t_ns, imu_time_) + 0.5 * dt) / span;
      gyro += u * (next->gyro - last_imu_.gyro);
      accel += u * (next->accel - last_imu_.accel);
    }
    if (pim_open_) pim_open_->Integrate(gyro, accel, dt);
    imu_time_ = t;
    recent_.push_back({t, dt, gyro, accel});
    const TimeNs keep = SecToNs(cfg_.noise.stationary_window_s);
    while (!recent_.empty() && recent_.front().t_end_ns <= t - keep) recent_.pop_front();
  }

  // How far the last sample is held towards t: not past ImuMaxGap() after it.
  TimeNs HeldUntil(TimeNs t) const { return HeldUntil(t, last_imu_.t_ns); }
  TimeNs HeldUntil(TimeNs t, TimeNs sample_t) const { return std::min(t, sample_t + SecToNs(ImuMaxGap())); }

  // The bookkeeping of a sample that is in: it becomes the last, the IMU is
  // healthy, and in `imu` mode it may make a keyframe. `contiguous`: it was
  // integrated from the one before (whose slope BridgeGap may use).
  void AcceptImu(const ImuSample& s, bool contiguous) {
    prev_imu_valid_ = contiguous;
    if (contiguous) prev_imu_ = last_imu_;
    last_imu_ = s;
    last_imu_valid_ = true;
    have_imu_ = true;
    imu_health_.Good(s.t_ns, cfg_.health.recovery_hold_s, "imu: samples are back");
    imu_buffer_.push_back(s);
    while (imu_buffer_.size() > 2 && DtSec(imu_buffer_.front().t_ns, s.t_ns) > 4.0 * cfg_.initializer_window_s + 5.0)
      imu_buffer_.pop_front();
    Advance(s.t_ns);
    if (mode_ == EstimatorMode::kImu) {
      if (graph_.keyframes.empty()) {
        CreateFirstKeyframe(s.t_ns, nullptr);
      } else if (DtSec(LastKf()->t_ns, s.t_ns) >= cfg_.window.imu_mode_keyframe_interval_s - 1e-9) {
        CreateKeyframe(s.t_ns, nullptr);
      }
    }
  }

  // The sample `end` that closed a bridgeable gap, once the one after it is
  // known (`after`, or null: an invalid sample or a gap came next). If the
  // mode or the keyframe changed meanwhile, the gap is not bridged.
  void FinishBridge(const ImuSample& end, const ImuSample* after) {
    if (Bridging() && last_imu_valid_ && LastKfId() == bridge_kf_id_) {
      BridgeGap(end, after);
    } else {
      SkipToSample(end);
    }
    AcceptImu(end, false);
  }

  // The interval up to sample s is not integrated (a gap that is not
  // bridged, or the sample after an invalid one): the open interval is no
  // longer clean, and integration resumes at s.
  void SkipToSample(const ImuSample& s) {
    interval_clean_ = false;
    const double gap = DtSec(last_imu_.t_ns, s.t_ns);
    if (gap > ImuMaxGap()) {
      AVSLAM_LOG(kWarning) << "IMU gap of " << Fmt(gap, 3) << " s at t = " << Fmt(NsToSec(s.t_ns), 3);
    }
    imu_time_ = s.t_ns;
  }

  // An IMU gap in `imu` mode (health.imu_bridge_max_gap_s) up to `next`,
  // with the gap densities, in steps of the nominal period. It starts where
  // the keyframes during the gap stopped holding the last sample
  // (IntegrateTo, at most ImuMaxGap() past it). Its steps do not count for
  // the stationarity test. The accelerometer and the gyro's roll and pitch
  // rates follow the line between the samples around the gap; the yaw rate
  // (about the vehicle's up axis, Calibration::T_B_V) follows the cubic
  // Hermite curve through them with the slopes of the sample pairs before
  // and after the gap (`after`; the line's slope where a pair is missing).
  // A car's yaw rate is smooth where its accelerations and roll and pitch
  // rates are not: over the 12 gaps of 1.6-1.8 s that KITTI filled in its
  // raw drives of odometry 00-10, the cubic's yaw change is off by 13.5 deg
  // in sum against the line's 42.0; on all three rates it is worse than the
  // line (75 deg of total rotation error against 60), and on the
  // accelerations too (8.3 m/s of forward speed change against 5.7).
  void BridgeGap(const ImuSample& next, const ImuSample* after) {
    const double gap = DtSec(last_imu_.t_ns, next.t_ns);
    AVSLAM_LOG(kWarning) << "IMU gap of " << Fmt(gap, 3) << " s at t = " << Fmt(NsToSec(next.t_ns), 3)
                         << " bridged (imu mode)";
    ++stats_.imu_gaps_bridged;
    const Eigen::Vector3d up = calib_.T_B_V.linear().col(2);
    const double chord = up.dot(next.gyro - last_imu_.gyro) / gap;
    const double m0 =
        prev_imu_valid_ ? up.dot(last_imu_.gyro - prev_imu_.gyro) / DtSec(prev_imu_.t_ns, last_imu_.t_ns) : chord;
    const double m1 = after ? up.dot(after->gyro - next.gyro) / DtSec(next.t_ns, after->t_ns) : chord;
    const TimeNs from = std::max(imu_time_, last_imu_.t_ns);
    const double span = DtSec(from, next.t_ns);
    const double period = imu_period_ > 0.0 ? imu_period_ : span;
    const int steps = std::max(1, static_cast<int>(std::ceil(span / period - 1e-6)));
    const double h = span / steps;
    const double u0 = DtSec(last_imu_.t_ns, from) / gap;
    // Frames of the last keyframe that came during the gap (or after its end,
    // while the bridge waited) were predicted holding the last sample for at
    // most ImuMaxGap(): they are predicted again on the bridge.
    GraphKeyframe* kf = LastKf();
    auto frame = frames_.end();
    while (kf && frame != frames_.begin() && std::prev(frame)->kf_id == kf->id && std::prev(frame)->t_ns > from)
      --frame;
    auto repredict = [&](const ImuPreintegration& pim) {
      const FullState k = kf->State();
      const NavState cur = pim.Predict(k.nav, k.bias, GravityVector(cfg_.noise.gravity));
      frame->T_kf_B = k.nav.T_W_B().inverse() * cur.T_W_B();
      frame->v_W = cur.v_W;
      ++frame;
    };
    for (int i = 0; i < steps; ++i) {
      const double u = u0 + (1.0 - u0) * (i + 0.5) / steps;
      // Hermite minus line: gap * (h10(u) (m0 - chord) + h11(u) (m1 - chord)).
      const double h10 = u * (1.0 - u) * (1.0 - u), h11 = -u * u * (1.0 - u);
      const Eigen::Vector3d gyro = last_imu_.gyro + u * (next.gyro - last_imu_.gyro) +
                                   up * (gap * (h10 * (m0 - chord) + h11 * (m1 - chord)));
      const Eigen::Vector3d accel = last_imu_.accel + u * (next.accel - last_imu_.accel);
      if (!pim_open_) continue;
      const TimeNs step_end = i + 1 == steps ? next.t_ns : from + SecToNs((i + 1) * h);
      for (; frame != frames_.end() && frame->t_ns <= step_end; ) {
        ImuPreintegration to_frame = *pim_open_;
        to_frame.Integrate(gyro, accel, h - DtSec(frame->t_ns, step_end));
        repredict(to_frame);
      }
      pim_open_->IntegrateGap(gyro, accel, h, cfg_.noise.imu_gap_gyro_density, cfg_.noise.imu_gap_accel_density);
    }
    for (; pim_open_ && frame != frames_.end(); ) {
      ImuPreintegration to_frame = *pim_open_;
      to_frame.Integrate(next.gyro, next.accel, DtSec(next.t_ns, HeldUntil(frame->t_ns, next.t_ns)));
      repredict(to_frame);
    }
    imu_time_ = next.t_ns;
    recent_.clear();
  }

  // Whether IMU gaps are bridged now: `imu` mode, the IMU the only sensor.
  bool Bridging() const { return mode_ == EstimatorMode::kImu && cfg_.health.imu_bridge_max_gap_s > 0.0; }

  void StartInterval(const ImuBias& bias) {
    ImuPreintegrationOptions po;
    pim_open_ = std::make_shared<ImuPreintegration>(cfg_.noise.imu, bias, po);
    interval_clean_ = have_imu_;
  }

  // Whether the IMU says the vehicle stands still: the time-weighted spread of
  // the samples integrated over the last noise.stationary_window_s (not only
  // the keyframe interval: at 10 Hz a 0.1 s interval holds one sample) is
  // below the thresholds. The spread of a few samples says nothing: five or
  // more, covering 80 % of the window (an IMU gap is never still).
  bool RecentlyStationary() const {
    double covered = 0.0;
    Eigen::Vector3d gs = Eigen::Vector3d::Zero(), gq = gs, as = gs, aq = gs;
    for (const ImuSegment& seg : recent_) {
      covered += seg.dt;
      gs += seg.gyro * seg.dt;
      gq += seg.gyro.cwiseAbs2() * seg.dt;
      as += seg.accel * seg.dt;
      aq += seg.accel.cwiseAbs2() * seg.dt;
    }
    if (recent_.size() < 5 || covered < 0.8 * cfg_.noise.stationary_window_s) return false;
    const Eigen::Vector3d gm = gs / covered, am = as / covered;
    const Eigen::Vector3d gv = (gq / covered - gm.cwiseAbs2()).cwiseMax(0.0);
    const Eigen::Vector3d av = (aq / covered - am.cwiseAbs2()).cwiseMax(0.0);
    return std::sqrt(gv.maxCoeff()) < cfg_.noise.stationary_gyro_threshold &&
           std::sqrt(av.maxCoeff()) < cfg_.noise.stationary_accel_threshold;
  }

  // A camera trigger with no usable measurement at t (IMU clock).
  void MarkFrameAt(TimeNs t) {
    Advance(t);
    if (mode_ == EstimatorMode::kImu && graph_.keyframes.empty()) {
      CreateFirstKeyframe(t, nullptr);
    } else {
      RecordFrame(t, nullptr);
    }
  }

  // ---- health and modes --------------------------------------------------
  void ReportHealth(const char* sensor, bool healthy, TimeNs t, const std::string& why) {
    HealthEvent ev{t, sensor, healthy, why};
    ++stats_.health_events;
    if (health_events_.size() < kMaxStoredEvents) health_events_.push_back(ev);
    if (healthy) {
      AVSLAM_LOG(kInfo) << "health at t = " << Fmt(NsToSec(t), 3) << " s: " << why;
    } else {
      AVSLAM_LOG(kWarning) << "health at t = " << Fmt(NsToSec(t), 3) << " s: " << why;
    }
    if (health_callback_) health_callback_(ev);
  }

  void Advance(TimeNs t) {
    now_ = std::max(now_, t);
    const HealthConfig& h = cfg_.health;
    if (camera_health_.ok && DtSec(camera_health_.last_good, now_) > h.camera_timeout_s)
      camera_health_.Bad(now_, "camera: no usable frame for " + Fmt(DtSec(camera_health_.last_good, now_)) + " s");
    if (imu_health_.ok && DtSec(imu_health_.last_good, now_) > ImuTimeout()) {
      imu_health_.Bad(now_, "imu: no sample for " + Fmt(DtSec(imu_health_.last_good, now_)) + " s");
      last_imu_valid_ = false;
      interval_clean_ = false;
    }
    if (lidar_health_.ok && DtSec(lidar_health_.last_good, now_) > h.lidar_timeout_s)
      lidar_health_.Bad(now_, "lidar: no depth for " + Fmt(DtSec(lidar_health_.last_good, now_)) + " s");
    camera_health_.CheckRecovered(now_, h.recovery_hold_s);
    imu_health_.CheckRecovered(now_, h.recovery_hold_s);
    lidar_health_.CheckRecovered(now_, h.recovery_hold_s);
    // After an implausible IMU interval, no interval that overlaps the
    // recovery hold becomes an IMU factor.
    if (imu_distrusted_) {
      if (imu_health_.Usable(now_, h.recovery_hold_s)) {
        imu_distrusted_ = false;
      } else {
        interval_clean_ = false;
      }
    }
    UpdateMode();
  }

  void UpdateMode() {
    const double hold = cfg_.health.recovery_hold_s;
    if (first_time_ == 0) first_time_ = now_;
    const bool cam = allow_camera_ && camera_health_.Usable(now_, hold);
    const bool imu = allow_imu_ && imu_health_.Usable(now_, hold);
    EstimatorMode m = EstimatorMode::kNone;
    if (cam && imu && gravity_init_) {
      m = EstimatorMode::kVi;
    } else if (cam) {
      m = EstimatorMode::kRgbd;
    } else if (imu && (gravity_init_ || have_initial_ || cfg_.mode == "imu" || !graph_.keyframes.empty())) {
      m = EstimatorMode::kImu;
    } else if (imu && !allow_camera_) {
      m = EstimatorMode::kImu;
    } else if (imu && cfg_.mode == "auto" && !camera_health_.ever && DtSec(first_time_, now_) > 1.0) {
      m = EstimatorMode::kImu;
    }
    // The camera alone: a frame with min_features_alone features keeps
    // `rgbd` going rather than stopping the only estimate there is (it does
    // not start it: that still takes the recovery hold).
    if (m == EstimatorMode::kNone && mode_ == EstimatorMode::kRgbd && allow_camera_ && camera_alone_good_ > 0 &&
        DtSec(camera_alone_good_, now_) <= cfg_.health.camera_timeout_s)
      m = EstimatorMode::kRgbd;
    if (m == mode_) {
      pending_reason_.clear();
      return;
    }
    std::string reason;
    if (mode_ == EstimatorMode::kNone && switches_.empty()) {
      reason = "start";
    } else {
      auto add = [&](const std::string& r) { reason += (reason.empty() ? "" : "; ") + r; };
      if (!pending_reason_.empty()) {
        add(pending_reason_);
      } else {
        if (UsesCamera(mode_) != UsesCamera(m)) add(camera_health_.reason.empty() ? "camera" : camera_health_.reason);
        if (UsesImu(mode_) != UsesImu(m)) add(imu_health_.reason.empty() ? "imu" : imu_health_.reason);
      }
      if (reason.empty()) add("sensor health changed");
    }
    pending_reason_.clear();
    ModeSwitch sw{now_, mode_, m, reason};
    AVSLAM_LOG(kInfo) << "mode " << EstimatorModeName(mode_) << " -> " << EstimatorModeName(m) << " at t = "
                      << Fmt(NsToSec(now_), 3) << " s: " << reason;
    const EstimatorMode old = mode_;
    mode_ = m;
    switches_.push_back(sw);
    if (mode_callback_) mode_callback_(sw);
    force_keyframe_ = true;
    if (m == EstimatorMode::kNone && !graph_.keyframes.empty()) outage_since_kf_ = true;
    // Camera back into a window that ran without it: velocities stay, the
    // next keyframe re-anchors the visual part.
    if (UsesImu(m) && !UsesImu(old) && !graph_.keyframes.empty()) {
      FillVelocitiesFromPoses();
      relink_bias_prior_ = imu_linked_before_;
    }
  }

  // ---- keyframes ---------------------------------------------------------
  bool IsKeyframe(TimeNs t, const std::map<std::uint64_t, Eigen::Vector2d>& obs) {
    GraphKeyframe* last = LastKf();
    const double dt = DtSec(last->t_ns, t);
    if (dt < cfg_.window.keyframe_min_interval_s) return false;
    if (force_keyframe_ || dt >= cfg_.window.keyframe_max_interval_s || !last->camera) return true;
    double sum = 0.0;
    int common = 0;
    for (const auto& [id, uv] : obs) {
      auto it = last->all_observations.find(id);
      if (it == last->all_observations.end()) continue;
      sum += (uv - it->second).norm();
      ++common;
    }
    if (common < cfg_.window.keyframe_min_tracked) return true;
    return sum / common >= cfg_.window.keyframe_parallax_px;
  }

  FullState LevelledInitialState(TimeNs t) const {
    FullState s;
    s.nav.t_ns = t;
    if (have_initial_) {
      s = initial_;
      s.nav.t_ns = t;
      return s;
    }
    // Roll and pitch from the mean specific force (vehicle assumed at rest or
    // unaccelerated), yaw 0.
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    int n = 0;
    for (auto it = imu_buffer_.rbegin(); it != imu_buffer_.rend() && n < 50; ++it, ++n) f += it->accel;
    if (n > 0 && f.norm() > 0.0) {
      f /= n;
      const double roll = std::atan2(f.y(), f.z());
      const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
      s.nav.R_W_B = RotationFromRpy(roll, pitch, 0.0);
    }
    return s;
  }

  void CreateFirstKeyframe(TimeNs t, const std::map<std::uint64_t, Eigen::Vector2d>* obs) {
    IntegrateTo(t);
    auto kf = std::make_unique<GraphKeyframe>();
    kf->id = next_kf_id_++;
    kf->t_ns = t;
    kf->mode = static_cast<int>(mode_);
    const FullState s0 = LevelledInitialState(t);
    kf->SetState(s0);
    StatePrior prior;
    prior.value = s0;
    const NoiseConfig& nz = cfg_.noise;
    for (int k = 0; k < 3; ++k) {
      prior.sigmas[k] = nz.initial_rotation_sigma_rad;
      prior.sigmas[3 + k] = nz.initial_position_sigma_m;
      prior.sigmas[6 + k] = have_initial_ ? nz.initial_velocity_sigma : 10.0;
      prior.sigmas[9 + k] = nz.initial_gyro_bias_sigma;
      prior.sigmas[12 + k] = nz.initial_accel_bias_sigma;
    }
    kf->prior = prior;
    kf->nonholonomic = UsesImu(mode_);
    kf->nonholonomic_vertical = VerticalRowHolds(s0);
    if (have_imu_) kf->omega_B = last_imu_.gyro - s0.bias.gyro;
    FinishKeyframe(std::move(kf), obs);
  }

  // noise.nonholonomic_vertical_gate: false when the state's vehicle-frame
  // vertical speed exceeds the gate.
  bool VerticalRowHolds(const FullState& s) {
    const double gate = cfg_.noise.nonholonomic_vertical_gate;
    if (!(gate > 0.0)) return true;
    const Eigen::Vector3d v_V = calib_.T_B_V.linear().transpose() * (s.nav.R_W_B.transpose() * s.nav.v_W);
    if (std::abs(v_V.z()) <= gate) return true;
    ++stats_.nonholonomic_vertical_gated;
    return false;
  }

  void CreateKeyframe(TimeNs t, const std::map<std::uint64_t, Eigen::Vector2d>* obs) {
    IntegrateTo(t);
    GraphKeyframe* prev = LastKf();
    auto kf = std::make_unique<GraphKeyframe>();
    kf->id = next_kf_id_++;
    kf->t_ns = t;
    kf->mode = static_cast<int>(mode_);
    const FullState sp = prev->State();
    FullState s = sp;
    s.nav.t_ns = t;
    bool imu_ok = have_imu_ && interval_clean_ && pim_open_ && pim_open_->Result().num_samples > 0 &&
                  pim_open_->Result().dt_sum > 0.5 * DtSec(prev->t_ns, t);
    if (imu_ok) {
      kf->pim = pim_open_;
      s.nav = pim_open_->Predict(sp.nav, sp.bias, GravityVector(cfg_.noise.gravity));
      s.nav.t_ns = t;
    }
    if (have_imu_) kf->omega_B = last_imu_.gyro - sp.bias.gyro;
    // IMU plausibility (divergence monitor), before the interval's factor
    // enters the window: the mean acceleration it implies must be one a
    // vehicle can have, and in vi its prediction must agree with the
    // camera-only pose. An implausible interval is dropped, the IMU is
    // unusable until it has been healthy for health.recovery_hold_s, and the
    // keyframe starts from the last good state (the camera decides in rgbd).
    if (imu_ok && UsesImu(mode_)) {
      const double dt = DtSec(prev->t_ns, t);
      const double accel = dt > 0.0 ? (s.nav.v_W - sp.nav.v_W).norm() / dt : 0.0;
      std::string why;
      if (accel > cfg_.health.max_acceleration) {
        why = "imu: implausible, mean acceleration " + Fmt(accel, 1) +
              " m/s^2 over the keyframe interval > health.max_acceleration";
      } else if (mode_ == EstimatorMode::kVi && obs) {
        why = ImuVisualDisagreement(t, s, *obs);
      }
      if (!why.empty()) {
        imu_ok = false;
        kf->pim.reset();
        s = sp;
        s.nav.t_ns = t;
        Eigen::Isometry3d T_cv;
        if (ConstantTwistPose(t, &T_cv)) {
          s.nav.R_W_B = T_cv.linear();
          s.nav.p_W = T_cv.translation();
        }
        imu_health_.Bad(t, why);
        imu_distrusted_ = true;
        ReportDivergence(t, why + "; IMU interval dropped, re-initialised from the last good state");
        UpdateMode();
        kf->mode = static_cast<int>(mode_);
      }
    }
    if (UsesImu(mode_) && imu_ok) {
      // The first IMU link after the IMU was out of use: the window's biases
      // have had no IMU factor since, and the marginalisation prior holds
      // none of them, so they get a prior at the last estimate with the
      // turn-on sigmas (without it the real 10 Hz OXTS drove the accel bias
      // past health.max_accel_bias after every re-entry on KITTI 00).
      if (relink_bias_prior_ && !kf->prior) {
        StatePrior p;
        p.value = s;
        for (int i = 0; i < 3; ++i) {
          p.sigmas[9 + i] = cfg_.noise.initial_gyro_bias_sigma;
          p.sigmas[12 + i] = cfg_.noise.initial_accel_bias_sigma;
        }
        kf->prior = p;
      }
      relink_bias_prior_ = false;
      imu_linked_before_ = true;
      kf->imu_link = true;
      kf->nonholonomic = true;
      kf->nonholonomic_vertical = VerticalRowHolds(s);
      kf->stationary = RecentlyStationary() && s.nav.v_W.norm() < cfg_.noise.zero_velocity_max_speed;
    } else if (UsesCamera(mode_)) {
      // Constant-velocity guess, refined against the window's landmarks.
      const double dt = DtSec(prev->t_ns, t);
      Eigen::Isometry3d T_cv;
      if (ConstantTwistPose(t, &T_cv)) {
        s.nav.R_W_B = T_cv.linear();
        s.nav.p_W = T_cv.translation();
      }
      if (obs) {
        Eigen::Isometry3d T = s.nav.T_W_B();
        if (MotionOnlyPose(*obs, &T)) {
          s.nav.R_W_B = T.linear();
          s.nav.p_W = T.translation();
        }
      }
      if (dt > 0.0) s.nav.v_W = (s.nav.p_W - sp.nav.p_W) / dt;
    } else {
      // imu mode without a usable interval (gap, fault): the last keyframes'
      // twist rather than standing still.
      Eigen::Isometry3d T_cv;
      if (ConstantTwistPose(t, &T_cv)) {
        s.nav.R_W_B = T_cv.linear();
        s.nav.p_W = T_cv.translation();
      }
    }
    kf->SetState(s);
    // The first keyframe after every sensor was lost, with no IMU link across
    // the outage: only landmarks seen again could tie it to the window, so it
    // is anchored at its predicted (last good) state.
    if (outage_since_kf_ && !imu_ok) AnchorAfterOutage(kf.get(), DtSec(prev->t_ns, t));
    outage_since_kf_ = false;
    FinishKeyframe(std::move(kf), obs);
  }

  // Re-initialisation after an outage of gap_s seconds: a prior on the new
  // keyframe at its constant-twist prediction from the last good keyframes,
  // with sigmas that cover that prediction over the gap (without it the part
  // of the window after the outage floats, and its biases run away).
  void AnchorAfterOutage(GraphKeyframe* kf, double gap_s) {
    StatePrior prior;
    prior.value = kf->State();
    const NoiseConfig& nz = cfg_.noise;
    for (int i = 0; i < 3; ++i) {
      prior.sigmas[i] = 0.02 + 0.01 * gap_s;
      prior.sigmas[3 + i] = 0.5 + 0.5 * gap_s;
      prior.sigmas[6 + i] = 1.0 + gap_s;
      prior.sigmas[9 + i] = nz.initial_gyro_bias_sigma;
      prior.sigmas[12 + i] = nz.initial_accel_bias_sigma;
    }
    kf->prior = prior;
    const std::string why = "no usable data for " + Fmt(gap_s) +
                            " s: re-initialised from the last good state (anchored at its prediction)";
    ReportDivergence(kf->t_ns, why);
  }

  void FinishKeyframe(std::unique_ptr<GraphKeyframe> kf_owned,
                      const std::map<std::uint64_t, Eigen::Vector2d>* obs) {
    const auto t_start = Clock::now();
    GraphKeyframe* kf = kf_owned.get();
    kf->camera = UsesCamera(mode_) && obs != nullptr;
    if (kf->camera) {
      kf->observations = *obs;
      kf->all_observations = *obs;
      for (const auto& [id, d] : pending_depths_)
        if (obs->count(id)) kf->depths[id] = d;
    }
    graph_.keyframes.push_back(std::move(kf_owned));
    ++stats_.keyframes;
    StartInterval(kf->State().bias);
    force_keyframe_ = false;

    // Camera keyframes that follow IMU-only keyframes before gravity is
    // known: the IMU-only part rests on a levelled guess of the attitude
    // (wrong by a/g while the car accelerates), so the visual window starts
    // afresh at this keyframe, as a camera start would, from the predicted
    // state, instead of inheriting the IMU-only keyframes and their factors.
    if (kf->camera && !gravity_init_ && WindowSize() >= 2) {
      const GraphKeyframe* prev = graph_.keyframes[graph_.keyframes.size() - 2].get();
      if (!prev->camera) {
        win_begin_ = graph_.keyframes.size() - 1;
        ResetPriorToOldest(/*loose_velocity=*/true);
      }
    }
    if (kf->camera) AddLandmarkObservations(kf);
    MaybeInitializeGravity();
    Solve();
    if (WindowSize() > static_cast<size_t>(cfg_.window.size)) Marginalize();
    ReleaseHistory();

    FrameRecord f;
    f.t_ns = kf->t_ns;
    f.kf_id = kf->id;
    f.mode = mode_;
    f.is_keyframe = true;
    f.v_W = kf->State().nav.v_W;
    frames_.push_back(f);
    UpdateLatest(kf->State(), kf->t_ns);
    stats_.update_times_s.push_back(Seconds(t_start, Clock::now()));
    if (kf_callback_) kf_callback_(Info(*kf));
  }

  // "" when the IMU-predicted state agrees with the camera-only pose at t
  // (motion-only solve against the window's landmarks, from the constant-
  // twist guess: independent of the IMU) or the camera cannot tell; else why not.
  std::string ImuVisualDisagreement(TimeNs t, const FullState& predicted,
                                    const std::map<std::uint64_t, Eigen::Vector2d>& obs) {
    Eigen::Isometry3d T;
    if (!ConstantTwistPose(t, &T) || !MotionOnlyPose(obs, &T)) return "";
    const double d = (T.translation() - predicted.nav.p_W).norm();
    if (d <= cfg_.health.max_imu_visual_gap_m + 0.1 * (T.translation() - graph_.keyframes.back()->State().nav.p_W).norm())
      return "";
    return "imu: implausible, its prediction is " + Fmt(d) + " m from the camera pose (> health.max_imu_visual_gap_m + 10 % of the motion)";
  }

  void ReportDivergence(TimeNs t, const std::string& why) {
    DivergenceEvent ev{t, why};
    divergences_.push_back(ev);
    AVSLAM_LOG(kWarning) << "divergence at t = " << Fmt(NsToSec(t), 3) << " s: " << why;
    if (divergence_callback_) divergence_callback_(ev);
  }

  // The pose at t extrapolated from the last two window keyframes with their
  // constant twist (body frame); false with fewer than two.
  bool ConstantTwistPose(TimeNs t, Eigen::Isometry3d* T_W_B) const {
    if (graph_.keyframes.size() - win_begin_ < 2) return false;
    const GraphKeyframe* prev = graph_.keyframes.back().get();
    const GraphKeyframe* pp = graph_.keyframes[graph_.keyframes.size() - 2].get();
    const double dt_p = DtSec(pp->t_ns, prev->t_ns);
    if (!(dt_p > 0.0)) return false;
    const Eigen::Isometry3d T_prev = prev->State().nav.T_W_B();
    const Eigen::Isometry3d T_rel = pp->State().nav.T_W_B().inverse() * T_prev;
    const Eigen::Matrix<double, 6, 1> xi = LogSE3(T_rel) * (DtSec(prev->t_ns, t) / dt_p);
    *T_W_B = T_prev * ExpSE3(xi);
    return true;
  }

  void RecordFrame(TimeNs t, const std::map<std::uint64_t, Eigen::Vector2d>* obs) {
    GraphKeyframe* kf = LastKf();
    FrameRecord f;
    f.t_ns = t;
    f.mode = mode_;
    if (!kf) {
      f.kf_id = -1;
      frames_.push_back(f);
      return;
    }
    f.kf_id = kf->id;
    const FullState s = kf->State();
    FullState cur = s;
    cur.nav.t_ns = t;
    Eigen::Isometry3d T_cv;
    // A frame's pose is predicted on a copy of the open interval, carried
    // to the frame time with the last sample held (at most ImuMaxGap() past
    // it): the keyframe's own integration keeps its interpolated samples,
    // and a frame whose interval holds no sample yet (a 10 Hz IMU whose
    // stamps jitter against the camera's) does not keep the keyframe's pose.
    // After an invalid sample nothing is held (as IntegrateTo): the interval's
    // samples so far still predict the frame.
    std::optional<ImuPreintegration> to_frame;
    if (UsesImu(mode_) && have_imu_ && pim_open_) {
      to_frame.emplace(*pim_open_);
      const TimeNs until = HeldUntil(t);
      if (last_imu_valid_ && until > imu_time_)
        to_frame->Integrate(last_imu_.gyro, last_imu_.accel, DtSec(imu_time_, until));
    }
    if (to_frame && to_frame->Result().num_samples > 0) {
      cur.nav = to_frame->Predict(s.nav, s.bias, GravityVector(cfg_.noise.gravity));
    } else if (mode_ == EstimatorMode::kNone && ConstantTwistPose(t, &T_cv)) {
      // No usable sensor (outage or recovery hold): predicted with the last
      // keyframes' twist, not held at the last keyframe.
      cur.nav.R_W_B = T_cv.linear();
      cur.nav.p_W = T_cv.translation();
    } else if (UsesCamera(mode_) && obs) {
      Eigen::Isometry3d T = s.nav.T_W_B();
      // constant velocity guess
      T.translation() += s.nav.v_W * DtSec(kf->t_ns, t);
      if (MotionOnlyPose(*obs, &T)) {
        cur.nav.R_W_B = T.linear();
        cur.nav.p_W = T.translation();
      }
    }
    f.T_kf_B = s.nav.T_W_B().inverse() * cur.nav.T_W_B();
    f.v_W = cur.nav.v_W;
    frames_.push_back(f);
    UpdateLatest(cur, t);
  }

  void UpdateLatest(const FullState& s, TimeNs t) {
    latest_.valid = true;
    latest_.t_ns = t;
    latest_.state = s;
    latest_.state.nav.t_ns = t;
    latest_.mode = mode_;
    latest_.has_covariance = false;
  }

  // Pose of a frame from its observations of initialised window landmarks
  // (landmarks and their hosts fixed). Returns false with too few.
  bool MotionOnlyPose(const std::map<std::uint64_t, Eigen::Vector2d>& obs, Eigen::Isometry3d* T_W_B) {
    GraphKeyframe tmp;
    FullState s;
    s.nav.R_W_B = T_W_B->linear();
    s.nav.p_W = T_W_B->translation();
    tmp.SetState(s);
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddParameterBlock(tmp.pose.data(), 7, const_cast<ceres::Manifold*>(PoseManifoldInstance()));
    int n = 0;
    for (const auto& [fid, uv] : obs) {
      auto it = active_.find(fid);
      if (it == active_.end()) continue;
      GraphLandmark* lm = graph_.landmarks.at(it->second).get();
      if (!lm->initialized) continue;
      GraphKeyframe* host = graph_.Find(lm->host_id);
      if (!host) continue;
      ceres::ResidualBlockId id = problem.AddResidualBlock(
          MakeReprojectionCost(lm->uv_host, uv, calib_, cfg_.noise), new ceres::CauchyLoss(1.0), host->pose.data(),
          tmp.pose.data(), &lm->inv_depth);
      problem.SetParameterBlockConstant(host->pose.data());
      problem.SetParameterBlockConstant(&lm->inv_depth);
      double cost = 0.0;
      if (!problem.EvaluateResidualBlock(id, false, &cost, nullptr, nullptr)) {
        problem.RemoveResidualBlock(id);
        continue;
      }
      ++n;
    }
    if (n < 8) return false;
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = 10;
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary sum;
    SolveCeres(so, &problem, &sum);
    if (!sum.IsSolutionUsable()) return false;
    const FullState r = tmp.State();
    if (!r.nav.p_W.allFinite()) return false;
    *T_W_B = r.nav.T_W_B();
    return true;
  }

  // ---- landmarks ---------------------------------------------------------
  // New landmarks for the features of `kf` that have none. The budget
  // `window.max_landmarks` counts landmarks in the solve (initialised); as
  // many uninitialised ones may wait for triangulation. Features with a Lidar
  // depth come first (they fix the scale in `rgbd` mode), then the rest, each
  // group spread over a grid of image cells (the least covered cell first), so
  // that the budget does not go to one corner of the image.
  std::vector<std::uint64_t> SelectNewLandmarks(const GraphKeyframe& kf, int n_init, int n_uninit) const {
    const int budget_init = cfg_.window.max_landmarks - n_init;
    const int budget_uninit = cfg_.window.max_landmarks - n_uninit;
    if (budget_init <= 0 && budget_uninit <= 0) return {};
    constexpr int kCols = 16, kRows = 6;
    const double cw = std::max(1, calib_.camera.width) / static_cast<double>(kCols);
    const double ch = std::max(1, calib_.camera.height) / static_cast<double>(kRows);
    auto cell = [&](const Eigen::Vector2d& uv) {
      const int c = std::clamp(static_cast<int>(uv.x() / cw), 0, kCols - 1);
      const int r = std::clamp(static_cast<int>(uv.y() / ch), 0, kRows - 1);
      return r * kCols + c;
    };
    std::vector<int> occupancy(kCols * kRows, 0);
    std::vector<std::vector<std::uint64_t>> with_depth(kCols * kRows), without(kCols * kRows);
    for (const auto& [fid, uv] : kf.observations) {
      if (active_.count(fid)) {
        ++occupancy[cell(uv)];
      } else {
        (kf.depths.count(fid) ? with_depth : without)[cell(uv)].push_back(fid);
      }
    }
    std::vector<std::uint64_t> out;
    // Round-robin over the cells, least occupied first.
    auto take = [&](std::vector<std::vector<std::uint64_t>>& groups, int budget) {
      std::vector<size_t> next(groups.size(), 0);
      while (budget > 0) {
        int best = -1;
        for (int c = 0; c < kCols * kRows; ++c)
          if (next[c] < groups[c].size() && (best < 0 || occupancy[c] < occupancy[best])) best = c;
        if (best < 0) return;
        out.push_back(groups[best][next[best]++]);
        ++occupancy[best];
        --budget;
      }
    };
    take(with_depth, budget_init);
    take(without, budget_uninit);
    return out;
  }

  void AddLandmarkObservations(GraphKeyframe* kf) {
    const Eigen::Isometry3d T_B_C = calib_.T_B_C;
    int n_init = 0, n_uninit = 0;
    for (const auto& [fid, key] : active_) (graph_.landmarks.at(key)->initialized ? n_init : n_uninit)++;
    for (std::uint64_t fid : SelectNewLandmarks(*kf, n_init, n_uninit)) {
      const Eigen::Vector2d uv = kf->observations.at(fid);
      auto lm = std::make_unique<GraphLandmark>();
      lm->key = next_landmark_key_++;
      lm->feature_id = fid;
      lm->host_id = kf->id;
      lm->uv_host = uv;
      lm->bearing = BearingOfPixel(calib_.camera, uv);
      auto d = kf->depths.find(fid);
      if (d != kf->depths.end()) {
        lm->inv_depth = 1.0 / d->second.first;
        lm->initialized = true;
      }
      (lm->initialized ? n_init : n_uninit)++;
      active_[fid] = lm->key;
      const std::uint64_t key = lm->key;
      graph_.landmarks[key] = std::move(lm);
    }
    // Drop observations of features with no active landmark (over budget).
    for (auto it = kf->observations.begin(); it != kf->observations.end();) {
      if (!active_.count(it->first)) {
        it = kf->observations.erase(it);
      } else {
        ++it;
      }
    }
    // Triangulate uninitialised landmarks from their host and this keyframe.
    for (const auto& [fid, uv] : kf->observations) {
      GraphLandmark* lm = graph_.landmarks.at(active_.at(fid)).get();
      if (lm->initialized || lm->host_id == kf->id) continue;
      if (n_init >= cfg_.window.max_landmarks) break;
      GraphKeyframe* host = graph_.Find(lm->host_id);
      if (!host) continue;
      const Eigen::Isometry3d T_W_Ch = host->State().nav.T_W_B() * T_B_C;
      const Eigen::Isometry3d T_W_Ct = kf->State().nav.T_W_B() * T_B_C;
      const Eigen::Vector3d b_t = BearingOfPixel(calib_.camera, uv);
      // Midpoint of the two rays: o_h + a d_h ~= o_t + c d_t.
      const Eigen::Vector3d d_h = T_W_Ch.linear() * lm->bearing, d_t = T_W_Ct.linear() * b_t;
      const Eigen::Vector3d o = T_W_Ct.translation() - T_W_Ch.translation();
      Eigen::Matrix2d A;
      A << d_h.dot(d_h), -d_h.dot(d_t), d_h.dot(d_t), -d_t.dot(d_t);
      const Eigen::Vector2d rhs(d_h.dot(o), d_t.dot(o));
      const double angle = std::acos(std::clamp(d_h.normalized().dot(d_t.normalized()), -1.0, 1.0));
      if (std::abs(A.determinant()) < 1e-12 || angle < 0.5 * M_PI / 180.0) continue;
      const Eigen::Vector2d ac = A.colPivHouseholderQr().solve(rhs);
      const double z = ac[0];  // depth along the host bearing's z (bearing z = 1)
      if (z < cfg_.window.min_landmark_depth_m || z > cfg_.window.max_landmark_depth_m) continue;
      lm->inv_depth = 1.0 / z;
      lm->initialized = true;
      ++n_init;
    }
  }

  void RemoveLandmark(std::uint64_t key) {
    auto it = graph_.landmarks.find(key);
    if (it == graph_.landmarks.end()) return;
    const std::uint64_t fid = it->second->feature_id;
    for (size_t i = win_begin_; i < graph_.keyframes.size(); ++i) graph_.keyframes[i]->observations.erase(fid);
    auto a = active_.find(fid);
    if (a != active_.end() && a->second == key) active_.erase(a);
    // Kept (retired and uninitialised) rather than erased: a marginalisation
    // prior or the batch history may still refer to its block.
    it->second->retired = true;
    it->second->initialized = false;
  }

  // ---- gravity initialisation -------------------------------------------
  void MaybeInitializeGravity() {
    if (gravity_init_ || !allow_imu_ || !imu_health_.ok) return;
    if (graph_.keyframes.size() < 3) return;
    // Poses over the last initializer_window_s: window and marginalised
    // keyframes alike (all keep their latest estimates).
    const GraphKeyframe* b = graph_.keyframes.back().get();
    size_t i0 = graph_.keyframes.size() - 1;
    while (i0 > 0 && DtSec(graph_.keyframes[i0 - 1]->t_ns, b->t_ns) <= cfg_.initializer_window_s &&
           graph_.keyframes[i0 - 1]->camera)
      --i0;
    const GraphKeyframe* a = graph_.keyframes[i0].get();
    if (DtSec(a->t_ns, b->t_ns) < 0.95 * cfg_.initializer_window_s) return;
    std::vector<TimedPose> poses;
    for (size_t i = i0; i < graph_.keyframes.size(); ++i) {
      const GraphKeyframe* k = graph_.keyframes[i].get();
      poses.push_back({k->t_ns, k->State().nav.T_W_B()});
    }
    std::vector<ImuSample> imu;
    for (const ImuSample& s : imu_buffer_)
      if (s.t_ns >= a->t_ns - SecToNs(0.1) && s.t_ns <= b->t_ns + SecToNs(0.1)) imu.push_back(s);
    GravitySeed seed;
    std::string why;
    if (!SeedGravity(cfg_, poses, imu, &seed, &why)) {
      AVSLAM_LOG(kInfo) << "gravity initialisation not yet: " << why;
      return;
    }
    init_method_ = seed.method;
    // The bias prior keeps its mean (the oldest window keyframe's bias
    // before the seed): the seed's biases come from the window's own poses
    // and samples, which stay in the window as factors, so a prior at the
    // seed would count them twice, and with a navigation-grade turn-on sigma
    // (oxts: 10 deg/h) it would pin the seed's error (about 5e-4 rad/s from
    // 2 s of visual rotations) for the whole run.
    const ImuBias bias_prior_mean = graph_.keyframes[win_begin_]->State().bias;
    // Rotate every keyframe (window and history) into W; landmarks are host-relative.
    const Eigen::Matrix3d R = seed.R_W_V;
    for (auto& k : graph_.keyframes) {
      FullState s = k->State();
      s.nav.R_W_B = R * s.nav.R_W_B;
      s.nav.p_W = R * s.nav.p_W;
      s.nav.v_W = R * s.nav.v_W;
      if (seed.has_gyro_bias) s.bias.gyro = seed.gyro_bias;
      if (seed.has_accel_bias) s.bias.accel = seed.accel_bias;
      k->SetState(s);
    }
    for (FrameRecord& f : frames_) f.v_W = R * f.v_W;
    for (TrajectoryPoint& p : done_) {
      p.T_W_B.linear() = R * p.T_W_B.linear();
      p.T_W_B.translation() = R * p.T_W_B.translation();
      p.v_W = R * p.v_W;
    }
    FillVelocitiesFromPoses();
    // IMU links inside the window, where the intervals were clean.
    for (size_t i = win_begin_ + 1; i < graph_.keyframes.size(); ++i) {
      GraphKeyframe* k = graph_.keyframes[i].get();
      if (k->pim && k->pim->Result().num_samples > 0) {
        k->imu_link = true;
        k->nonholonomic = true;
      }
    }
    // The old prior was in V: replace it by a prior on the oldest window keyframe.
    // Its roll and pitch get the initialiser's own sigma (at least the
    // initial one): the window's IMU factors observe the tilt, and a prior
    // at the seed with the initial 0.001 rad would keep a baseline's tilt
    // error (zero roll/pitch: the road's grade) against navigation-grade
    // accelerometers.
    ResetPriorToOldest(/*loose_velocity=*/true, &bias_prior_mean, std::max(seed.roll_sigma, seed.pitch_sigma));
    gravity_init_ = true;
    const double kDeg = 180.0 / M_PI;
    const std::string rp = "roll " + Fmt(seed.roll * kDeg) + " +- " + Fmt(seed.roll_sigma * kDeg, 3) + " deg, pitch " +
                           Fmt(seed.pitch * kDeg) + " +- " + Fmt(seed.pitch_sigma * kDeg, 3) + " deg";
    pending_reason_ = "gravity initialised by " + seed.method + " (" + rp + ")";
    AVSLAM_LOG(kInfo) << "gravity initialised by " << seed.method << ": " << rp;
    UpdateMode();
  }

  void FillVelocitiesFromPoses() {
    for (size_t i = std::max<size_t>(win_begin_, 1); i < graph_.keyframes.size(); ++i) {
      GraphKeyframe* k = graph_.keyframes[i].get();
      if (k->imu_link) continue;
      const GraphKeyframe* p = graph_.keyframes[i - 1].get();
      const double dt = DtSec(p->t_ns, k->t_ns);
      if (dt <= 0.0) continue;
      FullState s = k->State();
      s.nav.v_W = (s.nav.p_W - p->State().nav.p_W) / dt;
      k->SetState(s);
    }
  }

  // A prior on the oldest window keyframe at its current state, with the
  // initial sigmas (bias_mean: the biases' prior mean, if not that state's;
  // tilt_sigma: a wider sigma on the rotation's body x and y axes, which are
  // roll and pitch for a near-level vehicle whatever its yaw).
  void ResetPriorToOldest(bool loose_velocity, const ImuBias* bias_mean = nullptr, double tilt_sigma = 0.0) {
    marg_prior_.reset();
    GraphKeyframe* k = graph_.keyframes[win_begin_].get();
    StatePrior prior;
    prior.value = k->State();
    if (bias_mean != nullptr) prior.value.bias = *bias_mean;
    const NoiseConfig& nz = cfg_.noise;
    for (int i = 0; i < 3; ++i) {
      prior.sigmas[i] = nz.initial_rotation_sigma_rad;
      prior.sigmas[3 + i] = nz.initial_position_sigma_m;
      prior.sigmas[6 + i] = loose_velocity ? 1.0 : nz.initial_velocity_sigma;
      prior.sigmas[9 + i] = nz.initial_gyro_bias_sigma;
      prior.sigmas[12 + i] = nz.initial_accel_bias_sigma;
    }
    for (int i = 0; i < 2; ++i) prior.sigmas[i] = std::max(prior.sigmas[i], tilt_sigma);
    for (size_t i = win_begin_ + 1; i < graph_.keyframes.size(); ++i) graph_.keyframes[i]->prior.reset();
    k->prior = prior;
  }

  // ---- solve, gate, divergence, marginalise -----------------------------
  void Solve() {
    const auto t0 = Clock::now();
    // Snapshot for the divergence monitor.
    std::vector<FullState> snapshot;
    for (size_t i = win_begin_; i < graph_.keyframes.size(); ++i) snapshot.push_back(graph_.keyframes[i]->State());
    for (size_t i = win_begin_ + 1; i < graph_.keyframes.size(); ++i) {
      GraphKeyframe* k = graph_.keyframes[i].get();
      if (!k->pim) continue;
      const ImuBias b = graph_.keyframes[i - 1]->State().bias;
      if (k->pim->NeedsReintegration(b)) k->pim->Reintegrate(b);
    }
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BuildOptions bo;
    bo.first = win_begin_;
    bo.marginalization_prior = marg_prior_;
    bo.vehicle_mount = MountBlock();
    const std::vector<std::uint64_t> keys = ActiveKeys();
    bo.landmark_keys = &keys;
    last_build_ = BuildProblem(graph_, cfg_, calib_, bo, &problem);
    // A reprojection that cannot be evaluated at the current values (the
    // point is behind that camera) would stop Ceres before its first step:
    // drop those observations first.
    {
      std::vector<BuildResult::Reproj> kept;
      for (const auto& r : last_build_.reprojections) {
        double cost = 0.0;
        double res[2];
        if (problem.EvaluateResidualBlock(r.id, false, &cost, res, nullptr)) {
          kept.push_back(r);
          continue;
        }
        problem.RemoveResidualBlock(r.id);
        GraphKeyframe* k = graph_.Find(r.keyframe);
        if (k) k->observations.erase(r.feature_id);
        ++stats_.outliers_removed;
      }
      last_build_.reprojection_residuals = static_cast<int>(kept.size());
      last_build_.reprojections = std::move(kept);
    }
    SolveWindow(cfg_.solver, last_build_.landmarks > 0, &problem);
    ++stats_.solves;
    // Chi-square gate.
    std::vector<std::pair<std::uint64_t, long>> drop;
    for (const auto& r : last_build_.reprojections) {
      double cost = 0.0;
      double res[2];
      // A residual that cannot be evaluated (point behind the camera) goes too.
      if (!problem.EvaluateResidualBlock(r.id, false, &cost, res, nullptr) ||
          res[0] * res[0] + res[1] * res[1] > cfg_.loss.chi2_gate)
        drop.emplace_back(r.feature_id, r.keyframe);
    }
    for (const auto& [fid, kid] : drop) {
      GraphKeyframe* k = graph_.Find(kid);
      if (k) k->observations.erase(fid);
      ++stats_.outliers_removed;
    }
    // Depth range (behind the camera included).
    std::vector<std::uint64_t> remove;
    for (const auto& [fid, key] : active_) {
      const GraphLandmark* lm = graph_.landmarks.at(key).get();
      if (lm->retired || !lm->initialized) continue;
      const double rho = lm->inv_depth;
      if (!(rho > 1.0 / cfg_.window.max_landmark_depth_m && rho < 1.0 / cfg_.window.min_landmark_depth_m))
        remove.push_back(key);
    }
    for (std::uint64_t k : remove) {
      RemoveLandmark(k);
      ++stats_.landmarks_removed;
    }
    FillVelocitiesFromPoses();
    CheckDivergence(snapshot);
    stats_.solve_time_s += Seconds(t0, Clock::now());
  }

  void CheckDivergence(const std::vector<FullState>& snapshot) {
    std::string why;
    const HealthConfig& h = cfg_.health;
    for (size_t i = win_begin_; i < graph_.keyframes.size() && why.empty(); ++i) {
      const GraphKeyframe* k = graph_.keyframes[i].get();
      const FullState s = k->State();
      bool finite = true;
      for (double v : k->pose) finite &= std::isfinite(v);
      for (double v : k->vel) finite &= std::isfinite(v);
      for (double v : k->bias) finite &= std::isfinite(v);
      if (!finite) {
        why = "non-finite state";
        break;
      }
      if (s.nav.v_W.norm() > h.max_speed) why = "speed " + Fmt(s.nav.v_W.norm(), 1) + " m/s > health.max_speed";
      if (UsesImu(static_cast<EstimatorMode>(k->mode)) || k->imu_link) {
        if (s.bias.gyro.norm() > h.max_gyro_bias)
          why = "gyro bias " + Fmt(s.bias.gyro.norm(), 3) + " rad/s > health.max_gyro_bias";
        if (s.bias.accel.norm() > h.max_accel_bias)
          why = "accel bias " + Fmt(s.bias.accel.norm(), 3) + " m/s^2 > health.max_accel_bias";
        if (i > win_begin_ && k->imu_link) {
          const double jump = (s.nav.v_W - graph_.keyframes[i - 1]->State().nav.v_W).norm();
          if (jump > h.max_velocity_jump)
            why = "velocity jump " + Fmt(jump, 1) + " m/s > health.max_velocity_jump";
        }
      }
    }
    if (why.empty()) return;
    // Re-initialise from the last good state: restore the snapshot, drop the
    // marginalisation prior and the visual landmarks, anchor the oldest keyframe.
    for (size_t i = 0; i < snapshot.size(); ++i) {
      FullState s = snapshot[i];
      bool ok = s.nav.p_W.allFinite() && s.nav.v_W.allFinite() && s.nav.R_W_B.allFinite();
      if (!ok) s = snapshot.front();
      if (s.nav.v_W.norm() > h.max_speed) s.nav.v_W.setZero();
      // A snapshot taken while the window was drifting may already hold an
      // implausible bias; restoring it would trip the monitor again at the
      // next keyframe. Such a bias restarts from its prior mean (zero).
      if (s.bias.gyro.norm() > h.max_gyro_bias) s.bias.gyro.setZero();
      if (s.bias.accel.norm() > h.max_accel_bias) s.bias.accel.setZero();
      graph_.keyframes[win_begin_ + i]->SetState(s);
    }
    for (std::uint64_t k : ActiveKeys()) RemoveLandmark(k);
    ResetPriorToOldest(true);
    DivergenceEvent ev{graph_.keyframes.back()->t_ns, why};
    divergences_.push_back(ev);
    AVSLAM_LOG(kWarning) << "divergence at t = " << Fmt(NsToSec(ev.t_ns), 3) << " s: " << why
                         << "; re-initialised from the last good state";
    if (divergence_callback_) divergence_callback_(ev);
  }

  void Marginalize() {
    const auto t0 = Clock::now();
    GraphKeyframe* old = graph_.keyframes[win_begin_].get();
    ceres::Problem::Options po;
    po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    BuildOptions bo;
    bo.first = win_begin_;
    bo.marginalization_prior = marg_prior_;
    bo.vehicle_mount = MountBlock();
    // The Schur complement needs only the residuals on the marginalised
    // blocks, so the build takes only the landmarks with a residual on the
    // oldest keyframe (simulated 09 in vi: 2.5 -> 1.9 s of marginalisation).
    const std::vector<std::uint64_t> touching = LandmarksTouching(graph_, *old, ActiveKeys());
    std::vector<std::uint64_t> hosted;
    for (std::uint64_t key : touching)
      if (graph_.landmarks.at(key)->host_id == old->id) hosted.push_back(key);
    bo.landmark_keys = &touching;
    BuildProblem(graph_, cfg_, calib_, bo, &problem);
    std::vector<double*> blocks = {old->pose.data()};
    if (problem.HasParameterBlock(old->vel.data())) blocks.push_back(old->vel.data());
    if (problem.HasParameterBlock(old->bias.data())) blocks.push_back(old->bias.data());
    for (std::uint64_t key : hosted) {
      GraphLandmark* lm = graph_.landmarks.at(key).get();
      if (problem.HasParameterBlock(&lm->inv_depth)) blocks.push_back(&lm->inv_depth);
    }
    MarginalizationOptions mo;
    mo.skip_failed_residuals = true;
    Marginalizer marg(mo);
    marg.AddFromProblem(problem, blocks);
    LinearizedPrior prior;
    std::string err;
    const bool ok = marg.Marginalize(&prior, &err);
    // Retire the landmarks that lose their host; their observations leave the window.
    for (std::uint64_t key : hosted) {
      GraphLandmark* lm = graph_.landmarks.at(key).get();
      lm->retired = true;
      for (size_t i = win_begin_; i < graph_.keyframes.size(); ++i)
        graph_.keyframes[i]->observations.erase(lm->feature_id);
      auto a = active_.find(lm->feature_id);
      if (a != active_.end() && a->second == key) active_.erase(a);
    }
    ++win_begin_;
    // Divergence monitor: a prior whose information is not positive
    // semi-definite (or not finite) comes from a degenerate linearisation;
    // it is dropped and the oldest keyframe re-anchored at its current
    // (checked) state instead.
    const std::string bad_prior = ok && !prior.empty() ? CheckInformationMatrix(prior.information) : "";
    if (!bad_prior.empty()) {
      DivergenceEvent ev{graph_.keyframes.back()->t_ns, "marginalisation prior: " + bad_prior};
      divergences_.push_back(ev);
      AVSLAM_LOG(kWarning) << "divergence at t = " << Fmt(NsToSec(ev.t_ns), 3) << " s: " << ev.reason
                           << "; prior dropped, re-anchored at the last good state";
      if (divergence_callback_) divergence_callback_(ev);
      ResetPriorToOldest(false);
    } else if (ok && !prior.empty()) {
      // Blocks of the prior must all be in the window (never retired landmarks).
      marg_prior_ = std::make_shared<LinearizedPrior>(std::move(prior));
    } else {
      if (!ok) {
        AVSLAM_LOG(kWarning) << "marginalisation failed (" << err << "); anchoring the oldest keyframe";
      }
      ResetPriorToOldest(false);
    }
    ++stats_.marginalizations;
    stats_.marginalization_time_s += Seconds(t0, Clock::now());
  }

  Config cfg_;
  Calibration calib_;
  std::unique_ptr<FeatureTracker> tracker_;
  bool allow_imu_ = true, allow_camera_ = true;
  FactorGraph graph_;
  size_t win_begin_ = 0;
  std::shared_ptr<LinearizedPrior> marg_prior_;
  std::array<double, 3> mount_{{0.0, 0.0, 0.0}};  // [dpitch, dyaw, dx] about calib_.T_B_V
  long next_kf_id_ = 0;
  std::uint64_t next_landmark_key_ = 0;
  std::map<std::uint64_t, std::uint64_t> active_;  // feature id -> landmark key
  BuildResult last_build_;

  const bool instant_samples_ = cfg_.noise.imu_sample_model == "instant";
  bool have_imu_ = false, last_imu_valid_ = false;
  ImuSample last_imu_;
  bool prev_imu_valid_ = false;  ///< prev_imu_ is the sample integrated into last_imu_
  ImuSample prev_imu_;
  std::optional<ImuSample> pending_bridge_;  ///< a gap's end waiting for the sample after it
  long bridge_kf_id_ = -1;                   ///< the last keyframe when it came
  TimeNs imu_time_ = 0;
  std::shared_ptr<ImuPreintegration> pim_open_;
  bool interval_clean_ = false;
  struct ImuSegment {
    TimeNs t_end_ns;
    double dt;
    Eigen::Vector3d gyro, accel;
  };
  std::deque<ImuSegment> recent_;  // integrated over the last stationary_window_s
  std::deque<ImuSample> imu_buffer_;
  std::vector<double> imu_periods_;
  double imu_period_ = 0.0;
  bool relink_bias_prior_ = false;  ///< the next IMU-linked keyframe gets a bias prior
  /// An IMU factor has linked keyframes before (the first link after the
  /// gravity initialisation has its priors from ResetPriorToOldest).
  bool imu_linked_before_ = false;

  SensorHealth camera_health_, imu_health_, lidar_health_;
  static constexpr size_t kMaxStoredEvents = 1000;
  std::vector<HealthEvent> health_events_;
  std::map<std::uint64_t, Eigen::Vector2d> last_frame_obs_;  // frozen-camera check
  TimeNs camera_alone_good_ = 0;  // last frame with health.min_features_alone features (0: none since a fault)
  int frozen_run_ = 0;
  bool have_image_hash_ = false;
  std::uint64_t last_image_hash_ = 0;
  bool lidar_scan_bad_ = false;
  bool imu_distrusted_ = false;
  bool outage_since_kf_ = false;  // mode none since the last keyframe  // an implausible IMU interval was dropped; hold not over yet
  TimeNs now_ = 0, first_time_ = 0;
  EstimatorMode mode_ = EstimatorMode::kNone;
  bool force_keyframe_ = false;
  std::vector<ModeSwitch> switches_;
  std::vector<DivergenceEvent> divergences_;
  bool gravity_init_ = false, have_initial_ = false;
  std::string init_method_;
  std::string pending_reason_;
  FullState initial_;

  TimeNs pending_depth_t_ = -1;
  std::map<std::uint64_t, std::pair<double, double>> pending_depths_;

  std::deque<FrameRecord> frames_;      // output points whose keyframe is held
  std::deque<TrajectoryPoint> done_;    // finalised points (not yet streamed)
  EstimatorState latest_;
  EstimatorStats stats_;
};

Estimator::Estimator(const Config& config, const Calibration& calib)
    : impl_(std::make_unique<EstimatorImpl>(config, calib)) {
  RouteCeresLogging();  // Ceres' glog output into our log sink, never stderr
}
Estimator::~Estimator() = default;
void Estimator::SetInitialState(const FullState& state, bool skip_gravity_init) {
  impl_->SetInitialState(state, skip_gravity_init);
}
void Estimator::AddImu(const ImuSample& sample) { impl_->AddImu(sample); }
void Estimator::AddFeatures(const FeatureFrame& frame) { impl_->AddFeatures(frame); }
void Estimator::AddFeatureDepths(TimeNs t_ns, const std::vector<FeatureDepth>& depths) {
  impl_->AddFeatureDepths(t_ns, depths);
}
bool Estimator::SmoothBatch() { return impl_->SmoothBatch(); }
void Estimator::AddImage(TimeNs t_ns, const std::uint8_t* data, int width, int height, std::ptrdiff_t stride) {
  impl_->AddImage(t_ns, data, width, height, stride);
}
void Estimator::MarkFrameTime(TimeNs t_ns) { impl_->MarkFrameTime(t_ns); }
void Estimator::AddLidarScan(const LidarScan& scan) { impl_->AddLidarScan(scan); }
EstimatorState Estimator::Latest() const { return impl_->Latest(); }
bool Estimator::LatestCovariance(Eigen::Matrix<double, 15, 15>* covariance) const {
  return impl_->LatestCovariance(covariance);
}
EstimatorMode Estimator::mode() const { return impl_->mode(); }
const std::vector<ModeSwitch>& Estimator::ModeSwitches() const { return impl_->switches(); }
const std::vector<DivergenceEvent>& Estimator::DivergenceEvents() const { return impl_->divergences(); }
const std::vector<HealthEvent>& Estimator::HealthEvents() const { return impl_->health_events(); }
std::vector<TrajectoryPoint> Estimator::Trajectory() const { return impl_->Trajectory(); }
std::vector<KeyframeInfo> Estimator::KeyframeHistory() const { return impl_->History(); }
WindowSnapshot Estimator::Window() const { return impl_->Window(); }
const EstimatorStats& Estimator::Stats() const { return impl_->stats(); }
bool Estimator::GravityInitialized() const { return impl_->gravity_init(); }
void Estimator::SetKeyframeCallback(std::function<void(const KeyframeInfo&)> cb) { impl_->kf_callback_ = std::move(cb); }
void Estimator::SetModeCallback(std::function<void(const ModeSwitch&)> cb) { impl_->mode_callback_ = std::move(cb); }
void Estimator::SetDivergenceCallback(std::function<void(const DivergenceEvent&)> cb) {
  impl_->divergence_callback_ = std::move(cb);
}
void Estimator::SetHealthCallback(std::function<void(const HealthEvent&)> cb) {
  impl_->health_callback_ = std::move(cb);
}
void Estimator::SetTrajectoryCallback(std::function<void(const TrajectoryPoint&)> cb) {
  impl_->trajectory_callback_ = std::move(cb);
}

}  // namespace avslam
