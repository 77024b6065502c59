// `avslam run`: the Estimator over a recording (simulated, a folder, or a
// semi-real KITTI sequence), with the result table, trajectories, a JSON
// summary and plots. Thin: the work is in avslam/tools/run_pipeline.h.
#include <iostream>

#include "avslam/core/error.h"
#include "avslam/core/log.h"
#include "avslam/tools/cli.h"
#include "avslam/tools/data_dir.h"
#include "avslam/tools/dataset.h"
#include "avslam/tools/run_pipeline.h"
#include "avslam/tools/sim/simulator.h"

namespace {

using avslam::cli::UsageError;

int RunRun(const std::vector<std::string>& argv) {
  const avslam::cli::Args args("run", argv,
                               {{"dataset", true}, {"sequence", true}, {"mode", true}, {"config", true},
                                {"batch", false}, {"frontend", true}, {"out", true}, {"format", true},
                                {"lenient", false}, {"quiet", false}, {"depth", true}, {"camera-outage", true},
                                {"duration", true}, {"imu-noise", true}});
  args.RejectPositional();
  const bool demo = !args.Has("dataset") && !args.Has("sequence");
  if (args.Has("dataset") && args.Has("sequence")) throw UsageError("run: give --dataset or --sequence, not both");
  avslam::Config config = args.Has("config") ? avslam::LoadConfig(args.Get("config")) : avslam::Config();
  config.mode = args.Get("mode", demo ? "auto" : config.mode);
  if (!avslam::IsValidModeName(config.mode)) throw UsageError("run: --mode must be imu, rgbd, vi or auto");
  config.Validate().ThrowIfError();
  const std::string format = args.Get("format", "kitti");
  if (format != "kitti" && format != "tum") throw UsageError("run: --format must be kitti or tum");
  const std::string frontend = args.Get("frontend", "features");
  if (frontend != "features" && frontend != "images") throw UsageError("run: --frontend must be features or images");
  const std::string depth = args.Get("depth", "lidar");
  if (depth != "lidar" && depth != "truth") throw UsageError("run: --depth must be lidar or truth");
  const std::string imu_noise = args.Get("imu-noise", "recording");
  if (imu_noise != "recording" && imu_noise != "config")
    throw UsageError("run: --imu-noise must be recording or config");
  const bool quiet = args.Has("quiet");
  const bool progress = !quiet && avslam::cli::StderrIsTerminal();
  if (quiet) {
    avslam::SetLogSink(nullptr);  // --quiet: no warnings either (docs/run.md)
  } else {
    avslam::SetLogSink([](avslam::LogLevel l, const std::string& m) {
      if (l >= avslam::LogLevel::kWarning) std::cerr << "avslam: " << m << "\n";
    });
  }

  // Camera outage "A-B" seconds (default for the demo: 20 s in the middle).
  double off = -1.0, on = -1.0;
  std::string outage = args.Get("camera-outage", "");
  avslam::RunInput input;
  std::unique_ptr<avslam::sim::SimRecording> sim_rec;
  std::unique_ptr<avslam::Recording> recording;
  avslam::sim::SimOptions so;
  if (demo || args.Has("sequence")) {
    if (demo) {
      so.source = avslam::sim::SimOptions::Source::kRoute;
      so.route.kind = avslam::sim::RouteKind::kMixed;
      so.route.duration_s = args.GetDouble("duration", 120.0);
      so.seed = 1;
      if (outage.empty()) outage = "50-70";
    } else {
      so.source = avslam::sim::SimOptions::Source::kSequence;
      so.sequence = args.Get("sequence");
      so.imu = avslam::sim::ImuGrade::kReal;
      so.duration_s = args.GetDouble("duration", 0.0);
    }
    if (!quiet) std::cerr << "run: simulating " << (demo ? "the built-in mixed drive" : "sequence " + so.sequence) << " ...\n";
    sim_rec = std::make_unique<avslam::sim::SimRecording>(avslam::sim::SimulateRecording(so));
  } else {
    avslam::ReadOptions ro;
    ro.lenient = args.Has("lenient");
    recording = std::make_unique<avslam::Recording>(avslam::LoadRecording(args.Get("dataset"), ro));
    if (recording->report.skipped > 0)
      std::cerr << "run: " << recording->report.skipped << " bad records skipped (--lenient)\n";
  }
  if (!outage.empty() && outage != "none") {
    const auto dash = outage.find('-');
    try {
      if (dash == std::string::npos) throw std::invalid_argument("no dash");
      off = std::stod(outage.substr(0, dash));
      on = std::stod(outage.substr(dash + 1));
    } catch (const std::exception&) {
      throw UsageError("run: --camera-outage must be START-END in seconds, e.g. 50-70");
    }
    if (!(on > off && off >= 0)) throw UsageError("run: --camera-outage needs 0 <= START < END");
  }
  if (sim_rec) {
    input = avslam::InputFromSimulation(*sim_rec, depth == "lidar" ? avslam::DepthSource::kLidar
                                                                    : avslam::DepthSource::kTruth, off, on);
    if (demo) input.name = "built-in mixed drive (seed 1), camera outage " + outage + " s";
  } else {
    if (off >= 0) throw UsageError("run: --camera-outage applies to simulated runs only");
    if (depth == "truth")
      throw UsageError("run: --depth truth applies to simulated runs only (a --dataset folder's depths come from its "
                       "velodyne_points/)");
    input = avslam::InputFromRecording(*recording, frontend == "images");
  }
  if (input.frames.empty()) throw avslam::InputError(args.Get("dataset"), 0, "", "no camera frames or feature frames");
  if (!avslam::HasCamera(input) && (config.mode == "rgbd" || config.mode == "vi"))
    throw UsageError("run: " + args.Get("dataset") + " has no camera (IMU only): use --mode imu or auto");

  avslam::RunOptions ro;
  ro.config = config;
  ro.batch = args.Has("batch");
  ro.frontend_images = frontend == "images";
  ro.imu_noise_from_recording = imu_noise == "recording";
  avslam::cli::Progress bar("frames", progress);
  if (progress) ro.progress = [&bar](size_t done, size_t total) { bar.Update(static_cast<long>(done), static_cast<long>(total)); };
  const avslam::RunResult result = avslam::RunOnInput(input, ro);
  const std::string out = args.Get("out", demo ? "avslam_run/trajectory.txt" : "");
  if (out.empty()) throw UsageError("run: --out FILE is required with --dataset/--sequence");
  const auto files = avslam::WriteRunOutputs(result, out, format);
  std::cout << avslam::FormatRunTable(result);
  std::cout << "\n  files\n";
  for (const std::string& f : files) std::cout << "  " << f << "\n";
  return avslam::cli::kExitOk;
}

const avslam::cli::Registrar kRegistrar({
    "run",
    "run the estimator over a recording (no arguments: the built-in simulated drive)",
    "usage: avslam run [--dataset DIR | --sequence NN] [--mode imu|rgbd|vi|auto]\n"
    "                  [--config FILE] [--batch] [--frontend features|images]\n"
    "                  [--out FILE] [--format kitti|tum] [--depth lidar|truth]\n"
    "                  [--camera-outage A-B] [--duration S] [--imu-noise recording|config]\n"
    "                  [--lenient] [--quiet]\n"
    "\n"
    "With no arguments: simulates the built-in mixed drive (fixed seed, 120 s),\n"
    "runs mode auto with a 20 s camera outage in the middle (50-70 s), prints the\n"
    "result table (drift per mode, KITTI devkit t_err, ATE, mode switches,\n"
    "timings) and writes avslam_run/trajectory.txt (KITTI), trajectory_tum.txt,\n"
    "trajectory_summary.json and PNG plots (trajectory, error, mode timeline).\n"
    "\n"
    "  --dataset DIR     a recording folder (simulated, or a KITTI raw drive)\n"
    "  --sequence NN     semi-real KITTI odometry sequence: the real OXTS IMU,\n"
    "                    simulated camera and Lidar along its ground truth\n"
    "  --mode M          imu | rgbd | vi | auto (default: the config's, auto)\n"
    "  --config FILE     JSON config (docs/config.md)\n"
    "  --batch           also smooth the whole run with the BatchSmoother\n"
    "  --frontend F      features (pre-tracked, default) | images (KLT front end on\n"
    "                    the grey images, Lidar depths on the tracked features)\n"
    "  --out FILE        trajectory file; the other outputs go beside it\n"
    "  --format F        kitti (T_C0_Ck per frame, default) | tum (T_W_B)\n"
    "  --depth D         simulated runs: lidar (scans + association, default) | truth\n"
    "  --camera-outage   simulated runs: no camera from A to B seconds\n"
    "  --duration S      simulated length (demo: 120 s; sequences: whole)\n"
    "  --imu-noise N     recording (default): a recording that declares its IMU\n"
    "                    (a simulated grade: densities, turn-on bias spread,\n"
    "                    instantaneous samples) gets that noise; the others, and\n"
    "                    config, use the config's IMU noise\n"
    "  --lenient         skip bad records of the recording (counted)\n"
    "  --quiet           no progress, no warnings on stderr\n"
    "\n"
    "examples:\n"
    "  avslam run\n"
    "  avslam run --sequence 07 --mode vi --out out/07.txt\n"
    "  avslam run --dataset rec/ --mode imu --format tum --out out/rec.txt\n",
    RunRun,
});

}  // namespace
