// `avslam bench`: the AV-SLAM paper's tables reproduced end to end
// (avslam/tools/bench.h), as Markdown on stdout and optionally JSON.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "avslam/core/error.h"
#include "avslam/core/log.h"
#include "avslam/tools/bench.h"
#include "avslam/tools/cli.h"

namespace {

using avslam::cli::UsageError;

// The non-empty items of a comma list.
std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ','))
    if (!x.empty()) out.push_back(x);
  return out;
}

int RunBenchCmd(const std::vector<std::string>& argv) {
  const avslam::cli::Args args("bench", argv,
                               {{"quick", false}, {"json", true}, {"markdown", true}, {"sequences", true},
                                {"runs", true}, {"duration", true}, {"dropout", true}, {"jobs", true}, {"depth", true},
                                {"no-table2", false}, {"quiet", false}, {"imu-noise", true}, {"config", true}});
  args.RejectPositional();
  avslam::BenchOptions o = args.Has("quick") ? avslam::QuickBenchOptions() : avslam::BenchOptions();
  if (args.Has("sequences")) {
    o.sequences = SplitList(args.Get("sequences"));
    for (std::string& q : o.sequences)
      if (q.size() == 1) q = "0" + q;  // 4 = 04
  }
  if (args.Has("runs")) {
    o.runs = SplitList(args.Get("runs"));
    // Every run the bench knows is in its default list.
    const std::vector<std::string> known = avslam::BenchOptions().runs;
    std::string names;
    for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
    for (const std::string& r : o.runs)
      if (std::find(known.begin(), known.end(), r) == known.end())
        throw UsageError("bench: unknown run '" + r + "' (" + names + ")");
  }
  o.duration_s = args.GetDouble("duration", o.duration_s);
  o.dropout_s = args.GetDouble("dropout", o.dropout_s);
  if (!(o.dropout_s > 0)) throw UsageError("bench: --dropout must be > 0 s");
  o.jobs = static_cast<int>(args.GetInt("jobs", 0));
  if (o.jobs < 0) throw UsageError("bench: --jobs must be >= 0 (0 = one per core)");
  if (o.duration_s < 0) throw UsageError("bench: --duration must be >= 0 (0 = whole sequences)");
  if (o.runs.empty()) throw UsageError("bench: --runs lists no run");
  const std::string depth = args.Get("depth", "lidar");
  if (depth != "lidar" && depth != "truth") throw UsageError("bench: --depth must be lidar or truth");
  o.depth = depth == "lidar" ? avslam::DepthSource::kLidar : avslam::DepthSource::kTruth;
  if (args.Has("no-table2")) o.table2 = false;
  const std::string imu_noise = args.Get("imu-noise", "recording");
  if (imu_noise != "config" && imu_noise != "recording")
    throw avslam::cli::UsageError("bench: --imu-noise must be config or recording");
  o.imu_noise_from_recording = imu_noise == "recording";
  if (args.Has("config")) {
    o.config_file = args.Get("config");
    o.base_config = avslam::LoadConfig(o.config_file);
  }
  const bool quiet = args.Has("quiet");
  avslam::cli::Progress bar("runs", !quiet && avslam::cli::StderrIsTerminal());
  if (bar.enabled()) {
    o.progress = [&bar](int done, int total, const std::string& what) { bar.Update(done, total, what + " done"); };
  }
  auto write_files = [&](const avslam::BenchReport& report) {
    if (args.Has("markdown")) {
      std::ofstream f(args.Get("markdown"));
      if (!f) throw avslam::InputError(args.Get("markdown"), 0, "", "cannot create file");
      f << avslam::BenchMarkdown(report);
    }
    if (args.Has("json")) {
      std::ofstream f(args.Get("json"));
      if (!f) throw avslam::InputError(args.Get("json"), 0, "", "cannot create file");
      f << avslam::BenchJson(report).dump(2) << "\n";
    }
  };
  // RunBench calls this first with the empty report (the output paths are
  // checked before hours of work), then after each finished run: a stopped
  // run leaves the tables so far.
  o.snapshot = write_files;
  avslam::SetLogSink(nullptr);
  const avslam::BenchReport report = avslam::RunBench(o);
  std::cout << avslam::BenchMarkdown(report);
  write_files(report);
  for (const auto& r : report.rows)
    if (!r.ok) return avslam::cli::kExitFailure;
  return avslam::cli::kExitOk;
}

const avslam::cli::Registrar kRegistrar({
    "bench",
    "the AV-SLAM paper's tables end to end (t_err per mode and sequence, init errors)",
    "usage: avslam bench [--quick] [--json FILE] [--markdown FILE] [--sequences 00,04,...] [--config FILE]\n"
    "                    [--runs imu,rgbd,vi:agi,...] [--duration S] [--dropout S] [--jobs N]\n"
    "                    [--depth lidar|truth] [--no-table2] [--quiet]\n"
    "\n"
    "Table 1: simulated recordings along the KITTI odometry ground truth of\n"
    "00-10 (no 03; oxts IMU grade, 1 px noise, 2 % outliers, Lidar depths from\n"
    "simulated scans), KITTI devkit t_err per sequence for imu, rgbd and vi with\n"
    "each initialiser (agi, vins, zero), with the paper's figures beside; a 20 s\n"
    "camera dropout in auto mode against the vi run; the real OXTS IMU in imu mode\n"
    "(imu_real; imu_real_batch: then batch-smoothed over the drive) and in vi mode with AGI (vi_real); run times. Table 2: roll/pitch initialisation error per sequence\n"
    "and method (init-bench). Sequences run in parallel (--jobs, default: cores).\n"
    "Needs ../shared/data (or $AVSLAM_DATA).\n"
    "\n"
    "  --quick          04 and 07, first 60 s, imu/rgbd/vi:agi/auto_dropout, 10 s dropout,\n"
    "                   no Table 2 (CI)\n"
    "  --sequences L    comma list of 00-02, 04-10 (default all ten), run in this order\n"
    "  --runs L         comma list of imu, rgbd, vi:agi, vi:vins, vi:zero, auto_dropout,\n"
    "                   imu_real, imu_real_batch, vi_real (default all nine)\n"
    "  --duration S     first S seconds of each sequence (default 0 = whole)\n"
    "  --dropout S      camera outage of auto_dropout, mid-sequence (default 20 s)\n"
    "  --jobs N         sequences in parallel (default 0 = one per core)\n"
    "  --depth D        lidar (simulated scans + association, default) or truth (+ noise)\n"
    "  --no-table2      skip Table 2\n"
    "  --config FILE    every run starts from this estimator configuration (avslam run\n"
    "                   --config; each run then sets its mode and initialiser)\n"
    "  --imu-noise N    recording (default): the estimator is told the simulated IMU's\n"
    "                   grade (avslam run --imu-noise) | config: the config's IMU noise\n"
    "  --json FILE      every figure as JSON;  --markdown FILE  the tables (both\n"
    "                   rewritten after every finished run: a stopped bench leaves\n"
    "                   the runs so far)\n"
    "  --quiet          no progress line on stderr\n"
    "Exit 1 if any run failed. See docs/bench.md.\n"
    "\n"
    "examples:\n"
    "  avslam bench --quick\n"
    "  avslam bench --sequences 04 --runs imu,vi:agi --duration 20 --no-table2\n"
    "  avslam bench --json bench.json --markdown bench.md\n",
    RunBenchCmd,
});

}  // namespace
