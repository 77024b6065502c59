// 2-D Lidar SLAM table on the Freiburg benchmark logs: relation errors
// (Kuemmerle et al., Autonomous Robots 2009) of the optimised trajectory, the
// scan-matching-only chain and the raw odometry, with run times.
//
// usage: laser2d_harness [--logs intel,aces,...] [--out DIR]  (DIR: maps and plots)
#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "avslam/core/error.h"
#include "avslam/estimator/laser_slam2d.h"
#include "avslam/tools/carmen_log.h"
#include "avslam/tools/data_dir.h"
#include "avslam/tools/laser2d_output.h"

namespace {
struct LogFile {
  const char* name;
  const char* log;
  const char* relations;
};
const LogFile kLogs[] = {
    {"intel", "intel.clf.bz2", "intel.relations"},
    {"aces", "aces.clf.bz2", "aces.relations"},
    {"fr079", "fr079.clf.bz2", "fr079.relations"},
    {"mit-csail", "mit-csail.clf.bz2", "mit-csail.relations"},
    {"fr-clinic", "fr-clinic_robotlaser.clf.bz2", "fr-clinic.relations"},
};
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> only;
  std::string out_dir;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--logs") && a + 1 < argc) {
      std::stringstream ss(argv[++a]);
      std::string f;
      while (std::getline(ss, f, ',')) only.push_back(f);
    } else if (!std::strcmp(argv[a], "--out") && a + 1 < argc) {
      out_dir = argv[++a];
    }
  }
  const auto dir = avslam::FindDataPath("laser2d/radish");
  if (!dir) {
    std::fprintf(stderr, "laser2d_harness: laser2d/radish not found (set AVSLAM_DATA)\n");
    return 2;
  }
  std::printf("2-D Lidar SLAM, relation errors (Kuemmerle et al. 2009): mean +- std of |trans| (m), |rot| (deg)\n");
  std::printf("%-10s %6s %5s %5s %6s %9s | %-21s %-19s | %-21s %-19s | %-21s %-19s | %7s\n", "log", "scans", "kf",
              "loops", "global", "relations", "slam trans m", "slam rot deg", "scan-match trans m", "scan-match rot deg",
              "odometry trans m", "odometry rot deg", "run_s");
  for (const LogFile& l : kLogs) {
    bool want = only.empty();
    for (const auto& o : only) want |= o == l.name;
    if (!want) continue;
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const avslam::CarmenLog log = avslam::ReadCarmenLog(*dir + "/" + l.log);
      const auto scans = avslam::ScansFromCarmen(log);
      const avslam::LaserSlam2DResult r = avslam::RunLaserSlam2D(scans, avslam::LaserSlam2DOptions());
      const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto rel = avslam::ReadRelations(*dir + "/" + l.relations);
      const auto e = avslam::EvaluateRelations(r.t_s, r.T_W_R, rel);
      const auto es = avslam::EvaluateRelations(r.t_s, r.T_W_R_scan_matching, rel);
      const auto eo = avslam::EvaluateRelations(r.t_s, r.T_W_R_odometry, rel);
      auto cell = [](double m, double s) {
        char b[64];
        std::snprintf(b, sizeof b, "%.4f +- %.4f", m, s);
        return std::string(b);
      };
      std::printf("%-10s %6zu %5zu %5d %6d %9d | %-21s %-19s | %-21s %-19s | %-21s %-19s | %7.1f\n", l.name, scans.size(),
                  r.keyframes.size(), r.loops_accepted, r.global_loops_accepted, e.relations, cell(e.trans_mean, e.trans_std).c_str(),
                  cell(e.rot_mean_deg, e.rot_std_deg).c_str(), cell(es.trans_mean, es.trans_std).c_str(),
                  cell(es.rot_mean_deg, es.rot_std_deg).c_str(), cell(eo.trans_mean, eo.trans_std).c_str(),
                  cell(eo.rot_mean_deg, eo.rot_std_deg).c_str(), run_s);
      std::fflush(stdout);
      if (!out_dir.empty()) {
        avslam::WriteOccupancyPng(out_dir + "/" + l.name + "_map.png", avslam::BuildOccupancyGrid(log, r.T_W_R));
        avslam::WriteTrajectoryPng(out_dir + "/" + l.name + "_trajectory.png", r.T_W_R_odometry, r.T_W_R,
                                   r.keyframes, r.loops);
      }
    } catch (const avslam::Error& ex) {
      std::printf("%-10s failed: %s\n", l.name, ex.what());
    }
  }
  return 0;
}
