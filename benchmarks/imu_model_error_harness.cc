// How far the IMU preintegration is from the simulator's truth when the IMU
// has no noise at all: the model error that a declared noise model must cover.
//
// Simulates a drive with the ideal IMU grade (instantaneous samples of the
// spline trajectory, no noise, no bias), preintegrates every keyframe-long
// interval the way the Estimator does (the instant sample model: each
// sub-interval integrates the mean of its two end samples; or the held
// model), evaluates the IMU factor residual at the true states, and whitens
// it with the preintegrated covariance of a given IMU grade. A whitened RMS
// far above 1 means the factor is more confident than its model is accurate.
//
// usage: imu_model_error_harness [--sequence NN | route] [--duration S] [--interval S]
//                                [--imu-rate HZ]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "avslam/factors/imu_factor.h"
#include "avslam/factors/imu_preintegration.h"
#include "avslam/tools/sim/simulator.h"

using namespace avslam;
using namespace avslam::sim;

namespace {

struct BlockStats {
  std::vector<double> theta, p, v, raw_theta, raw_p, raw_v;
};

double Rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double e : x) s += e * e;
  return x.empty() ? 0.0 : std::sqrt(s / static_cast<double>(x.size()));
}

double Quantile(std::vector<double> x, double q) {
  if (x.empty()) return 0.0;
  std::sort(x.begin(), x.end());
  return x[static_cast<size_t>(q * static_cast<double>(x.size() - 1))];
}

// Preintegrates samples [a, b] (b - a sub-intervals) with the given noise;
// instant: the mean of the two end samples of each sub-interval.
ImuFactor Preintegrate(const std::vector<ImuSample>& imu, size_t a, size_t b, const ImuNoise& noise,
                       bool instant, double gravity) {
  ImuPreintegrationOptions po;
  ImuPreintegration pim(noise, ImuBias{}, po);
  for (size_t k = a; k < b; ++k) {
    const double dt = DtSec(imu[k].t_ns, imu[k + 1].t_ns);
    Eigen::Vector3d g = imu[k].gyro, f = imu[k].accel;
    if (instant) {
      g = 0.5 * (imu[k].gyro + imu[k + 1].gyro);
      f = 0.5 * (imu[k].accel + imu[k + 1].accel);
    }
    pim.Integrate(g, f, dt);
  }
  return ImuFactor(pim.Result(), noise, gravity);
}

}  // namespace

int main(int argc, char** argv) {
  SimOptions o;
  o.duration_s = 120.0;
  double interval_s = 0.1;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--sequence") && a + 1 < argc) {
      o.source = SimOptions::Source::kSequence;
      o.sequence = argv[++a];
    } else if (!std::strcmp(argv[a], "--duration") && a + 1 < argc) {
      o.duration_s = std::atof(argv[++a]);
    } else if (!std::strcmp(argv[a], "--interval") && a + 1 < argc) {
      interval_s = std::atof(argv[++a]);
    } else if (!std::strcmp(argv[a], "--imu-rate") && a + 1 < argc) {
      o.imu_rate_hz = std::atof(argv[++a]);
    } else {
      std::fprintf(stderr, "usage: %s [--sequence NN] [--duration S] [--interval S] [--imu-rate HZ]\n", argv[0]);
      return 2;
    }
  }
  o.imu = ImuGrade::kIdeal;
  o.lidar = false;
  SimRecording rec;
  try {
    rec = SimulateRecording(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "imu_model_error_harness: %s\n", e.what());
    return 1;
  }
  const size_t step = std::max<size_t>(1, static_cast<size_t>(std::lround(interval_s * o.imu_rate_hz)));
  std::printf("IMU model error against the simulator's truth: ideal IMU at %.0f Hz, %s, %.0f s, intervals of %zu samples\n",
              o.imu_rate_hz, o.source == SimOptions::Source::kSequence ? ("sequence " + o.sequence).c_str() : "route",
              DtSec(rec.imu.front().t_ns, rec.imu.back().t_ns), step);
  std::printf("raw residual RMS per axis (rad, m, m/s) and whitened RMS per axis under each grade's noise\n");
  std::printf("%-8s %-6s %10s %10s %10s | %8s %8s %8s %8s\n", "model", "grade", "theta", "p", "v", "w_theta", "w_p",
              "w_v", "chi2_p95");
  for (bool instant : {true, false}) {
    for (ImuGrade g : {ImuGrade::kOxts, ImuGrade::kMems}) {
      const ImuNoise noise = GradeSpec(g).noise;
      BlockStats st;
      std::vector<double> chi2;
      for (size_t a = 0; a + step < rec.imu.size(); a += step) {
        const size_t b = a + step;
        const ImuFactor f = Preintegrate(rec.imu, a, b, noise, instant, o.gravity);
        const ImuFactor::Vector15 r = f.RawResidual(rec.states[a], rec.states[b]);
        const ImuFactor::Vector15 w = f.sqrt_information() * r;
        for (int k = 0; k < 3; ++k) {
          st.raw_theta.push_back(r(k));
          st.raw_p.push_back(r(3 + k));
          st.raw_v.push_back(r(6 + k));
          st.theta.push_back(w(k));
          st.p.push_back(w(3 + k));
          st.v.push_back(w(6 + k));
        }
        chi2.push_back(w.head<9>().squaredNorm());
      }
      std::printf("%-8s %-6s %10.2e %10.2e %10.2e | %8.2f %8.2f %8.2f %8.1f\n", instant ? "instant" : "held",
                  ImuGradeName(g), Rms(st.raw_theta), Rms(st.raw_p), Rms(st.raw_v), Rms(st.theta), Rms(st.p),
                  Rms(st.v), Quantile(chi2, 0.95));
    }
  }
  return 0;
}
