#pragma once
// Simulated scans for the laser tests: a ray caster against wall segments,
// and a room (walls of a 10 x 6 m rectangle, a pillar and a diagonal panel)
// scanned by a 360-beam 1-degree scanner.
#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "avslam/core/se2.h"

namespace avslam::test {

/// A wall of a simulated scene, from a to b (metres, W).
struct WallSegment2D {
  Eigen::Vector2d a, b;
};

/// Returned beam endpoints in the scanner frame at pose T_W_S (range noise
/// sigma) of a scanner with `beams` 1-degree beams from angle first_rad
/// (scanner frame), against the walls.
inline std::vector<Eigen::Vector2d> SimulateScan(const std::vector<WallSegment2D>& walls, const Eigen::Vector3d& T_W_S,
                                                 std::mt19937* rng, double noise, int beams = 360,
                                                 double first_rad = 0.0) {
  std::normal_distribution<double> n(0, noise);
  std::vector<Eigen::Vector2d> out;
  const Eigen::Vector2d o = T_W_S.head<2>();
  for (int k = 0; k < beams; ++k) {
    const double a = T_W_S[2] + first_rad + k * M_PI / 180.0;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = 1e9;
    for (const WallSegment2D& s : walls) {
      const Eigen::Vector2d e = s.b - s.a;
      Eigen::Matrix2d M;
      M << d, -e;
      if (std::abs(M.determinant()) < 1e-12) continue;
      const Eigen::Vector2d st = M.inverse() * (s.a - o);
      if (st[0] > 0 && st[1] >= 0 && st[1] <= 1) best = std::min(best, st[0]);
    }
    if (best < 1e8) {
      const Eigen::Vector2d p_W = o + (best + n(*rng)) * d;
      out.push_back(Rot2(T_W_S[2]).transpose() * (p_W - o));
    }
  }
  return out;
}

/// Returned beam endpoints in the scanner frame at pose T_W_S (range noise sigma).
inline std::vector<Eigen::Vector2d> SimulateRoomScan(const Eigen::Vector3d& T_W_S, std::mt19937* rng, double noise) {
  static const std::vector<WallSegment2D> walls = {
      {{-5, -3}, {5, -3}},  {{5, -3}, {5, 3}},     {{5, 3}, {-5, 3}},     {{-5, 3}, {-5, -3}},
      {{1, 0}, {1.5, 0}},   {{1.5, 0}, {1.5, 0.8}}, {{1.5, 0.8}, {1, 0.8}}, {{1, 0.8}, {1, 0}},
      {{-3, 1}, {-2, 2}},   {{3, -2.9}, {3.5, -2.2}}};
  return SimulateScan(walls, T_W_S, rng, noise);
}

}  // namespace avslam::test
