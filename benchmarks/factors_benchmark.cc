// Factor benchmarks.
//  - W1 (docs: ../shared/docs/benchmark-workloads.md): IMU preintegration of
//    1,000,000 samples at 100 Hz, precomputed in memory, with/without
//    covariance + bias-Jacobian propagation, "no reset" and "reset every 10".
//    Counter time_per_sample (CPU time per sample, SI prefix). [GTSAM 4.2 PreintegratedImuMeasurements: 1054 / 1001 ns]
//  - Evaluate() with Jacobians of every factor: analytic vs AutoDiff where both
//    exist, AutoDiff alone otherwise.
// Run: ./factors_benchmark --benchmark_repetitions=5 (median, min, max are
// reported for the W1 cases, which repeat 5 times by default).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "avslam/core/lie.h"
#include "avslam/core/types.h"
#include "avslam/factors/imu_factor.h"
#include "avslam/factors/imu_factor_autodiff.h"
#include "avslam/factors/imu_preintegration.h"
#include "avslam/factors/lidar_depth_prior_factor.h"
#include "avslam/factors/lidar_target_depth_factor.h"
#include "avslam/factors/nonholonomic_factor.h"
#include "avslam/factors/prior_factors.h"
#include "avslam/factors/reprojection_factor.h"
#include "avslam/factors/zero_motion_factors.h"

namespace {

using avslam::ImuIntegrationMethod;
using Eigen::Vector3d;

constexpr int kW1Samples = 1000000;
constexpr double kDt = 0.01;

struct W1Data {
  std::vector<Vector3d> gyro, accel;
};

// Realistic car-like signals: gravity plus manoeuvres, constant biases and
// white noise with the workload's densities.
const W1Data& W1() {
  static const W1Data data = [] {
    W1Data d;
    d.gyro.resize(kW1Samples);
    d.accel.resize(kW1Samples);
    std::mt19937 rng(2017);
    std::normal_distribution<double> n(0.0, 1.0);
    const double sg = 1.6968e-3, sa = 0.02;
    for (int k = 0; k < kW1Samples; ++k) {
      const double t = (k + 0.5) * kDt;
      d.gyro[k] = Vector3d(0.02 * std::cos(0.9 * t), 0.03 * std::cos(0.57 * t), 0.15 * std::sin(0.157 * t)) +
                  Vector3d(0.002, -0.001, 0.0015) + sg * Vector3d(n(rng), n(rng), n(rng));
      d.accel[k] = Vector3d(0.5 * std::sin(0.3 * t), 1.5 * std::cos(0.157 * t), 9.81 + 0.1 * std::sin(0.25 * t)) +
                   Vector3d(0.05, -0.03, 0.08) + sa * Vector3d(n(rng), n(rng), n(rng));
    }
    return d;
  }();
  return data;
}

avslam::ImuNoise W1Noise() {
  avslam::ImuNoise n;
  n.gyro_noise_density = 1.6968e-4;
  n.accel_noise_density = 2.0e-3;
  n.gyro_random_walk = 1.9393e-5;
  n.accel_random_walk = 3.0e-3;
  return n;
}

// args: method, propagate (0/1), reset_every (0 = never), keep_samples (0/1)
void BM_W1_Preintegration(benchmark::State& state) {
  const W1Data& d = W1();
  avslam::ImuPreintegrationOptions opt;
  opt.method = static_cast<ImuIntegrationMethod>(state.range(0));
  opt.propagate_covariance = opt.propagate_bias_jacobians = state.range(1) != 0;
  const int reset_every = static_cast<int>(state.range(2));
  opt.keep_samples = state.range(3) != 0;
  avslam::ImuPreintegration pim(W1Noise(), avslam::ImuBias(), opt);
  if (opt.keep_samples) pim.Reserve(reset_every > 0 ? reset_every : kW1Samples);
  for (auto _ : state) {
    pim.Reset();
    for (int k = 0; k < kW1Samples; ++k) {
      if (reset_every > 0 && k % reset_every == 0) pim.Reset();
      pim.Integrate(d.gyro[k], d.accel[k], kDt);
    }
    benchmark::DoNotOptimize(pim.Result().dp.data());
    benchmark::ClobberMemory();
  }
  state.counters["time_per_sample"] = benchmark::Counter(
      kW1Samples, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void W1Args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"method", "propagate", "reset_every", "keep_samples"});
  for (int method : {0, 1, 2}) {
    for (int reset : {0, 10}) b->Args({method, 1, reset, 0});
  }
  b->Args({1, 0, 0, 0});
  b->Args({1, 0, 10, 0});
  b->Args({1, 1, 0, 1});
  b->Args({1, 1, 10, 1});
}

BENCHMARK(BM_W1_Preintegration)
    ->Apply(W1Args)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); })
    ->ComputeStatistics("max", [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); });

// ---- Evaluate() with Jacobians ------------------------------------------------

// Holds parameter and Jacobian storage for one cost function.
struct EvalFixture {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<std::vector<double>> params, jac;
  std::vector<double> residuals;
  std::vector<const double*> param_ptrs;
  std::vector<double*> jac_ptrs;
  void Prepare() {
    const auto& sizes = cost->parameter_block_sizes();
    residuals.resize(cost->num_residuals());
    jac.resize(sizes.size());
    for (size_t i = 0; i < sizes.size(); ++i) {
      jac[i].resize(sizes[i] * cost->num_residuals());
      jac_ptrs.push_back(jac[i].data());
      param_ptrs.push_back(params[i].data());
    }
  }
  void Run(benchmark::State& state) {
    Prepare();
    for (auto _ : state) {
      const bool ok = cost->Evaluate(param_ptrs.data(), residuals.data(), jac_ptrs.data());
      benchmark::DoNotOptimize(ok);
      benchmark::ClobberMemory();
    }
  }
};

std::vector<double> PoseVec(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return {q.x(), q.y(), q.z(), q.w(), T.translation().x(), T.translation().y(), T.translation().z()};
}

// One 10-sample (0.1 s, keyframes at 10 Hz) interval, as in W2-W4.
std::unique_ptr<avslam::ImuFactor> BenchImuFactor() {
  avslam::ImuPreintegration p(W1Noise(), avslam::ImuBias());
  for (int k = 0; k < 10; ++k) p.Integrate(W1().gyro[k], W1().accel[k], kDt);
  return std::make_unique<avslam::ImuFactor>(p.Result(), W1Noise());
}

void ImuParams(EvalFixture* fx) {
  const Eigen::Isometry3d Ti = avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3)), Vector3d(1, 2, 3));
  const Eigen::Isometry3d Tj = avslam::MakePose(avslam::ExpSO3(Vector3d(0.012, 0.02, 0.31)), Vector3d(2, 2.1, 3));
  fx->params = {PoseVec(Ti), {10, 0.5, 0.1}, {0.001, 0, 0, 0.01, 0, 0}, PoseVec(Tj), {10, 0.6, 0.1}, {0, 0, 0, 0, 0, 0}};
}

void BM_ImuFactor_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = BenchImuFactor();
  ImuParams(&fx);
  fx.Run(state);
}
void BM_ImuFactor_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::ImuFactorAutoDiff::Create(*BenchImuFactor()));
  ImuParams(&fx);
  fx.Run(state);
}
BENCHMARK(BM_ImuFactor_Analytic);
BENCHMARK(BM_ImuFactor_AutoDiff);

void BM_LidarDepthPrior_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = std::make_unique<avslam::LidarDepthPriorFactor>(12.0, 0.3);
  fx.params = {{1.0 / 12.5}};
  fx.Run(state);
}
void BM_LidarDepthPrior_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::LidarDepthPriorFactor::CreateAutoDiff(12.0, 0.3));
  fx.params = {{1.0 / 12.5}};
  fx.Run(state);
}
BENCHMARK(BM_LidarDepthPrior_Analytic);
BENCHMARK(BM_LidarDepthPrior_AutoDiff);

void BM_ZeroVelocity_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = std::make_unique<avslam::ZeroVelocityFactor>(0.01);
  fx.params = {{0.01, 0.0, -0.01}};
  fx.Run(state);
}
void BM_ZeroVelocity_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::ZeroVelocityFactor::CreateAutoDiff(0.01));
  fx.params = {{0.01, 0.0, -0.01}};
  fx.Run(state);
}
BENCHMARK(BM_ZeroVelocity_Analytic);
BENCHMARK(BM_ZeroVelocity_AutoDiff);

void BM_GyroBiasFromRate_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = std::make_unique<avslam::GyroBiasFromRateFactor>(Vector3d(0.002, -0.001, 0.001), 1e-4);
  fx.params = {{0.002, 0, 0, 0.1, 0, 0}};
  fx.Run(state);
}
void BM_GyroBiasFromRate_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::GyroBiasFromRateFactor::CreateAutoDiff(Vector3d(0.002, -0.001, 0.001), 1e-4));
  fx.params = {{0.002, 0, 0, 0.1, 0, 0}};
  fx.Run(state);
}
BENCHMARK(BM_GyroBiasFromRate_Analytic);
BENCHMARK(BM_GyroBiasFromRate_AutoDiff);

avslam::Calibration BenchCalib() {
  avslam::Calibration c;
  Eigen::Matrix3d R_B_C;
  R_B_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.T_B_C = avslam::MakePose(R_B_C, Vector3d(0.1, 0, 0.05));
  c.stereo_baseline_m = 0.54;
  return c;
}

void ReprojectionParams(EvalFixture* fx) {
  const Eigen::Isometry3d Th = avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3)), Vector3d(1, 2, 0));
  const Eigen::Isometry3d Tt = avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.32)), Vector3d(2, 2.3, 0));
  fx->params = {PoseVec(Th), PoseVec(Tt), {0.05}};
}

void BM_Reprojection_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::ReprojectionFactor::Create({650, 170}, {660, 172}, BenchCalib(), 1.0));
  ReprojectionParams(&fx);
  fx.Run(state);
}
void BM_StereoReprojection_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::StereoReprojectionFactor::Create({650, 170}, {660, 172}, {640, 172}, BenchCalib(), 1.0));
  ReprojectionParams(&fx);
  fx.Run(state);
}
void BM_SameFrameStereo_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::SameFrameStereoFactor::Create({650, 170}, {630, 170}, BenchCalib(), 1.0));
  fx.params = {{0.05}};
  fx.Run(state);
}
void BM_Reprojection_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = std::make_unique<avslam::AnalyticReprojectionFactor>(Eigen::Vector2d(650, 170),
                                                                 Eigen::Vector2d(660, 172), BenchCalib(), 1.0);
  ReprojectionParams(&fx);
  fx.Run(state);
}
void BM_LidarTargetDepth_Analytic(benchmark::State& state) {
  EvalFixture fx;
  fx.cost = std::make_unique<avslam::AnalyticLidarTargetDepthFactor>(Eigen::Vector2d(650, 170), BenchCalib(), 19.0,
                                                                     0.15);
  ReprojectionParams(&fx);
  fx.Run(state);
}
void BM_LidarTargetDepth_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::LidarTargetDepthFactor::Create({650, 170}, BenchCalib(), 19.0, 0.15));
  ReprojectionParams(&fx);
  fx.Run(state);
}
BENCHMARK(BM_Reprojection_Analytic);
BENCHMARK(BM_Reprojection_AutoDiff);
BENCHMARK(BM_StereoReprojection_AutoDiff);
BENCHMARK(BM_SameFrameStereo_AutoDiff);
BENCHMARK(BM_LidarTargetDepth_Analytic);
BENCHMARK(BM_LidarTargetDepth_AutoDiff);

void BM_NonHolonomic_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::NonHolonomicFactor::Create(Eigen::Isometry3d::Identity(), 0.1, 0.1, Vector3d(0, 0, 0.1)));
  fx.params = {PoseVec(avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3)), Vector3d(1, 2, 0))),
               {10, 0.3, 0.1}};
  fx.Run(state);
}
void BM_ZeroRotation_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::ZeroRotationFactor::Create(1e-3));
  fx.params = {PoseVec(avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3)), Vector3d(1, 2, 0))),
               PoseVec(avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3001)), Vector3d(1, 2, 0)))};
  fx.Run(state);
}
void BM_PosePrior_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::PosePriorFactor::FromSigmas(Eigen::Isometry3d::Identity(), 0.01, 0.1).Create());
  fx.params = {PoseVec(avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.03)), Vector3d(0.1, 0.2, 0)))};
  fx.Run(state);
}
void BM_RollPitchPrior_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::RollPitchPriorFactor::FromRollPitch(0.01, -0.02, 0.01).Create());
  fx.params = {PoseVec(avslam::MakePose(avslam::ExpSO3(Vector3d(0.01, 0.02, 0.3)), Vector3d(1, 2, 0)))};
  fx.Run(state);
}
void BM_VelocityPrior_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::VelocityPriorFactor::Create(Vector3d(10, 0, 0), 0.1));
  fx.params = {{10.1, 0.2, 0}};
  fx.Run(state);
}
void BM_BiasPrior_AutoDiff(benchmark::State& state) {
  EvalFixture fx;
  fx.cost.reset(avslam::BiasPriorFactor::Create(avslam::ImuBias(), 0.01, 0.1));
  fx.params = {{0.001, 0, 0, 0.01, 0, 0}};
  fx.Run(state);
}
BENCHMARK(BM_NonHolonomic_AutoDiff);
BENCHMARK(BM_ZeroRotation_AutoDiff);
BENCHMARK(BM_PosePrior_AutoDiff);
BENCHMARK(BM_RollPitchPrior_AutoDiff);
BENCHMARK(BM_VelocityPrior_AutoDiff);
BENCHMARK(BM_BiasPrior_AutoDiff);

}  // namespace

BENCHMARK_MAIN();
