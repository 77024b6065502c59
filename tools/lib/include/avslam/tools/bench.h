#pragma once
/// \file
/// The end-to-end benchmark behind `avslam bench` and benchmarks/modes_harness:
/// Table 1 of the AV-SLAM paper reproduced on simulated recordings along the
/// real KITTI trajectories 00-10 (no 03): `oxts` IMU grade, 1 px pixel noise,
/// 2 % outliers, Lidar depths from simulated scans; KITTI devkit t_err per
/// mode (imu, rgbd, vi with each initialiser) and sequence, with the paper's
/// figures in adjacent columns; a 20 s camera dropout in `auto` mode; the
/// real OXTS IMU (semi-real recordings) in `imu` mode; run times. Table 2
/// (roll/pitch initialisation error) comes from the init-bench library.
/// Sequences run in parallel over the cores.

#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "avslam/tools/run_pipeline.h"

namespace avslam {

struct BenchReport;

/// Options of the benchmark.
struct BenchOptions {
  std::vector<std::string> sequences = {"00", "01", "02", "04", "05", "06", "07", "08", "09", "10"};
  /// Runs per sequence (every run the bench knows; `avslam bench --runs`
  /// accepts these): "imu", "rgbd", "vi:agi", "vi:vins", "vi:zero",
  /// "auto_dropout", "imu_real", "imu_real_batch" (imu_real, then the
  /// BatchSmoother over the whole drive), "vi_real".
  std::vector<std::string> runs = {"imu",          "rgbd",     "vi:agi",         "vi:vins", "vi:zero",
                                   "auto_dropout", "imu_real", "imu_real_batch", "vi_real"};
  double duration_s = 0.0;  ///< 0 = whole sequence
  double dropout_s = 20.0;  ///< camera outage in the middle for auto_dropout
  int jobs = 0;             ///< 0 = hardware threads
  DepthSource depth = DepthSource::kLidar;
  bool table2 = true;       ///< roll/pitch initialisation table (init-bench)
  int table2_trials = 5;
  std::string data_dir;     ///< empty = FindDataDir()
  unsigned seed = 1;
  /// The estimator is told the simulated IMU's grade
  /// (RunOptions::imu_noise_from_recording, the default); imu_real declares none.
  bool imu_noise_from_recording = true;
  /// Every run starts from this configuration (avslam bench --config), then
  /// takes its mode and initialiser; the bench's solver.max_time_s = 1 s
  /// still applies (the iteration limit, not the clock, ends each solve).
  Config base_config;
  std::string config_file;  ///< where base_config came from ("" = defaults), for the report
  /// Called when a (sequence, run) finishes: done, total, label.
  std::function<void(int, int, const std::string&)> progress;
  /// Called (serialised) after Table 2 and after each finished run with the
  /// report so far (rows not yet run have an empty sequence), e.g. to keep
  /// the output files current during a long run.
  std::function<void(const BenchReport&)> snapshot;
};

/// The --quick variant: two sequences, 60 s each, imu / rgbd / vi:agi / auto_dropout.
BenchOptions QuickBenchOptions();

/// One (sequence, run).
struct BenchRow {
  std::string sequence, run;
  bool ok = false;
  std::string error;
  double t_err_pct = 0.0, r_err_deg_per_100m = 0.0;
  int segments = 0;  ///< devkit segments pooled (0: path under 100 m, no t_err)
  double ate_rmse_m = 0.0;
  /// Seconds from the recording's first frame to the run's first estimate;
  /// t_err and ATE start there (RunResult::first_estimated_frame).
  double first_estimate_s = 0.0;
  double path_m = 0.0, duration_s = 0.0, wall_s = 0.0;
  /// CPU seconds of this run's thread: the whole run (simulation excluded),
  /// the Lidar depth association inside it (simulated scans + association),
  /// and simulating the recording (only on the run that simulated it; the
  /// others reuse it).
  double cpu_s = 0.0, depth_cpu_s = 0.0, sim_cpu_s = 0.0;
  /// Of depth_cpu_s, the simulation of the Lidar scans (data generation; a
  /// real Lidar delivers them), so cpu_s - scan_sim_cpu_s is the CPU of the
  /// estimator and its front ends.
  double scan_sim_cpu_s = 0.0;
  /// Estimator wall time inside the run: window solves, marginalisation, all
  /// Add* calls (wall_s also holds the depth association).
  double solve_s = 0.0, marginalization_s = 0.0, estimator_s = 0.0;
  double median_update_ms = 0.0;  ///< median keyframe update (solve + marginalisation)
  int switches = 0, divergences = 0;
  std::string switch_summary;
};

/// The whole report.
struct BenchReport {
  BenchOptions options;
  std::vector<BenchRow> rows;
  std::string table2_markdown;  ///< empty when not run
  std::string table2_json;      ///< JSON text of the init-bench summary
  std::string table2_error;
  double wall_s = 0.0;
  double cpu_s = 0.0;  ///< process CPU time (all threads)
};

/// Runs everything (throws ConfigError on bad options). Table 2 (cheap)
/// runs first, then Table 1.
BenchReport RunBench(const BenchOptions& options);
/// Markdown: Table 1 (t_err % per sequence and run, paper columns beside,
/// means), dropout ratio, real-IMU row, run times, Table 2.
std::string BenchMarkdown(const BenchReport& report);
nlohmann::json BenchJson(const BenchReport& report);

}  // namespace avslam
