#include "avslam/tools/bench.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <ctime>

#include "avslam/core/error.h"
#include "avslam/core/time.h"
#include "avslam/tools/data_dir.h"
#include "avslam/tools/init_bench.h"
#include "avslam/tools/sim/simulator.h"

namespace avslam {

namespace {

// AV-SLAM paper, Table of translational RPE (%) on KITTI: IMU-only, RGBD-SLAM,
// VI baseline init, VI + AGI, VI + VINS-Mono init (../shared/docs/background.md).
struct PaperRow {
  double imu, rgbd, vi_zero, vi_agi, vi_vins;
};
const std::map<std::string, PaperRow>& PaperTable() {
  static const std::map<std::string, PaperRow> t = {
      {"00", {634, 1.62, 2.0, 2.03, 2.13}},   {"01", {115, 31.1, 30.6, 32.1, 30.7}},
      {"02", {268, 1.25, 1.18, 1.19, 1.13}},  {"04", {2.03, 0.9, 1.06, 1.16, 4.44}},
      {"05", {97.1, 1.53, 1.23, 1.31, 2.82}}, {"06", {108, 1.69, 1.24, 1.36, 2.78}},
      {"07", {85.9, 2.01, 1.17, 1.21, 2.34}}, {"08", {206, 1.78, 1.35, 1.3, 2.73}},
      {"09", {146, 1.05, 0.66, 0.65, 2.65}},  {"10", {85.2, 1.04, 0.75, 0.75, 3.19}},
  };
  return t;
}

double PaperFigure(const std::string& seq, const std::string& run) {
  auto it = PaperTable().find(seq);
  if (it == PaperTable().end()) return std::nan("");
  const PaperRow& p = it->second;
  if (run == "imu" || run == "imu_real" || run == "imu_real_batch") return p.imu;
  if (run == "rgbd") return p.rgbd;
  if (run == "vi:zero") return p.vi_zero;
  if (run == "vi:agi" || run == "vi_real") return p.vi_agi;
  if (run == "vi:vins") return p.vi_vins;
  return std::nan("");
}


// Lidar depths of one recording's frames, shared by its runs: the scan of a
// frame is simulated deterministically and the association is a function of
// (frame, scan) (RANSAC reseeded per scan), so every camera run of a sequence
// would otherwise redo the same work (half of each run's CPU, mostly ray
// tracing in sim::World::Trace). A frame is reused only if its observation
// count matches.
struct DepthCache {
  std::vector<int> observations;  // -1 = not cached
  std::vector<std::vector<FeatureDepth>> depths;
};

BenchRow RunOne(RunInput input, const std::string& seq, const std::string& run, DepthCache* cache,
                const BenchOptions& options) {
  BenchRow row;
  row.sequence = seq;
  row.run = run;
  RunOptions ro;
  ro.config = options.base_config;
  ro.imu_noise_from_recording = options.imu_noise_from_recording;
  // Reproducible figures on a shared machine: the iteration limit, not the
  // wall clock, ends each window solve.
  ro.config.solver.max_time_s = 1.0;
  if (run == "imu" || run == "imu_real" || run == "imu_real_batch") {
    ro.config.mode = "imu";
    // imu_real_batch: the sliding-window run, then the BatchSmoother over
    // every keyframe of the drive (what `avslam run --batch` writes).
    ro.batch = run == "imu_real_batch";
  } else if (run == "rgbd") {
    ro.config.mode = "rgbd";
  } else if (run.rfind("vi:", 0) == 0) {
    ro.config.mode = "vi";
    ro.config.initializer = run.substr(3);
  } else if (run == "vi_real") {
    ro.config.mode = "vi";
    ro.config.initializer = "agi";
  } else {
    ro.config.mode = "auto";
  }
  // imu mode uses neither features nor depths: skip the Lidar depth
  // association (the estimate is unchanged: 04, 15 s: t_err 2.86 % either way).
  if (ro.config.mode == "imu") input.depths = nullptr;
  // Time the Lidar depth association separately (it runs inside the run).
  double depth_cpu_s = 0.0;
  if (input.depths) {
    if (cache && cache->observations.size() != input.frames.size()) {
      cache->observations.assign(input.frames.size(), -1);
      cache->depths.assign(input.frames.size(), {});
    }
    input.depths = [inner = input.depths, &depth_cpu_s, cache, &frames = input.frames](size_t i) {
      const int n = static_cast<int>(frames[i].observations.size());
      if (cache && cache->observations[i] == n) return cache->depths[i];
      const double c0 = ThreadCpuSeconds();
      std::vector<FeatureDepth> d = inner(i);
      depth_cpu_s += ThreadCpuSeconds() - c0;
      if (cache) {
        cache->observations[i] = n;
        cache->depths[i] = d;
      }
      return d;
    };
  }
  const double scan_sim0 = input.scan_simulation_cpu_s ? *input.scan_simulation_cpu_s : 0.0;
  const double cpu0 = ThreadCpuSeconds();
  try {
    const RunResult r = RunOnInput(input, ro);
    row.cpu_s = ThreadCpuSeconds() - cpu0;
    row.depth_cpu_s = depth_cpu_s;
    if (input.scan_simulation_cpu_s) row.scan_sim_cpu_s = *input.scan_simulation_cpu_s - scan_sim0;
    row.solve_s = r.stats.solve_time_s;
    row.marginalization_s = r.stats.marginalization_time_s;
    row.ok = r.has_gt;
    row.t_err_pct = r.kitti.t_err_pct;
    row.r_err_deg_per_100m = r.kitti.r_err_deg_per_100m;
    row.segments = static_cast<int>(r.kitti.count);
    row.ate_rmse_m = r.ate.translation_m.rmse;
    row.first_estimate_s = r.first_estimate_s >= 0.0 ? r.first_estimate_s : r.data_duration_s;
    row.path_m = r.path_length_m;
    row.duration_s = r.data_duration_s;
    row.wall_s = r.wall_time_s;
    row.estimator_s = r.stats.total_time_s;
    if (!r.stats.update_times_s.empty()) {
      std::vector<double> u = r.stats.update_times_s;
      std::nth_element(u.begin(), u.begin() + u.size() / 2, u.end());
      row.median_update_ms = 1e3 * u[u.size() / 2];
    }
    row.switches = static_cast<int>(r.switches.size());
    row.divergences = static_cast<int>(r.divergences.size());
    std::ostringstream s;
    for (const ModeSwitch& m : r.switches) {
      if (m.from == EstimatorMode::kNone) continue;
      s << (s.tellp() > 0 ? "; " : "") << std::fixed << std::setprecision(1) << DtSec(r.t_ns.front(), m.t_ns)
        << " s " << EstimatorModeName(m.from) << "->" << EstimatorModeName(m.to);
    }
    row.switch_summary = s.str();
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

}  // namespace

BenchOptions QuickBenchOptions() {
  BenchOptions o;
  o.sequences = {"04", "07"};
  o.runs = {"imu", "rgbd", "vi:agi", "auto_dropout"};
  o.duration_s = 60.0;
  o.dropout_s = 10.0;
  o.table2 = false;
  return o;
}

BenchReport RunBench(const BenchOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ProcessCpuSeconds();
  BenchReport report;
  report.options = options;
  for (const std::string& s : options.sequences)
    if (PaperTable().count(s) == 0) throw ConfigError("bench: sequence '" + s + "' is not one of 00-02, 04-10");
  if (options.sequences.empty()) throw ConfigError("bench: no sequences");
  if (options.runs.empty()) throw ConfigError("bench: no runs");
  if (!(options.duration_s >= 0.0)) throw ConfigError("bench: duration_s must be >= 0 (0 = whole sequence)");
  if (!(options.dropout_s > 0.0)) throw ConfigError("bench: dropout_s must be > 0");
  if (options.jobs < 0) throw ConfigError("bench: jobs must be >= 0 (0 = one per core)");
  auto stamp = [&]() {
    report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report.cpu_s = ProcessCpuSeconds() - cpu0;
  };
  // The empty report first (lets the caller check its output paths early;
  // exceptions propagate from here, not from the worker threads below).
  if (options.snapshot) options.snapshot(report);
  // Table 2 first: it takes seconds, and a cut-short Table 1 still has it.
  if (options.table2) {
    try {
      const auto dir = options.data_dir.empty() ? FindDataDir() : std::optional<std::string>(options.data_dir);
      if (!dir) throw InputError("kitti_raw", 0, "", "data directory not found (set AVSLAM_DATA)");
      std::vector<InitBenchSequence> seqs;
      for (const std::string& s : options.sequences) seqs.push_back(LoadInitBenchKittiSequence(*dir, s));
      InitBenchOptions io;
      io.methods = {"agi", "vins", "zero"};
      io.trials = options.table2_trials;
      io.keep_curves = false;
      const InitBenchReport ir = RunInitBench(seqs, io);
      report.table2_markdown = InitBenchMarkdown(ir);
      report.table2_json = InitBenchJson(ir).dump();
    } catch (const std::exception& e) {
      report.table2_error = e.what();
    }
    if (options.snapshot) {
      stamp();
      options.snapshot(report);
    }
  }
  struct Job {
    std::string seq, run;
  };
  std::vector<Job> jobs;
  for (const std::string& s : options.sequences)
    for (const std::string& r : options.runs) jobs.push_back({s, r});
  const int total = static_cast<int>(jobs.size());
  report.rows.resize(jobs.size());
  std::atomic<size_t> next_seq{0};
  std::atomic<int> done{0};
  std::mutex mu;
  const int n_threads = std::max(1, options.jobs > 0 ? options.jobs
                                                      : static_cast<int>(std::thread::hardware_concurrency()));
  // One worker per sequence at a time: simulate once, run every mode.
  auto worker = [&]() {
    for (;;) {
      const size_t si = next_seq.fetch_add(1);
      if (si >= options.sequences.size()) return;
      const std::string seq = options.sequences[si];
      std::unique_ptr<sim::SimRecording> sim_oxts, sim_real;
      DepthCache depth_cache;  // of sim_oxts (vi_real, the one camera run on sim_real, computes its own)
      std::string sim_error;
      for (size_t j = 0; j < jobs.size(); ++j) {
        if (jobs[j].seq != seq) continue;
        const std::string& run = jobs[j].run;
        BenchRow row;
        try {
          const bool real = run == "imu_real" || run == "imu_real_batch" || run == "vi_real";
          auto& rec = real ? sim_real : sim_oxts;
          double sim_cpu_s = 0.0;
          if (!rec) {
            const double c0 = ThreadCpuSeconds();
            sim::SimOptions so;
            so.source = sim::SimOptions::Source::kSequence;
            so.sequence = seq;
            so.imu = real ? sim::ImuGrade::kReal : sim::ImuGrade::kOxts;
            so.pixel_noise_px = 1.0;
            so.outlier_fraction = 0.02;
            so.duration_s = options.duration_s;
            so.seed = options.seed;
            so.data_dir = options.data_dir;
            rec = std::make_unique<sim::SimRecording>(sim::SimulateRecording(so));
            sim_cpu_s = ThreadCpuSeconds() - c0;
          }
          double off = -1.0, on = -1.0;
          if (run == "auto_dropout" && !rec->frames.empty()) {
            const double dur = DtSec(rec->frames.front().features.t_ns, rec->frames.back().features.t_ns);
            off = std::max(0.0, 0.5 * dur - 0.5 * options.dropout_s);
            on = off + options.dropout_s;
          }
          row = RunOne(InputFromSimulation(*rec, options.depth, off, on, options.seed), seq, run,
                       real || options.depth != DepthSource::kLidar ? nullptr : &depth_cache, options);
          row.sim_cpu_s = sim_cpu_s;
        } catch (const std::exception& e) {
          row.sequence = seq;
          row.run = run;
          row.error = e.what();
        }
        const int d = ++done;
        {
          std::lock_guard<std::mutex> lock(mu);
          report.rows[j] = row;
          if (options.progress) options.progress(d, total, seq + " " + run);
          if (options.snapshot) {
            stamp();
            try {
              options.snapshot(report);
            } catch (const std::exception&) {
              // A failed intermediate write is reported by the caller's final write.
            }
          }
        }
      }
    }
  };
  // A single worker runs on the calling thread: a process that never starts a
  // thread keeps glibc's single-threaded fast paths (no atomic operations in
  // the uncontended mutexes that Ceres' Schur eliminator takes per cell),
  // as `avslam run` does, so `--jobs 1` measures the speed of a run.
  const int n_workers = std::min<int>(n_threads, static_cast<int>(options.sequences.size()));
  if (n_workers <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (int i = 0; i < n_workers; ++i) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }

  stamp();
  return report;
}

std::string BenchMarkdown(const BenchReport& rep) {
  std::ostringstream o;
  o << std::fixed;
  const auto& runs = rep.options.runs;
  auto find = [&](const std::string& s, const std::string& r) -> const BenchRow* {
    for (const BenchRow& row : rep.rows)
      if (row.sequence == s && row.run == r) return &row;
    return nullptr;
  };
  o << "## Table 1: KITTI devkit t_err (%), simulated recordings along KITTI ground truth\n\n";
  o << "oxts IMU grade, 1 px pixel noise, 2 % outliers, Lidar depths from simulated scans";
  if (rep.options.duration_s > 0) o << ", first " << std::setprecision(0) << rep.options.duration_s << " s";
  o << ". `paper` = the AV-SLAM paper's figure on real KITTI (its mean over the sequences with our figure). "
       "imu_real, vi_real = imu mode and vi (agi) with the real OXTS IMU (10 Hz), camera and Lidar simulated; "
       "imu_real_batch = imu_real, then batch-smoothed over the whole drive. "
    << (rep.options.imu_noise_from_recording
            ? "The estimator is told the simulated IMU's grade (--imu-noise recording; the real-IMU runs: the config's "
              "noise, instantaneous samples). "
            : "")
    << (rep.options.config_file.empty() ? "" : "Configuration: " + rep.options.config_file + ". ")
    << "n/a = not run (yet).\n\n";
  o << "| seq |";
  for (const std::string& r : runs) o << " " << r << " |" << (std::isnan(PaperFigure("00", r)) ? "" : " paper |");
  o << "\n|---|";
  for (const std::string& r : runs) o << "---|" << (std::isnan(PaperFigure("00", r)) ? "" : "---|");
  o << "\n";
  std::map<std::string, std::vector<double>> per_run;
  for (const std::string& s : rep.options.sequences) {
    o << "| " << s << " |";
    for (const std::string& r : runs) {
      const BenchRow* row = find(s, r);
      if (row && row->ok && row->segments > 0) {
        o << " " << std::setprecision(2) << row->t_err_pct << " |";
        per_run[r].push_back(row->t_err_pct);
      } else if (row && row->ok) {
        o << " n/a (< 100 m) |";
      } else {
        o << " " << (row && !row->error.empty() ? "error" : "n/a") << " |";
      }
      const double p = PaperFigure(s, r);
      if (!std::isnan(PaperFigure("00", r))) o << " " << std::setprecision(2) << p << " |";
    }
    o << "\n";
  }
  o << "| mean |";
  for (const std::string& r : runs) {
    const auto& v = per_run[r];
    double m = 0.0;
    for (double x : v) m += x;
    if (!v.empty()) {
      o << " " << std::setprecision(2) << m / v.size() << " |";
    } else {
      o << " n/a |";
    }
    if (!std::isnan(PaperFigure("00", r))) {
      double pm = 0.0;
      int n = 0;
      // Over the same sequences as ours (a partial table compares like with like).
      for (const std::string& s : rep.options.sequences) {
        const double p = PaperFigure(s, r);
        const BenchRow* row = find(s, r);
        if (!std::isnan(p) && row && row->ok && row->segments > 0) {
          pm += p;
          ++n;
        }
      }
      if (n) {
        o << " " << std::setprecision(2) << pm / n << " |";
      } else {
        o << " n/a |";
      }
    }
  }
  o << "\n\n";
  {
    std::ostringstream late;
    for (const BenchRow& r : rep.rows)
      if (!r.sequence.empty() && r.ok && r.first_estimate_s > 0.0)
        late << (late.tellp() > 0 ? ", " : "") << r.sequence << " " << r.run << " " << std::fixed << std::setprecision(1)
             << r.first_estimate_s << " s";
    if (late.tellp() > 0)
      o << "Errors are measured from each run's first estimate; runs that start after the recording (the camera "
           "not yet usable): "
        << late.str() << ".\n\n";
  }
  // Dropout.
  bool any_dropout = false;
  for (const std::string& s : rep.options.sequences) {
    const BenchRow* d = find(s, "auto_dropout");
    const BenchRow* v = find(s, "vi:agi");
    if (!d) continue;
    if (!any_dropout) {
      o << "## Camera dropout (" << std::setprecision(0) << rep.options.dropout_s
        << " s mid-sequence, auto mode)\n\n| seq | t_err auto+dropout (%) | t_err vi:agi (%) | ratio | switches |\n"
           "|---|---|---|---|---|\n";
      any_dropout = true;
    }
    o << "| " << s << " | " << std::setprecision(2) << (d->ok ? d->t_err_pct : NAN) << " | "
      << (v && v->ok ? v->t_err_pct : NAN) << " | "
      << (v && v->ok && d->ok && v->t_err_pct > 0 ? d->t_err_pct / v->t_err_pct : NAN) << " | "
      << d->switch_summary << " |\n";
  }
  if (any_dropout) o << "\n";
  // Run times.
  o << "## Run times\n\nPer run: seconds of data; wall time of the whole run; CPU time of the run's thread, "
       "of which the Lidar depth association (simulated scans + association; computed once per sequence and "
       "shared by its runs); estimator = wall time inside the Estimator's calls; median keyframe update; CPU "
       "time of simulating the recording (on the run that simulated it). scan sim = the part of the depth "
       "CPU that simulates the Lidar scans (data generation, not the system); x real time (system) = data / "
       "(cpu - scan sim), the estimator with its front ends.\n\n"
       "| seq | run | data (s) | wall (s) | x real time | cpu (s) | depth cpu (s) | scan sim (s) "
       "| x real time (system) | estimator (s) | update (ms) "
       "| sim cpu (s) | path (m) | ATE RMSE (m) | divergences |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::string, double> cpu_by_run;
  double sim_cpu = 0.0, depth_cpu = 0.0, run_cpu = 0.0;
  for (const BenchRow& r : rep.rows) {
    if (r.sequence.empty()) continue;  // not run (yet)
    sim_cpu += r.sim_cpu_s;
    if (!r.ok) {
      o << "| " << r.sequence << " | " << r.run << " | error: " << r.error << " | | | | | | | | | | | | |\n";
      continue;
    }
    cpu_by_run[r.run] += r.cpu_s;
    run_cpu += r.cpu_s;
    depth_cpu += r.depth_cpu_s;
    o << "| " << r.sequence << " | " << r.run << " | " << std::setprecision(1) << r.duration_s << " | " << r.wall_s
      << " | " << (r.wall_s > 0 ? r.duration_s / r.wall_s : 0.0) << " | " << r.cpu_s << " | " << r.depth_cpu_s
      << " | " << r.scan_sim_cpu_s << " | "
      << (r.cpu_s - r.scan_sim_cpu_s > 0 ? r.duration_s / (r.cpu_s - r.scan_sim_cpu_s) : 0.0) << " | " << r.estimator_s << " | " << r.median_update_ms << " | " << r.sim_cpu_s << " | "
      << std::setprecision(0) << r.path_m << " | " << std::setprecision(2) << r.ate_rmse_m << " | " << r.divergences
      << " |\n";
  }
  o << "\nCPU by run (s):";
  for (const auto& [run, c] : cpu_by_run) o << " " << run << " " << std::setprecision(1) << c << ";";
  o << " simulation " << std::setprecision(1) << sim_cpu << "; the depth association is " << depth_cpu << " s of the "
    << run_cpu << " s CPU in the runs.\n";
  int done = 0;
  for (const BenchRow& r : rep.rows) done += r.sequence.empty() ? 0 : 1;
  o << "\n" << done << " of " << rep.options.sequences.size() * rep.options.runs.size() << " runs; total wall time "
    << std::setprecision(1) << rep.wall_s << " s, CPU " << rep.cpu_s << " s (all threads)\n\n";
  if (!rep.table2_markdown.empty()) {
    o << "## Table 2: roll/pitch initialisation error (deg)\n\n" << rep.table2_markdown << "\n";
  } else if (!rep.table2_error.empty()) {
    o << "## Table 2: not produced (" << rep.table2_error << ")\n";
  }
  return o.str();
}

nlohmann::json BenchJson(const BenchReport& rep) {
  nlohmann::json j;
  j["duration_s"] = rep.options.duration_s;
  j["imu_noise"] = rep.options.imu_noise_from_recording ? "recording" : "config";
  j["config"] = rep.options.config_file;
  j["wall_s"] = rep.wall_s;
  j["cpu_s"] = rep.cpu_s;
  nlohmann::json rows = nlohmann::json::array();
  for (const BenchRow& r : rep.rows) {
    if (r.sequence.empty()) continue;  // not run (yet)
    nlohmann::json x = {{"sequence", r.sequence}, {"run", r.run},   {"ok", r.ok},
                        {"error", r.error},       {"path_m", r.path_m}, {"duration_s", r.duration_s},
                        {"wall_s", r.wall_s},     {"switches", r.switches}, {"divergences", r.divergences},
                        {"switch_summary", r.switch_summary}, {"cpu_s", r.cpu_s},
                        {"depth_cpu_s", r.depth_cpu_s},   {"sim_cpu_s", r.sim_cpu_s},
                        {"scan_sim_cpu_s", r.scan_sim_cpu_s},
                        {"solve_s", r.solve_s},           {"marginalization_s", r.marginalization_s},
                        {"estimator_s", r.estimator_s},   {"median_update_ms", r.median_update_ms}};
    x["segments"] = r.segments;
    x["first_estimate_s"] = r.first_estimate_s;
    if (r.ok) x["ate_rmse_m"] = r.ate_rmse_m;
    if (r.ok && r.segments > 0) {  // the devkit needs 100 m of path
      x["t_err_pct"] = r.t_err_pct;
      x["r_err_deg_per_100m"] = r.r_err_deg_per_100m;
    }
    const double p = PaperFigure(r.sequence, r.run);
    if (!std::isnan(p)) x["paper_t_err_pct"] = p;
    rows.push_back(x);
  }
  j["table1"] = rows;
  if (!rep.table2_json.empty()) j["table2"] = nlohmann::json::parse(rep.table2_json);
  if (!rep.table2_error.empty()) j["table2_error"] = rep.table2_error;
  return j;
}

}  // namespace avslam
