#pragma once
/// \file
/// A small visual-inertial window in the estimator's factor graph, for the
/// marginalisation and window-solver tests.

#include "avslam/core/calibration.h"
#include "avslam/estimator/config.h"
#include "avslam/estimator/factor_graph.h"

namespace avslam::test {

struct Window {
  FactorGraph graph;
  Calibration calib;
  Config config;
};

/// 6 keyframes at 5 Hz along the car-like trajectory (IMU links,
/// non-holonomic factors, a state prior on the first), 60 landmarks hosted in
/// the first three keyframes with noisy pixels and Lidar-like depths.
void MakeWindow(Window* w);

}  // namespace avslam::test
