// libFuzzer target: EuRoC csv (imu0, state_groundtruth_estimate0) and
// sensor.yaml.
#include <string>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace avslam;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (bool lenient : {false, true}) {
    const ReadOptions o = lenient ? fuzz::Lenient() : ReadOptions{};
    fuzz::ExpectOnlyInputError([&] {
      ReadReport r;
      const auto imu = ParseEurocImu(text, "fuzz", o, &r);
      if (r.records != imu.size()) fuzz::Bug("report.records differs from the samples returned");
      for (size_t i = 0; i < imu.size(); ++i) {
        // Per component: a finite 2e217 rad/s reading is the reader's to pass on
        // (the Estimator's IMU health check rejects it), and its norm overflows.
        for (int k = 0; k < 3; ++k) {
          fuzz::CheckFinite(imu[i].gyro(k), "non-finite IMU sample");
          fuzz::CheckFinite(imu[i].accel(k), "non-finite IMU sample");
        }
        if (i > 0 && imu[i].t_ns <= imu[i - 1].t_ns) fuzz::Bug("IMU timestamps not increasing");
      }
    });
    fuzz::ExpectOnlyInputError([&] {
      ReadReport r;
      for (const auto& s : ParseEurocGroundTruth(text, "fuzz", o, &r)) fuzz::CheckPose(s.nav.T_W_B());
    });
  }
  fuzz::ExpectOnlyInputError([&] {
    const EurocCameraSensor s = ParseEurocCameraSensor(text, "fuzz");
    fuzz::CheckPose(s.T_B_C);
    if (!(s.camera.fx > 0 && s.camera.width > 0)) fuzz::Bug("bad intrinsics accepted");
  });
  return 0;
}
