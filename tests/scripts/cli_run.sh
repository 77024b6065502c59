#!/usr/bin/env bash
# `avslam run`: help, bad usage (exit 2), a short demo
# run with every output file, a recording folder written by `avslam
# simulate` run in each mode, and the result JSON.
# Usage: cli_run.sh SOURCE_DIR BUILD_DIR
set -u
build=$2
# shellcheck source=lib/cli_check.sh
source "$(dirname "$0")/lib/cli_check.sh"

check "run --help" 0 "$avslam" run --help
expect_text "run --help" "--sequence NN"
check "run bad mode" 2 "$avslam" run --mode lidar --out "$tmp/x.txt"
expect_text "run bad mode" "--mode must be imu, rgbd, vi or auto"
check "run bad format" 2 "$avslam" run --format g2o --out "$tmp/x.txt"
check "run both inputs" 2 "$avslam" run --dataset "$tmp" --sequence 07 --out "$tmp/x.txt"
check "run bad outage" 2 "$avslam" run --camera-outage 9 --out "$tmp/x.txt"
check "run missing dataset" 2 "$avslam" run --dataset "$tmp/none" --out "$tmp/x.txt"
check "run bad config" 2 "$avslam" run --config "$tmp/none.json" --out "$tmp/x.txt"
echo '{"window": {"size": 1}}' > "$tmp/bad.json"
check "run invalid config" 2 "$avslam" run --config "$tmp/bad.json" --out "$tmp/x.txt"
expect_text "run invalid config" "window.size = 1; must be >= 2"

# Short demo: 30 s, camera gone from 12 to 18 s.
check "run demo" 0 "$avslam" run --duration 30 --camera-outage 12-18 --depth truth --quiet --out "$tmp/demo/t.txt"
expect_text "run demo" "vi -> imu"
expect_text "run demo" "imu -> vi"
expect_text "run demo" "KITTI devkit: t_err"
expect_text "run demo" "IMU noise: simulated oxts grade"
# --quiet: the outage's health warnings are not printed either.
if grep -q "warning" "$tmp/out"; then echo "FAIL run demo --quiet printed warnings"; fail=1; fi
json_check "run demo imu_noise" "$tmp/demo/t_summary.json" "j['imu_noise'] == 'simulated oxts grade'"
check "run bad --imu-noise" 2 "$avslam" run --imu-noise datasheet --out "$tmp/x.txt"
expect_text "run bad --imu-noise" "--imu-noise must be recording or config"
for f in t.txt t_tum.txt t_gt_kitti.txt t_summary.json t_trajectory.png t_error.png t_modes.png; do
  [ -s "$tmp/demo/$f" ] || { echo "FAIL run demo: $f missing"; fail=1; }
done
n=$(wc -l < "$tmp/demo/t.txt")
[ "$n" -eq "$(wc -l < "$tmp/demo/t_gt_kitti.txt")" ] || { echo "FAIL run demo: pose counts differ"; fail=1; }
grep -q '"mode_switches"' "$tmp/demo/t_summary.json" || { echo "FAIL run demo: no mode_switches in JSON"; fail=1; }
# The devkit error of the demo, re-evaluated by avslam eval, is small.
check "eval demo" 0 "$avslam" eval --gt "$tmp/demo/t_gt_kitti.txt" --est "$tmp/demo/t.txt" --json "$tmp/demo/eval.json"
python3 - "$tmp/demo/eval.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
t = j["kitti"]["t_err_pct"] if "kitti" in j else None
print("demo t_err", t)
sys.exit(0 if t is not None and t < 3.0 else 1)
PY

# A recording folder from the simulator, in each mode.
if "$avslam" simulate --route city --route-duration 30 --seed 3 --out "$tmp/rec" >/dev/null 2>&1; then
  for m in imu rgbd vi; do
    check "run --dataset --mode $m" 0 "$avslam" run --dataset "$tmp/rec" --mode $m --quiet --format tum --out "$tmp/rec_$m.txt"
    [ -s "$tmp/rec_${m}_kitti.txt" ] || { echo "FAIL run --dataset $m: no KITTI file"; fail=1; }
  done
  # The folder's sim.json declares the IMU; the default (--imu-noise
  # recording) uses it, --imu-noise config does not.
  json_check "run --dataset imu_noise" "$tmp/rec_imu_summary.json" "j['imu_noise'] == 'simulated oxts grade'"
  check "run --dataset --imu-noise config" 0 "$avslam" run --dataset "$tmp/rec" --mode imu --imu-noise config --quiet --out "$tmp/rec_cfg.txt"
  json_check "run --dataset --imu-noise config" "$tmp/rec_cfg_summary.json" "j['imu_noise'] == 'config'"
  check "run --dataset --depth truth" 2 "$avslam" run --dataset "$tmp/rec" --mode rgbd --depth truth --quiet --out "$tmp/rec_t.txt"
  expect_text "run --dataset --depth truth" "--depth truth applies to simulated runs only"
  check "run --dataset --imu-noise recording" 0 "$avslam" run --dataset "$tmp/rec" --mode imu --imu-noise recording --quiet --out "$tmp/rec_sim.txt"
  json_check "run --dataset --imu-noise recording" "$tmp/rec_sim_summary.json" "j['imu_noise'] == 'simulated oxts grade'"
else
  echo "FAIL simulate for the recording test"; fail=1
fi

# A KITTI raw drive with OXTS alone (no camera): imu and auto run from the
# OXTS ground truth's first state, one pose per OXTS record; the camera modes
# are refused with the reason.
data="${AVSLAM_DATA:-$(dirname "$1")/shared/data}"
drive="$data/kitti_raw/2011_09_30_drive_0016_sync"
if [ -d "$drive/oxts" ]; then
  for m in imu auto; do
    check "run raw drive --mode $m" 0 "$avslam" run --dataset "$drive" --mode $m --quiet --out "$tmp/raw_$m/t.txt"
    expect_text "run raw drive --mode $m" "none -> imu"
    [ "$(wc -l < "$tmp/raw_$m/t.txt")" -eq "$(ls "$drive/oxts/data" | wc -l)" ] ||
      { echo "FAIL run raw drive $m: not one pose per OXTS record"; fail=1; }
    # 28 s along the real drive from its true first state: dead reckoning
    # with the non-holonomic factors stays within 10 % of the distance.
    json_check "run raw drive $m t_err" "$tmp/raw_$m/t_summary.json" "0 < j['kitti_t_err_pct'] < 10"
  done
  check "run raw drive --mode vi" 2 "$avslam" run --dataset "$drive" --mode vi --out "$tmp/raw_vi.txt"
  expect_text "run raw drive --mode vi" "has no camera (IMU only): use --mode imu or auto"
elif [ -n "${AVSLAM_REQUIRE_DATA:-}" ] && [ "${AVSLAM_REQUIRE_DATA}" != 0 ]; then
  echo "FAIL data not found at $data and AVSLAM_REQUIRE_DATA is set"; fail=1
else
  echo "skip raw-drive part (no data at $data)"
fi
exit $fail
