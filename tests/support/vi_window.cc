#include "support/vi_window.h"

#include <memory>
#include <random>

#include "avslam/factors/imu_preintegration.h"
#include "support/trajectory_sim.h"

namespace avslam::test {

void MakeWindow(Window* w) {
  test::TrajectorySim traj(test::TrajectorySim::Kind::kImuChain);
  w->calib.T_B_C = test::TrajectorySim::DefaultT_B_C();
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int K = 6;
  const double dt = 0.2;
  const ImuNoise noise;
  auto imu = traj.ImuSamples(0.0, K * dt + 0.01, 100.0, ImuBias(), &noise, &rng);
  for (int i = 0; i < K; ++i) {
    auto kf = std::make_unique<GraphKeyframe>();
    kf->id = i;
    kf->t_ns = SecToNs(i * dt);
    FullState s;
    s.nav = traj.State(i * dt);
    kf->SetState(s);
    kf->camera = true;
    if (i == 0) {
      StatePrior p;
      p.value = s;
      p.sigmas.setConstant(0.05);
      kf->prior = p;
    } else {
      auto pim = std::make_shared<ImuPreintegration>(noise, ImuBias());
      for (const ImuSample& m : imu) {
        const double t = NsToSec(m.t_ns);
        if (t >= (i - 1) * dt - 1e-9 && t < i * dt - 1e-9) pim->Integrate(m.gyro, m.accel, 0.01);
      }
      kf->pim = pim;
      kf->imu_link = true;
      kf->nonholonomic = true;
    }
    w->graph.keyframes.push_back(std::move(kf));
  }
  auto landmarks = traj.MakeLandmarks(400, 0.0, K * dt, &rng);
  std::uint64_t key = 0;
  for (int host = 0; host < 3; ++host) {
    const auto obs_h = traj.Observe(host * dt, w->calib.T_B_C, w->calib.camera, landmarks, 2.0);
    int added = 0;
    for (const auto& o : obs_h) {
      if (added >= 20) break;
      // Skip points already hosted.
      bool taken = false;
      for (auto& [k, lm] : w->graph.landmarks) taken |= lm->feature_id == static_cast<std::uint64_t>(o.landmark_id);
      if (taken) continue;
      auto lm = std::make_unique<GraphLandmark>();
      lm->key = key;
      lm->feature_id = o.landmark_id;
      lm->host_id = host;
      const Eigen::Vector2d uv = o.uv + Eigen::Vector2d(n01(rng), n01(rng));
      lm->uv_host = uv;
      lm->bearing = Eigen::Vector3d((uv.x() - w->calib.camera.cx) / w->calib.camera.fx,
                                    (uv.y() - w->calib.camera.cy) / w->calib.camera.fy, 1.0);
      lm->inv_depth = 1.0 / o.p_C.z();
      lm->initialized = true;
      w->graph.keyframes[host]->observations[o.landmark_id] = uv;
      w->graph.keyframes[host]->depths[o.landmark_id] = {o.p_C.z() + 0.1 * n01(rng), 0.1};
      int seen = 0;
      for (int i = host + 1; i < K; ++i) {
        for (const auto& oi : traj.Observe(i * dt, w->calib.T_B_C, w->calib.camera, landmarks, 2.0)) {
          if (oi.landmark_id != o.landmark_id) continue;
          w->graph.keyframes[i]->observations[o.landmark_id] = oi.uv + Eigen::Vector2d(n01(rng), n01(rng));
          ++seen;
        }
      }
      if (seen == 0) {
        w->graph.keyframes[host]->observations.erase(o.landmark_id);
        continue;
      }
      w->graph.landmarks[key++] = std::move(lm);
      ++added;
    }
  }
  w->config.noise.nonholonomic_vertical_sigma = 10.0;
}


}  // namespace avslam::test
