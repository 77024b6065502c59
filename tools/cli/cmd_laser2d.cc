// `avslam laser2d`: 2-D Lidar pose-graph SLAM on a CARMEN log.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "avslam/core/error.h"
#include "avslam/estimator/laser_slam2d.h"
#include "avslam/tools/carmen_log.h"
#include "avslam/tools/cli.h"
#include "avslam/tools/ece276a_pr2.h"
#include "avslam/tools/laser2d_output.h"

namespace avslam::cli {
namespace {

const char kHelp[] = R"(usage: avslam laser2d --log FILE.clf[.bz2] [options]
       avslam laser2d --ece276a DIR --set N [--plot FILE.png] [--poses FILE]

2-D Lidar SLAM on a CARMEN log (FLASER or ROBOTLASER1 with odometry): ICP
scan matching against recent keyframes initialised from odometry, loop
closures by proximity verified by ICP fitness (Huber kernel), a global
search for first revisits beyond the proximity radius (ICP under 12 headings,
a degeneracy test against corridors, agreement of 3 matches), pose-graph
optimisation, occupancy map. With --relations, prints the relation errors of
Kuemmerle et al. (2009) for the optimised, scan-matching-only and
odometry-only trajectories.

options:
  --log FILE         CARMEN log (plain or bz2)
  --relations FILE   Freiburg .relations ground truth
  --json FILE        write {"log","relations","trans_err_m_mean","trans_err_m_std",
                     "rot_err_deg_mean","rot_err_deg_std","odometry_only":{...},"run_s"}
                     (odometry_only = the log's raw odometry)
  --map FILE.png     occupancy grid (0.05 m cells)
  --plot FILE.png    odometry vs optimised trajectory with loop edges
  --poses FILE       optimised poses, one per scan: t x y theta
  --max-range M      longest beam used for matching (default 30 m)
  --quiet            no progress line on stderr
  --ece276a DIR      the ECE276A robot (laser2d/ece276a_pr2): wheel-encoder +
  --set N            gyro-yaw odometry of set N (midpoint SE(2) integration);
                     the bundled sets have no laser scans, so no SLAM

examples (D = ../shared/data/laser2d):
  avslam laser2d --log D/radish/intel.clf.bz2 --relations D/radish/intel.relations \
      --json intel.json --map intel_map.png --plot intel_trajectory.png
  avslam laser2d --ece276a D/ece276a_pr2 --set 20 --plot pr2_odometry.png
See docs/laser2d.md.
)";

int RunEce276a(const Args& args) {
  const Ece276aPr2Set s = LoadEce276aPr2(args.Require("ece276a"), static_cast<int>(args.GetInt("set", 20)));
  DiffDriveOptions o;
  o.metres_per_tick = Ece276aPr2Set::MetresPerTick();
  double bias = 0.0;
  const std::vector<Eigen::Vector3d> poses = IntegrateDiffDrive(s.ticks, s.gyro, o, &bias);
  double path = 0.0;
  for (size_t k = 1; k < poses.size(); ++k) path += (poses[k].head<2>() - poses[k - 1].head<2>()).norm();
  std::printf("ece276a    %zu encoder readings, %zu gyro samples, gyro z bias %.5f rad/s\n", s.ticks.size(),
              s.gyro.size(), bias);
  std::printf("odometry   path %.2f m, final pose (%.3f, %.3f, %.2f deg), %.1f s\n", path, poses.back().x(),
              poses.back().y(), poses.back().z() * 180.0 / M_PI, s.ticks.back().t_s - s.ticks.front().t_s);
  if (args.Has("plot")) WriteTrajectoryPng(args.Get("plot"), poses, {}, {}, {});
  if (args.Has("poses")) {
    std::FILE* f = std::fopen(args.Get("poses").c_str(), "w");
    if (!f) throw InputError(args.Get("poses"), 0, "", "cannot open for writing");
    for (size_t k = 0; k < poses.size(); ++k)
      std::fprintf(f, "%.6f %.9g %.9g %.9g\n", s.ticks[k].t_s, poses[k].x(), poses[k].y(), poses[k].z());
    std::fclose(f);
  }
  return kExitOk;
}

nlohmann::json ErrJson(const RelationErrors& e) {
  return {{"relations", e.relations},
          {"trans_err_m_mean", e.trans_mean},
          {"trans_err_m_std", e.trans_std},
          {"rot_err_deg_mean", e.rot_mean_deg},
          {"rot_err_deg_std", e.rot_std_deg}};
}

void PrintErr(const char* name, const RelationErrors& e) {
  std::printf("%-20s relations %5d  trans %.4f +- %.4f m (sq %.5f +- %.5f m^2)  rot %.3f +- %.3f deg (sq %.3f +- %.3f)\n",
              name, e.relations, e.trans_mean, e.trans_std, e.trans_sq_mean, e.trans_sq_std, e.rot_mean_deg,
              e.rot_std_deg, e.rot_sq_mean_deg2, e.rot_sq_std_deg2);
}

int Run(const std::vector<std::string>& argv) {
  Args args("laser2d", argv,
            {{"log", true}, {"relations", true}, {"json", true}, {"map", true}, {"plot", true}, {"poses", true},
             {"max-range", true}, {"ece276a", true}, {"set", true}, {"quiet", false}});
  args.RejectPositional();
  if (args.Has("ece276a")) {
    for (const char* o : {"log", "relations", "json", "map", "max-range"})
      if (args.Has(o)) throw UsageError(std::string("laser2d: --") + o + " does not apply to --ece276a");
    return RunEce276a(args);
  }
  if (args.Has("set")) throw UsageError("laser2d: --set applies to --ece276a only");
  const std::string log_path = args.Require("log");
  const double max_range_m = args.GetDouble("max-range", 30.0);
  if (!(max_range_m > 0.0)) throw UsageError("laser2d: --max-range must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  const CarmenLog log = ReadCarmenLog(log_path);
  if (log.scans.size() < 2) throw InputError(log_path, 0, "", "fewer than 2 laser scans");
  const std::vector<LaserScan2D> scans = ScansFromCarmen(log, max_range_m);
  LaserSlam2DOptions options;
  Progress bar("scans", !args.Has("quiet") && StderrIsTerminal());
  if (bar.enabled()) options.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const LaserSlam2DResult r = RunLaserSlam2D(scans, options);
  bar.Update(static_cast<long>(scans.size()), static_cast<long>(scans.size()));
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("log        %s: %zu scans, %zu keyframes\n", log_path.c_str(), scans.size(), r.keyframes.size());
  std::printf("matching   %d accepted, %d rejected; loops %d accepted of %d tried; %d optimisations\n",
              r.matches_accepted, r.matches_rejected, r.loops_accepted, r.loops_tried, r.optimizations);
  std::printf("global     %d ICP fits, %d refused as degenerate (corridors), %d added as loops after agreeing\n",
              r.global_matches, r.global_degenerate, r.global_loops_accepted);
  std::printf("run        %.2f s\n", run_s);
  // Exactly the keys of issue 11 (squared errors and the scan-matching-only
  // chain are printed on stdout).
  nlohmann::json j = {{"log", log_path}, {"run_s", run_s}};
  if (args.Has("relations")) {
    const std::vector<Relation2D> rel = ReadRelations(args.Get("relations"));
    const RelationErrors e = EvaluateRelations(r.t_s, r.T_W_R, rel);
    const RelationErrors es = EvaluateRelations(r.t_s, r.T_W_R_scan_matching, rel);
    const RelationErrors eo = EvaluateRelations(r.t_s, r.T_W_R_odometry, rel);
    PrintErr("slam", e);
    PrintErr("scan-matching only", es);
    PrintErr("odometry only", eo);
    if (e.missing > 0) std::printf("warning: %d relations had no scan at their timestamps\n", e.missing);
    const nlohmann::json ej = ErrJson(e);
    for (auto it = ej.begin(); it != ej.end(); ++it) j[it.key()] = it.value();
    j["odometry_only"] = ErrJson(eo);
  }
  if (args.Has("map")) WriteOccupancyPng(args.Get("map"), BuildOccupancyGrid(log, r.T_W_R));
  if (args.Has("plot")) WriteTrajectoryPng(args.Get("plot"), r.T_W_R_odometry, r.T_W_R, r.keyframes, r.loops);
  if (args.Has("poses")) {
    std::FILE* f = std::fopen(args.Get("poses").c_str(), "w");
    if (!f) throw InputError(args.Get("poses"), 0, "", "cannot open for writing");
    for (size_t k = 0; k < r.t_s.size(); ++k)
      std::fprintf(f, "%.6f %.9g %.9g %.9g\n", r.t_s[k], r.T_W_R[k].x(), r.T_W_R[k].y(), r.T_W_R[k].z());
    std::fclose(f);
  }
  if (args.Has("json")) {
    std::ofstream out(args.Get("json"));
    if (!out) throw InputError(args.Get("json"), 0, "", "cannot open for writing");
    out << j.dump(2) << "\n";
  }
  return kExitOk;
}

const Registrar kRegistrar({"laser2d", "2-D Lidar pose-graph SLAM on CARMEN logs", kHelp, Run});

}  // namespace
}  // namespace avslam::cli
