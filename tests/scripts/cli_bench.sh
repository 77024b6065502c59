#!/usr/bin/env bash
# `avslam bench`: help, bad usage (exit 2), and a short real run (sequence
# 04, first 12 s, three runs and Table 2) checking the Markdown and JSON
# tables (skipped without the data; a failure with AVSLAM_REQUIRE_DATA set).
# Usage: cli_bench.sh SOURCE_DIR BUILD_DIR
set -u
src=$1
build=$2
# shellcheck source=lib/cli_check.sh
source "$(dirname "$0")/lib/cli_check.sh"

check "bench --help" 0 "$avslam" bench --help
expect_text "bench --help" "--dropout S"
expect_text "bench --help" "examples"
check "bench bad run" 2 "$avslam" bench --runs imu,lidar
expect_text "bench bad run" "unknown run 'lidar'"
check "bench empty runs" 2 "$avslam" bench --runs ,,
check "bench sequence 03" 2 "$avslam" bench --sequences 03 --no-table2
expect_text "bench sequence 03" "not one of 00-02, 04-10"
check "bench negative jobs" 2 "$avslam" bench --jobs -1
check "bench negative duration" 2 "$avslam" bench --duration -5
check "bench zero dropout" 2 "$avslam" bench --dropout 0
check "bench bad depth" 2 "$avslam" bench --depth sonar
check "bench positional" 2 "$avslam" bench 04
expect_text "bench positional" "unexpected argument '04'"
check "bench bad --imu-noise" 2 "$avslam" bench --imu-noise datasheet
expect_text "bench bad --imu-noise" "--imu-noise must be config or recording"
check "bench missing config" 2 "$avslam" bench --config "$tmp/none.json" --no-table2
expect_text "bench missing config" "none.json"
echo '{"window": {"size": 1}}' > "$tmp/bad_window.json"
check "bench invalid config" 2 "$avslam" bench --config "$tmp/bad_window.json" --no-table2
expect_text "bench invalid config" "window.size = 1; must be >= 2"
# Output paths are checked before any work.
check "bench unwritable json" 2 "$avslam" bench --sequences 04 --json "$tmp/no/such/dir/b.json"
expect_text "bench unwritable json" "cannot create file"

data=${AVSLAM_DATA:-$src/../shared/data}
if [ -d "$data/kitti_odometry/poses" ] && [ -d "$data/kitti_raw" ]; then
  export AVSLAM_DATA="$data"
  check "bench 04 short" 0 "$avslam" bench --sequences 4 --runs imu,vi:agi,auto_dropout --duration 12 --dropout 4 \
    --jobs 1 --quiet --json "$tmp/b.json" --markdown "$tmp/b.md"
  expect_text "bench 04 short" "| seq | imu | paper | vi:agi | paper | auto_dropout |"
  expect_text "bench 04 short" "3 of 3 runs"
  expect_text "bench 04 short" "## Table 2"
  cmp -s "$tmp/out" "$tmp/b.md" || { echo "FAIL bench: --markdown differs from stdout"; fail=1; }
  json_check "bench json rows" "$tmp/b.json" \
    "[r['run'] for r in j['table1']] == ['imu', 'vi:agi', 'auto_dropout'] and all(r['ok'] and r['sequence'] == '04' and math.isfinite(r['t_err_pct']) and r['cpu_s'] > 0 and abs(r['duration_s'] - 12) < 0.2 for r in j['table1'])"
  json_check "bench json paper" "$tmp/b.json" \
    "j['table1'][0]['paper_t_err_pct'] == 2.03 and j['table1'][1]['paper_t_err_pct'] == 1.16 and 'paper_t_err_pct' not in j['table1'][2]"
  # vi with AGI over 12 s of 04 (about 160 m): well under 3 %.
  json_check "bench vi:agi accuracy" "$tmp/b.json" "j['table1'][1]['t_err_pct'] < 3.0"
  json_check "bench dropout switches" "$tmp/b.json" "j['table1'][2]['switches'] >= 2"
  json_check "bench table2" "$tmp/b.json" "'table2' in j and j['cpu_s'] > 0 and j['wall_s'] > 0"
  # Under 100 m of path the devkit has no segment: n/a, not 0.
  check "bench too short" 0 "$avslam" bench --sequences 04 --runs imu --duration 0.5 --no-table2 --quiet --json "$tmp/s.json"
  expect_text "bench too short" "| 04 | n/a (< 100 m) |"
  json_check "bench too short json" "$tmp/s.json" "j['table1'][0]['segments'] == 0 and 't_err_pct' not in j['table1'][0]"
  json_check "bench imu_noise default" "$tmp/s.json" "j['imu_noise'] == 'recording'"
  check "bench --imu-noise config" 0 "$avslam" bench --sequences 04 --runs imu --duration 0.5 --no-table2 --quiet \
    --imu-noise config --json "$tmp/r.json"
  json_check "bench --imu-noise config json" "$tmp/r.json" "j['imu_noise'] == 'config'"
  check "bench --imu-noise recording" 0 "$avslam" bench --sequences 04 --runs imu --duration 0.5 --no-table2 --quiet \
    --imu-noise recording --json "$tmp/r.json"
  expect_text "bench --imu-noise recording" "told the simulated IMU's grade"
  json_check "bench --imu-noise recording json" "$tmp/r.json" "j['imu_noise'] == 'recording'"
  # vi_real: vi with AGI on the real OXTS IMU (camera and Lidar simulated).
  check "bench vi_real" 0 "$avslam" bench --sequences 04 --runs vi_real --duration 20 --no-table2 --quiet --json "$tmp/vr.json"
  json_check "bench vi_real json" "$tmp/vr.json" \
    "j['table1'][0]['run'] == 'vi_real' and j['table1'][0]['ok'] and 0 < j['table1'][0]['t_err_pct'] < 5"
  # --config reaches every run: imu mode told a 1 % wrong gravity drifts
  # (0.1 m/s^2 over 5 s; with the config's IMU noise, aligned ATE 0.25 m
  # against 0.032 m).
  check "bench imu 5 s" 0 "$avslam" bench --sequences 04 --runs imu --duration 5 --no-table2 --quiet --imu-noise config \
    --json "$tmp/g0.json"
  echo '{"noise": {"gravity": 9.71}}' > "$tmp/gravity.json"
  check "bench --config" 0 "$avslam" bench --sequences 04 --runs imu --duration 5 --no-table2 --config "$tmp/gravity.json" \
    --imu-noise config --json "$tmp/g1.json"
  expect_text "bench --config" "Configuration: $tmp/gravity.json."
  json_check "bench --config json" "$tmp/g1.json" "j['config'].endswith('gravity.json')"
  json_check "bench --config applied" "$tmp/g1.json" \
    "j['table1'][0]['ate_rmse_m'] > 0.1 and j['table1'][0]['ate_rmse_m'] > 3 * json.load(open('$tmp/g0.json'))['table1'][0]['ate_rmse_m']"
elif [ -n "${AVSLAM_REQUIRE_DATA:-}" ] && [ "${AVSLAM_REQUIRE_DATA}" != 0 ]; then
  echo "FAIL data not found at $data and AVSLAM_REQUIRE_DATA is set"; fail=1
else
  echo "skip real-data checks (no data at $data)"
fi
exit $fail
