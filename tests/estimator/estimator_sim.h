#pragma once
// A small simulated drive for the estimator tests: the car-like imu_chain
// trajectory of tests/support/trajectory_sim.h, noisy IMU at 100 Hz, 10 Hz
// camera frames with 1 px noise and a few outliers, Lidar depths of the
// observed features with 0.1 m noise. Fed to an Estimator in time order.

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "avslam/core/calibration.h"
#include "avslam/core/lie.h"
#include "avslam/estimator/estimator.h"
#include "support/trajectory_sim.h"

namespace avslam::test {

/// The estimator config for this drive in `mode`: the test trajectory climbs
/// while pitching independently, its body-frame vertical velocity reaches
/// ~0.5 m/s, which a car's would not, so the vertical non-holonomic term is
/// effectively off (lateral stays on: the trajectory's lateral body velocity
/// is below 0.02 m/s); no wall-clock cut of the solves (deterministic results
/// on a loaded machine).
inline Config SimDriveConfig(const std::string& mode) {
  Config c;
  c.mode = mode;
  c.noise.nonholonomic_lateral_sigma = 0.1;
  c.noise.nonholonomic_vertical_sigma = 10.0;
  c.solver.max_time_s = 10.0;
  return c;
}

struct SimDriveOptions {
  double duration_s = 20.0;
  double imu_rate_hz = 100.0;
  double camera_rate_hz = 10.0;
  double pixel_sigma = 1.0;
  double outlier_fraction = 0.02;
  double depth_sigma_m = 0.1;
  /// Fraction of the landmarks that get a depth (chosen by landmark id, so a
  /// landmark has a depth in every frame or in none, as a Lidar that covers
  /// some surfaces and not others).
  double depth_fraction = 1.0;
  int num_landmarks = 4000;
  ImuNoise imu_noise;  // defaults of ImuNoise
  ImuBias bias;
  /// Camera frames in [camera_off_s, camera_on_s) carry no features.
  double camera_off_s = -1.0, camera_on_s = -1.0;
  /// Camera frames in [dip_from_s, dip_to_s) carry only their first
  /// dip_features features (a sharp turn, a dark patch).
  double dip_from_s = -1.0, dip_to_s = -1.0;
  int dip_features = 0;
  /// IMU samples in [imu_off_s, imu_on_s) are not delivered.
  double imu_off_s = -1.0, imu_on_s = -1.0;
  unsigned seed = 42;
};

struct SimDrive {
  TrajectorySim traj{TrajectorySim::Kind::kImuChain};
  Calibration calib;
  SimDriveOptions opt;
  std::vector<Eigen::Vector3d> landmarks;
  std::vector<ImuSample> imu;

  explicit SimDrive(const SimDriveOptions& o) : opt(o) {
    calib.T_B_C = TrajectorySim::DefaultT_B_C();
    std::mt19937 rng(o.seed);
    landmarks = traj.MakeLandmarks(o.num_landmarks, 0.0, o.duration_s + 3.0, &rng);
    imu = traj.ImuSamples(0.0, o.duration_s + 0.05, o.imu_rate_hz, o.bias, &opt.imu_noise, &rng);
  }

  FullState TrueState(double t) const {
    FullState s;
    s.nav = traj.State(t);
    s.bias = opt.bias;
    return s;
  }

  /// Feeds everything to `est`; `on_frame(t)` after each frame.
  void Run(Estimator* est, const std::function<void(double)>& on_frame = nullptr) const {
    std::mt19937 rng(opt.seed + 1);
    std::normal_distribution<double> px(0.0, opt.pixel_sigma), dn(0.0, opt.depth_sigma_m);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    size_t k = 0;
    const int n_frames = static_cast<int>(std::floor(opt.duration_s * opt.camera_rate_hz));
    for (int f = 0; f <= n_frames; ++f) {
      const double t = f / opt.camera_rate_hz;
      const TimeNs t_ns = SecToNs(t);
      for (; k < imu.size() && imu[k].t_ns <= t_ns; ++k) {
        const double ti = NsToSec(imu[k].t_ns);
        if (ti >= opt.imu_off_s && ti < opt.imu_on_s) continue;
        est->AddImu(imu[k]);
      }
      FeatureFrame frame;
      frame.t_ns = t_ns;
      std::vector<FeatureDepth> depths;
      if (!(t >= opt.camera_off_s && t < opt.camera_on_s)) {
        for (const auto& o : traj.Observe(t, calib.T_B_C, calib.camera, landmarks, 1.0)) {
          if (o.p_C.z() > 60.0) continue;
          FeatureObservation ob;
          ob.id = static_cast<std::uint64_t>(o.landmark_id);
          ob.u = o.uv.x() + px(rng);
          ob.v = o.uv.y() + px(rng);
          if (uni(rng) < opt.outlier_fraction) {
            ob.u = uni(rng) * calib.camera.width;
            ob.v = uni(rng) * calib.camera.height;
          }
          if (t >= opt.dip_from_s && t < opt.dip_to_s &&
              static_cast<int>(frame.observations.size()) >= opt.dip_features)
            break;
          frame.observations.push_back(ob);
          if (std::hash<std::uint64_t>()(ob.id * 2654435761u) % 1000 >= opt.depth_fraction * 1000) continue;
          FeatureDepth d;
          d.id = ob.id;
          d.depth_m = o.p_C.z() + dn(rng);
          d.sigma_m = opt.depth_sigma_m;
          depths.push_back(d);
        }
      }
      est->AddFeatureDepths(t_ns, depths);
      est->AddFeatures(frame);
      if (on_frame) on_frame(t);
    }
  }

  /// RMS of the position error of the estimated trajectory relative to its
  /// first pose against the truth relative to its first pose (KITTI-like:
  /// no alignment beyond the first frame), over camera frames.
  double RelativePositionRmse(const std::vector<TrajectoryPoint>& est_traj, double* final_error = nullptr) const {
    std::vector<TrajectoryPoint> frames;
    for (const auto& p : est_traj) frames.push_back(p);
    if (frames.empty()) return 1e9;
    const Eigen::Isometry3d E0 = frames.front().T_W_B;
    const Eigen::Isometry3d G0 = traj.State(NsToSec(frames.front().t_ns)).T_W_B();
    double sum = 0.0;
    double last = 0.0;
    for (const auto& p : frames) {
      const Eigen::Vector3d e = (E0.inverse() * p.T_W_B).translation();
      const Eigen::Vector3d g = (G0.inverse() * traj.State(NsToSec(p.t_ns)).T_W_B()).translation();
      last = (e - g).norm();
      sum += last * last;
    }
    if (final_error) *final_error = last;
    return std::sqrt(sum / frames.size());
  }
};

}  // namespace avslam::test
