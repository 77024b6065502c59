#include "avslam/estimator/orientation_smoother.h"

#include <algorithm>
#include <ceres/ceres.h>
#include <chrono>
#include <cmath>
#include <memory>

#include "avslam/core/ceres_log.h"
#include "avslam/core/error.h"
#include "avslam/core/lie.h"
#include "avslam/core/manifold.h"
#include "avslam/core/openmp_scope.h"
#include "avslam/factors/orientation_factors.h"

namespace avslam {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

void RequirePositive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw ConfigError(std::string("orientation_smoother.") + name + " = " + std::to_string(v) +
                      "; must be > 0");
  }
}

void CheckSamples(const std::vector<ImuSample>& samples, const char* who) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].gyro.allFinite() || !samples[i].accel.allFinite()) {
      throw InputError(who, static_cast<long>(i + 1), "imu", "non-finite IMU value in sample " + std::to_string(i));
    }
    if (i > 0 && samples[i].t_ns <= samples[i - 1].t_ns) {
      throw InputError(who, static_cast<long>(i + 1), "t_ns",
                       "timestamps do not increase at sample " + std::to_string(i));
    }
  }
}

// Per-sample flags of the steps inside the ranges (validated).
std::vector<char> FaultSteps(const std::vector<SampleRange>& ranges, std::size_t n, const char* who) {
  std::vector<char> f(n, 0);
  for (const SampleRange& r : ranges) {
    if (r.begin > r.end || r.end > n) {
      throw InputError(who, 0, "gyro_faults",
                       "range [" + std::to_string(r.begin) + ", " + std::to_string(r.end) + ") outside " +
                           std::to_string(n) + " samples");
    }
    std::fill(f.begin() + static_cast<long>(r.begin), f.begin() + static_cast<long>(r.end), 1);
  }
  return f;
}

}  // namespace

void OrientationSmootherOptions::Validate() const {
  RequirePositive(gravity, "gravity");
  RequirePositive(gyro_noise_density, "gyro_noise_density");
  RequirePositive(accel_direction_sigma, "accel_direction_sigma");
  if (!(gyro_scale_uncertainty >= 0.0) || !std::isfinite(gyro_scale_uncertainty)) {
    throw ConfigError("orientation_smoother.gyro_scale_uncertainty = " + std::to_string(gyro_scale_uncertainty) +
                      "; must be >= 0");
  }
  if (!(accel_norm_deviation_gain >= 0.0) || !std::isfinite(accel_norm_deviation_gain)) {
    throw ConfigError("orientation_smoother.accel_norm_deviation_gain = " +
                      std::to_string(accel_norm_deviation_gain) + "; must be >= 0");
  }
  RequirePositive(accel_norm_gate, "accel_norm_gate");
  if (!(accel_rate_gain >= 0.0) || !std::isfinite(accel_rate_gain)) {
    throw ConfigError("orientation_smoother.accel_rate_gain = " + std::to_string(accel_rate_gain) + "; must be >= 0");
  }
  RequirePositive(robust_scale, "robust_scale");
  RequirePositive(bias_block_s, "bias_block_s");
  RequirePositive(gyro_bias_random_walk, "gyro_bias_random_walk");
  RequirePositive(gyro_bias_prior_sigma, "gyro_bias_prior_sigma");
  RequirePositive(gyro_scale_prior_sigma, "gyro_scale_prior_sigma");
  RequirePositive(accel_bias_prior_sigma, "accel_bias_prior_sigma");
  RequirePositive(accel_scale_prior_sigma, "accel_scale_prior_sigma");
  RequirePositive(accel_noise_density, "accel_noise_density");
  RequirePositive(bounded_velocity_sigma, "bounded_velocity_sigma");
  RequirePositive(bounded_position_sigma, "bounded_position_sigma");
  RequirePositive(gyro_fault_walk_density, "gyro_fault_walk_density");
  RequirePositive(initial_roll_pitch_sigma, "initial_roll_pitch_sigma");
  RequirePositive(yaw_gauge_sigma, "yaw_gauge_sigma");
  if (max_iterations < 1) {
    throw ConfigError("orientation_smoother.max_iterations = " + std::to_string(max_iterations) + "; must be >= 1");
  }
  if (num_threads < 1) {
    throw ConfigError("orientation_smoother.num_threads = " + std::to_string(num_threads) + "; must be >= 1");
  }
  RequirePositive(function_tolerance, "function_tolerance");
}

std::vector<Eigen::Quaterniond> IntegrateGyro(const std::vector<ImuSample>& samples,
                                              const Eigen::Quaterniond& q0_W_B,
                                              const Eigen::Vector3d& gyro_bias,
                                              const std::vector<SampleRange>& hold) {
  CheckSamples(samples, "IntegrateGyro");
  const std::vector<char> held = FaultSteps(hold, samples.size(), "IntegrateGyro");
  std::vector<Eigen::Quaterniond> q(samples.size());
  if (samples.empty()) return q;
  q[0] = q0_W_B.normalized();
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {
    if (held[k]) {
      q[k + 1] = q[k];
      continue;
    }
    const double tau = DtSec(samples[k].t_ns, samples[k + 1].t_ns);
    q[k + 1] = (q[k] * ExpQuat((samples[k].gyro - gyro_bias) * tau)).normalized();
  }
  return q;
}

Eigen::Quaterniond OrientationFromGravity(const Eigen::Vector3d& accel_B) {
  const double n = accel_B.norm();
  if (!(n > 1e-9) || !std::isfinite(n)) throw NumericalError("OrientationFromGravity: zero or non-finite accel");
  const Eigen::Vector3d u = accel_B / n;
  // R^T e_z = (-sin p, cos p sin r, cos p cos r) for R = Ry(p) Rx(r).
  const double roll = std::atan2(u.y(), u.z());
  const double pitch = std::atan2(-u.x(), std::hypot(u.y(), u.z()));
  return Eigen::Quaterniond(RotationFromRpy(roll, pitch, 0.0));
}

OrientationSmoother::OrientationSmoother(const OrientationSmootherOptions& options) : options_(options) {
  options_.Validate();
  RouteCeresLogging();  // Ceres' glog output into our log sink, never stderr
}

OrientationSmootherResult OrientationSmoother::Solve(const std::vector<ImuSample>& samples,
                                                     const std::vector<Eigen::Quaterniond>& initial,
                                                     const std::vector<SampleRange>& gyro_faults) const {
  const OrientationSmootherOptions& o = options_;
  if (samples.size() < 2) throw InputError("OrientationSmoother", 0, "imu", "fewer than two samples");
  if (initial.size() != samples.size()) {
    throw InputError("OrientationSmoother", 0, "initial",
                     "initial has " + std::to_string(initial.size()) + " orientations for " +
                         std::to_string(samples.size()) + " samples");
  }
  CheckSamples(samples, "OrientationSmoother");
  const std::size_t n = samples.size();
  const std::vector<char> fault = FaultSteps(gyro_faults, n, "OrientationSmoother");

  // Parameter storage: quaternions [x y z w] and bias blocks.
  std::vector<Eigen::Vector4d> q(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (!initial[k].coeffs().allFinite() || initial[k].norm() < 1e-9) {
      throw InputError("OrientationSmoother", static_cast<long>(k + 1), "initial", "invalid quaternion");
    }
    q[k] = initial[k].normalized().coeffs();
  }
  std::vector<Eigen::Vector3d> bias;
  std::vector<std::size_t> bias_of_step;
  std::vector<TimeNs> bias_t;
  const bool gyro_blocks = o.estimate_gyro_bias || o.estimate_gyro_scale;
  if (!o.estimate_gyro_bias && gyro_blocks) {  // one constant zero bias block
    bias_of_step.assign(n - 1, 0);
    bias_t.push_back(samples[0].t_ns);
    bias.assign(1, Eigen::Vector3d::Zero());
  } else if (o.estimate_gyro_bias) {
    const TimeNs block_ns = SecToNs(o.bias_block_s);
    bias_of_step.resize(n - 1);
    TimeNs block_start = samples[0].t_ns;
    bias_t.push_back(block_start);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (samples[k].t_ns - block_start >= block_ns && DtSec(samples[k].t_ns, samples.back().t_ns) > 0.5 * o.bias_block_s) {
        block_start = samples[k].t_ns;
        bias_t.push_back(block_start);
      }
      bias_of_step[k] = bias_t.size() - 1;
    }
    bias.assign(bias_t.size(), Eigen::Vector3d::Zero());
  }

  ceres::Problem::Options popt;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  SO3Manifold so3;
  for (std::size_t k = 0; k < n; ++k) {
    problem.AddParameterBlock(q[k].data(), 4);
    problem.SetManifold(q[k].data(), &so3);
  }
  for (auto& b : bias) problem.AddParameterBlock(b.data(), 3);
  if (gyro_blocks && !o.estimate_gyro_bias) problem.SetParameterBlockConstant(bias[0].data());
  Eigen::Vector3d k_g = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> c_a = Eigen::Matrix<double, 6, 1>::Zero();
  if (o.estimate_gyro_scale) problem.AddParameterBlock(k_g.data(), 3);
  const bool accel_block = o.estimate_accel_bias || o.estimate_accel_scale;
  std::unique_ptr<ceres::Manifold> c_a_subset;
  if (accel_block) {
    problem.AddParameterBlock(c_a.data(), 6);
    std::vector<int> fixed;
    if (!o.estimate_accel_bias) fixed.insert(fixed.end(), {0, 1, 2});
    if (!o.estimate_accel_scale) fixed.insert(fixed.end(), {3, 4, 5});
    if (!fixed.empty()) {
      c_a_subset = std::make_unique<ceres::SubsetManifold>(6, fixed);
      problem.SetManifold(c_a.data(), c_a_subset.get());
    }
  }

  // Motion consistency.
  OrientationSmootherResult result;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double tau = DtSec(samples[k].t_ns, samples[k + 1].t_ns);
    if (fault[k]) {
      problem.AddResidualBlock(GyroMotionFactor::Create(Eigen::Vector3d::Zero(), tau, o.gyro_fault_walk_density),
                               nullptr, q[k].data(), q[k + 1].data());
      ++result.gyro_fault_steps;
      continue;
    }
    const double sigma_s = o.gyro_scale_uncertainty * samples[k].gyro.norm();
    const double density = std::sqrt(o.gyro_noise_density * o.gyro_noise_density + sigma_s * sigma_s * tau);
    if (o.estimate_gyro_scale) {
      problem.AddResidualBlock(
          GyroMotionFactor::CreateWithBiasAndScale(samples[k].gyro, tau, density), nullptr,
          q[k].data(), q[k + 1].data(), bias[bias_of_step[k]].data(), k_g.data());
    } else if (o.estimate_gyro_bias) {
      problem.AddResidualBlock(GyroMotionFactor::CreateWithBias(samples[k].gyro, tau, density),
                               nullptr, q[k].data(), q[k + 1].data(), bias[bias_of_step[k]].data());
    } else {
      problem.AddResidualBlock(GyroMotionFactor::Create(samples[k].gyro, tau, density), nullptr, q[k].data(),
                               q[k + 1].data());
    }
  }
  // Bounded motion: velocity/position states and specific-force integration.
  std::vector<Eigen::Vector3d> v, p;
  if (o.bounded_motion) {
    v.assign(n, Eigen::Vector3d::Zero());
    p.assign(n, Eigen::Vector3d::Zero());
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double tau = DtSec(samples[k].t_ns, samples[k + 1].t_ns);
      problem.AddResidualBlock(SpecificForceFactor::Create(samples[k].accel, tau, o.gravity, o.accel_noise_density),
                               nullptr, q[k].data(), v[k].data(), v[k + 1].data(), p[k].data(), p[k + 1].data());
    }
    for (std::size_t k = 0; k < n; ++k) {
      problem.AddResidualBlock(VectorPriorFactor<3>::Create(Eigen::Vector3d::Zero(),
                                                            Eigen::Vector3d::Constant(o.bounded_velocity_sigma)),
                               nullptr, v[k].data());
      problem.AddResidualBlock(VectorPriorFactor<3>::Create(Eigen::Vector3d::Zero(),
                                                            Eigen::Vector3d::Constant(o.bounded_position_sigma)),
                               nullptr, p[k].data());
    }
  }
  // Gravity alignment.
  for (std::size_t k = 0; k < n && o.gravity_factors; ++k) {
    const Eigen::Vector3d& a = samples[k].accel;
    if (std::abs(a.norm() - o.gravity) > o.accel_norm_gate * o.gravity) {
      ++result.gravity_gated;
      continue;
    }
    const double sigma_norm =
        GravityDirectionSigma(a, o.gravity, o.accel_direction_sigma, o.accel_norm_deviation_gain);
    const double sigma_rate = o.accel_rate_gain * samples[k].gyro.norm();
    const double sigma = std::sqrt(sigma_norm * sigma_norm + sigma_rate * sigma_rate);
    ceres::LossFunction* loss = nullptr;
    if (o.robust_loss == OrientationRobustLoss::kHuber) loss = new ceres::HuberLoss(o.robust_scale);
    if (o.robust_loss == OrientationRobustLoss::kCauchy) loss = new ceres::CauchyLoss(o.robust_scale);
    if (accel_block) {
      problem.AddResidualBlock(GravityAlignmentFactor::CreateWithCalibration(a, sigma), loss, q[k].data(),
                               c_a.data());
    } else {
      problem.AddResidualBlock(GravityAlignmentFactor::Create(a, sigma), loss, q[k].data());
    }
    ++result.gravity_factors;
  }
  // Gauge and initial orientation.
  problem.AddResidualBlock(
      WorldFrameRotationPrior::Create(initial[0],
                                      Eigen::Vector3d(o.initial_roll_pitch_sigma, o.initial_roll_pitch_sigma,
                                                      o.yaw_gauge_sigma)),
      nullptr, q[0].data());
  if (o.estimate_gyro_bias) {
    problem.AddResidualBlock(VectorPriorFactor<3>::Create(Eigen::Vector3d::Zero(),
                                                          Eigen::Vector3d::Constant(o.gyro_bias_prior_sigma)),
                             nullptr, bias[0].data());
    for (std::size_t j = 0; j + 1 < bias.size(); ++j) {
      problem.AddResidualBlock(
          GyroBiasRandomWalkFactor::Create(DtSec(bias_t[j], bias_t[j + 1]), o.gyro_bias_random_walk), nullptr,
          bias[j].data(), bias[j + 1].data());
    }
  }

  if (o.estimate_gyro_scale) {
    problem.AddResidualBlock(VectorPriorFactor<3>::Create(Eigen::Vector3d::Zero(),
                                                          Eigen::Vector3d::Constant(o.gyro_scale_prior_sigma)),
                             nullptr, k_g.data());
  }
  if (accel_block) {
    Eigen::Matrix<double, 6, 1> sigma;
    sigma << Eigen::Vector3d::Constant(o.accel_bias_prior_sigma), Eigen::Vector3d::Constant(o.accel_scale_prior_sigma);
    problem.AddResidualBlock(VectorPriorFactor<6>::Create(Eigen::Matrix<double, 6, 1>::Zero(), sigma), nullptr,
                             c_a.data());
  }

  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  sopt.max_num_iterations = o.max_iterations;
  sopt.num_threads = o.num_threads;
  sopt.function_tolerance = o.function_tolerance;
  sopt.minimizer_progress_to_stdout = false;
  sopt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  SolveCeres(sopt, &problem, &summary);
  result.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (!o.covariance_indices.empty()) {
    ceres::Covariance::Options copt;
    copt.num_threads = o.num_threads;
    ceres::Covariance cov(copt);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (std::size_t k : o.covariance_indices) {
      if (k >= n) throw InputError("OrientationSmoother", 0, "covariance_indices", "index out of range");
      blocks.emplace_back(q[k].data(), q[k].data());
    }
    if (cov.Compute(blocks, &problem)) {
      for (std::size_t k : o.covariance_indices) {
        Eigen::Matrix<double, 3, 3, Eigen::RowMajor> C;
        cov.GetCovarianceBlockInTangentSpace(q[k].data(), q[k].data(), C.data());
        result.covariance.push_back(C);
      }
    }
  }
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.solver_report = summary.BriefReport();
  result.q_W_B.resize(n);
  for (std::size_t k = 0; k < n; ++k) result.q_W_B[k] = Eigen::Quaterniond(q[k]).normalized();
  if (o.estimate_gyro_bias) {
    result.bias_t_ns = bias_t;
    result.gyro_bias = bias;
  }
  result.gyro_scale = k_g;
  result.accel_bias = c_a.head<3>();
  result.accel_scale = c_a.tail<3>();
  if (summary.termination_type == ceres::FAILURE) {
    throw NumericalError("OrientationSmoother: solver failed: " + summary.message);
  }
  return result;
}

RpyErrorStats CompareRpy(const std::vector<TimeNs>& t_est, const std::vector<Eigen::Quaterniond>& q_est,
                         const std::vector<TimeNs>& t_ref, const std::vector<Eigen::Matrix3d>& R_ref,
                         double max_dt_s, std::vector<std::size_t>* matched_ref,
                         std::vector<std::size_t>* matched_est) {
  AVSLAM_CHECK(t_est.size() == q_est.size()) << t_est.size() << " vs " << q_est.size();
  AVSLAM_CHECK(t_ref.size() == R_ref.size()) << t_ref.size() << " vs " << R_ref.size();
  if (matched_ref) matched_ref->clear();
  if (matched_est) matched_est->clear();
  RpyErrorStats s;
  if (t_est.empty() || t_ref.empty()) return s;
  const TimeNs max_dt = SecToNs(max_dt_s);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < t_ref.size(); ++i) {
    if (t_ref[i] < t_est.front() || t_ref[i] > t_est.back()) continue;
    auto it = std::lower_bound(t_est.begin(), t_est.end(), t_ref[i]);
    std::size_t j = static_cast<std::size_t>(it - t_est.begin());
    if (j > 0 && (j == t_est.size() || t_ref[i] - t_est[j - 1] < t_est[j] - t_ref[i])) --j;
    if (std::llabs(t_est[j] - t_ref[i]) > max_dt) continue;
    pairs.emplace_back(i, j);
  }
  if (pairs.empty()) return s;
  const Eigen::Vector3d rpy_ref0 = RpyFromRotation(R_ref[pairs[0].first]);
  const Eigen::Vector3d rpy_est0 = RpyFromRotation(q_est[pairs[0].second].toRotationMatrix());
  const Eigen::Matrix3d R_align = RotationFromRpy(0.0, 0.0, rpy_ref0.z() - rpy_est0.z());
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  double tilt_sq = 0.0;
  Eigen::Vector2d tilt_rp_sq = Eigen::Vector2d::Zero();
  for (const auto& [i, j] : pairs) {
    const Eigen::Vector3d up_est = q_est[j].conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_ref = R_ref[i].transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d c = up_ref.cross(up_est);
    const double tilt = std::atan2(c.norm(), up_est.dot(up_ref));
    tilt_sq += tilt * tilt;
    if (c.norm() > 0.0) {
      const Eigen::Vector3d phi = tilt * c / c.norm();
      tilt_rp_sq += Eigen::Vector2d(phi.x() * phi.x() + phi.z() * phi.z(), phi.y() * phi.y());
    }
    const Eigen::Vector3d e = RpyFromRotation(R_align * q_est[j].toRotationMatrix());
    const Eigen::Vector3d r = RpyFromRotation(R_ref[i]);
    for (int a = 0; a < 3; ++a) {
      const double d = WrapAngle(e[a] - r[a]);
      sum_sq[a] += d * d;
    }
    if (matched_ref) matched_ref->push_back(i);
    if (matched_est) matched_est->push_back(j);
  }
  const Eigen::Vector3d rms = (sum_sq / static_cast<double>(pairs.size())).cwiseSqrt() * kRadToDeg;
  s.roll_rms_deg = rms.x();
  s.pitch_rms_deg = rms.y();
  s.yaw_rms_deg = rms.z();
  s.tilt_rms_deg = std::sqrt(tilt_sq / static_cast<double>(pairs.size())) * kRadToDeg;
  s.tilt_roll_rms_deg = std::sqrt(tilt_rp_sq.x() / static_cast<double>(pairs.size())) * kRadToDeg;
  s.tilt_pitch_rms_deg = std::sqrt(tilt_rp_sq.y() / static_cast<double>(pairs.size())) * kRadToDeg;
  s.count = pairs.size();
  return s;
}

}  // namespace avslam
