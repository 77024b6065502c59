#include "support/trajectory_sim.h"

#include <cmath>

#include "avslam/core/lie.h"

namespace avslam::test {

using Eigen::Vector3d;

TrajectorySim::TrajectorySim(Kind kind, double gravity) : kind_(kind), gravity_(gravity) {}

void TrajectorySim::Evaluate(double t, Vector3d* p, Vector3d* v, Vector3d* a, Vector3d* rpy,
                             Vector3d* rpy_dot) const {
  switch (kind_) {
    case Kind::kDefault: {
      *p = Vector3d(4.0 * t + 2.0 * std::sin(0.6 * t), 3.0 * std::sin(0.4 * t) + std::sin(1.3 * t),
                    0.5 * std::sin(0.9 * t));
      *v = Vector3d(4.0 + 1.2 * std::cos(0.6 * t), 1.2 * std::cos(0.4 * t) + 1.3 * std::cos(1.3 * t),
                    0.45 * std::cos(0.9 * t));
      *a = Vector3d(-0.72 * std::sin(0.6 * t), -0.48 * std::sin(0.4 * t) - 1.69 * std::sin(1.3 * t),
                    -0.405 * std::sin(0.9 * t));
      *rpy = Vector3d(0.15 * std::sin(0.8 * t), 0.1 * std::sin(0.5 * t + 0.3), 0.4 * t + 0.5 * std::sin(0.35 * t));
      *rpy_dot = Vector3d(0.12 * std::cos(0.8 * t), 0.05 * std::cos(0.5 * t + 0.3), 0.4 + 0.175 * std::cos(0.35 * t));
      break;
    }
    case Kind::kImuChain: {
      const double wy = 2.0 * M_PI / 40.0, wz = 2.0 * M_PI / 50.0, wp = 2.0 * M_PI / 11.0, wr = 2.0 * M_PI / 7.0;
      *p = Vector3d(10.0 * t, 30.0 * std::sin(wy * t), 2.0 * std::sin(wz * t));
      *v = Vector3d(10.0, 30.0 * wy * std::cos(wy * t), 2.0 * wz * std::cos(wz * t));
      *a = Vector3d(0.0, -30.0 * wy * wy * std::sin(wy * t), -2.0 * wz * wz * std::sin(wz * t));
      const double yaw = std::atan2((*v)[1], (*v)[0]);
      const double yaw_dot = ((*v)[0] * (*a)[1] - (*v)[1] * (*a)[0]) / ((*v)[0] * (*v)[0] + (*v)[1] * (*v)[1]);
      *rpy = Vector3d(0.02 * std::sin(wr * t), 0.03 * std::sin(wp * t), yaw);
      *rpy_dot = Vector3d(0.02 * wr * std::cos(wr * t), 0.03 * wp * std::cos(wp * t), yaw_dot);
      break;
    }
    case Kind::kStatic: {
      p->setZero();
      v->setZero();
      a->setZero();
      *rpy = Vector3d(0.05, -0.03, 0.7);
      rpy_dot->setZero();
      break;
    }
  }
}

NavState TrajectorySim::State(double t) const {
  Vector3d p, v, a, rpy, rpy_dot;
  Evaluate(t, &p, &v, &a, &rpy, &rpy_dot);
  NavState s;
  s.t_ns = static_cast<TimeNs>(std::llround(t * 1e9));
  s.R_W_B = RotationFromRpy(rpy[0], rpy[1], rpy[2]);
  s.p_W = p;
  s.v_W = v;
  return s;
}

Vector3d TrajectorySim::OmegaB(double t) const {
  Vector3d p, v, a, e, ed;
  Evaluate(t, &p, &v, &a, &e, &ed);
  const double sr = std::sin(e[0]), cr = std::cos(e[0]), sp = std::sin(e[1]), cp = std::cos(e[1]);
  return Vector3d(ed[0] - ed[2] * sp, ed[1] * cr + ed[2] * sr * cp, -ed[1] * sr + ed[2] * cr * cp);
}

Vector3d TrajectorySim::AccelW(double t) const {
  Vector3d p, v, a, e, ed;
  Evaluate(t, &p, &v, &a, &e, &ed);
  return a;
}

Vector3d TrajectorySim::SpecificForceB(double t) const {
  return State(t).R_W_B.transpose() * (AccelW(t) - g_W());
}

ImuSample TrajectorySim::IdealImu(double t, const ImuBias& bias) const {
  ImuSample s;
  s.t_ns = static_cast<TimeNs>(std::llround(t * 1e9));
  s.gyro = OmegaB(t) + bias.gyro;
  s.accel = SpecificForceB(t) + bias.accel;
  return s;
}

std::vector<ImuSample> TrajectorySim::ImuSamples(double t0, double t1, double rate_hz, const ImuBias& bias,
                                                 const ImuNoise* noise, std::mt19937* rng) const {
  const double dt = 1.0 / rate_hz;
  const int n = static_cast<int>(std::llround((t1 - t0) * rate_hz));
  std::vector<ImuSample> out;
  out.reserve(n);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const double tk = t0 + k * dt;
    ImuSample s = IdealImu(tk + 0.5 * dt, bias);
    s.t_ns = static_cast<TimeNs>(std::llround(tk * 1e9));
    if (rng && noise) {
      const double sg = noise->gyro_noise_density / std::sqrt(dt);
      const double sa = noise->accel_noise_density / std::sqrt(dt);
      for (int i = 0; i < 3; ++i) s.gyro[i] += sg * gauss(*rng);
      for (int i = 0; i < 3; ++i) s.accel[i] += sa * gauss(*rng);
    }
    out.push_back(s);
  }
  return out;
}

Eigen::Isometry3d TrajectorySim::DefaultT_B_C() {
  Eigen::Matrix3d R_B_C;
  R_B_C << 0, 0, 1,  //
      -1, 0, 0,      //
      0, -1, 0;
  return MakePose(R_B_C, Vector3d(0.1, 0.0, 0.05));
}

std::vector<Vector3d> TrajectorySim::MakeLandmarks(int n, double t0, double t1, std::mt19937* rng) const {
  std::uniform_real_distribution<double> ut(t0, t1), ahead(4.0, 40.0), side(2.0, 12.0), height(-2.0, 4.0);
  std::bernoulli_distribution left(0.5);
  std::vector<Vector3d> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const NavState s = State(ut(*rng));
    const Vector3d fwd = s.R_W_B.col(0);
    Vector3d lat = Vector3d::UnitZ().cross(fwd);
    if (lat.norm() < 1e-6) lat = Vector3d::UnitY();
    lat.normalize();
    const double sd = left(*rng) ? side(*rng) : -side(*rng);
    out.push_back(s.p_W + ahead(*rng) * fwd + sd * lat + height(*rng) * Vector3d::UnitZ());
  }
  return out;
}

std::vector<TrajectorySim::Observation> TrajectorySim::Observe(double t, const Eigen::Isometry3d& T_B_C,
                                                               const PinholeCamera& camera,
                                                               const std::vector<Vector3d>& landmarks,
                                                               double min_depth) const {
  const Eigen::Isometry3d T_C_W = (State(t).T_W_B() * T_B_C).inverse();
  std::vector<Observation> out;
  for (int i = 0; i < static_cast<int>(landmarks.size()); ++i) {
    const Vector3d p_C = T_C_W * landmarks[i];
    if (p_C.z() < min_depth) continue;
    Eigen::Vector2d uv;
    if (!camera.Project(p_C, &uv) || !camera.InImage(uv)) continue;
    out.push_back({i, uv, p_C});
  }
  return out;
}

TwoViews MakeTwoViews(const TrajectorySim& sim, const Eigen::Isometry3d& T_B_C, const PinholeCamera& camera,
                      const std::vector<Eigen::Vector3d>& landmarks, double th, double tt) {
  TwoViews v;
  v.host = sim.Observe(th, T_B_C, camera, landmarks, 1.0);
  v.T_Ct_W = (sim.State(tt).T_W_B() * T_B_C).inverse();
  PoseBlock(sim.State(th).T_W_B(), v.pose_host);
  PoseBlock(sim.State(tt).T_W_B(), v.pose_target);
  return v;
}

}  // namespace avslam::test
