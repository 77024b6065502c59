#!/usr/bin/env bash
# Builds the parser fuzz targets (clang, libFuzzer, ASan + UBSan) and runs
# each for a bounded time with a seed corpus from the bundled data.
#   AVSLAM_FUZZ_SECONDS  seconds per target (default 30)
#   AVSLAM_FUZZ_JOBS     targets run at once (default: cores)
#   AVSLAM_FUZZ_BUILD_DIR  build folder (default build-fuzz)
#   AVSLAM_FUZZ_TARGETS  space-separated subset (default: all)
# Exit 0 when every target ran clean; 1 on a crash (the input is kept under
# $BUILD/crashes/<target>/ and should become a regression test); 0 with a
# message when clang is not installed.
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=$(pwd)
BUILD=${AVSLAM_FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_EACH=${AVSLAM_FUZZ_SECONDS:-30}
if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found; skipping the fuzz stage" >&2
  exit 0
fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DAVSLAM_FUZZ=ON \
  -DAVSLAM_BUILD_TESTS=OFF -DAVSLAM_BUILD_BENCHMARKS=OFF -DAVSLAM_BUILD_TOOLS=OFF "${launcher[@]}" >/dev/null
cmake --build "$BUILD" --target avslam_fuzzers -j "$(nproc)"

# ---- seed corpora -----------------------------------------------------------
DATA=${AVSLAM_DATA:-$SRC/../shared/data}
CORPUS="$BUILD/corpus"
rm -rf "$CORPUS"
mkdir -p "$CORPUS"/{fuzz_oxts,fuzz_kitti_calib,fuzz_kitti_poses,fuzz_tum,fuzz_euroc,fuzz_velodyne,fuzz_json_config,fuzz_estimator_config}
seed() {  # seed TARGET NAME FILE [LINES]
  [ -f "$3" ] || return 0
  if [ -n "${4:-}" ]; then head -n "$4" "$3" >"$CORPUS/$1/$2"; else cp "$3" "$CORPUS/$1/$2"; fi
}
if [ -d "$DATA" ]; then
  seed fuzz_oxts packet0 "$DATA/kitti_raw/2011_09_30_drive_0027_sync/oxts/data/0000000000.txt"
  seed fuzz_oxts packet1 "$DATA/kitti_raw/2011_09_26_drive_0001_sync/oxts/data/0000000050.txt"
  seed fuzz_oxts timestamps "$DATA/kitti_raw/2011_09_30_drive_0027_sync/oxts/timestamps.txt" 20
  for f in calib_cam_to_cam calib_imu_to_velo calib_velo_to_cam; do
    seed fuzz_kitti_calib "$f" "$DATA/kitti_raw/2011_09_26_calib/$f.txt"
  done
  seed fuzz_kitti_calib odometry07 "$DATA/kitti_odometry/sequences/07/calib.txt"
  seed fuzz_kitti_poses poses07 "$DATA/kitti_odometry/poses/07.txt" 40
  seed fuzz_kitti_poses poses00 "$DATA/kitti_odometry/poses/00.txt" 40
  seed fuzz_tum v101 "$DATA/euroc/V1_01_easy/groundtruth_openvins/V1_01_easy_original.txt" 40
  seed fuzz_euroc imu_lf "$DATA/euroc/V1_01_easy/mav0/imu0/data.csv" 30
  seed fuzz_euroc imu_crlf "$DATA/euroc/V1_02_medium/mav0/imu0/data.csv" 30
  seed fuzz_euroc gt "$DATA/euroc/V1_02_medium/mav0/state_groundtruth_estimate0/data.csv" 30
  seed fuzz_euroc cam_yaml "$DATA/euroc/V1_01_easy/mav0/cam0/sensor.yaml"
else
  echo "fuzz.sh: no data at $DATA; synthetic seeds only" >&2
fi
printf '{"source": "route", "route": {"kind": "mixed", "duration_s": 60}, "seed": 3, "imu": "mems", "drops": "camera:10-12"}\n' \
  >"$CORPUS/fuzz_json_config/route"
printf '{"source": "sequence", "sequence": "07", "stereo": true, "lidar": false, "fit": {"knot_spacing_s": 0.5}}\n' \
  >"$CORPUS/fuzz_json_config/sequence"
# The estimator's Config: the documented full config, and small partial ones.
cp "$SRC/docs/avslam.json" "$CORPUS/fuzz_estimator_config/avslam.json"
printf '{}\n' >"$CORPUS/fuzz_estimator_config/empty"
printf '{"mode": "vi", "initializer": "static", "window": {"size": 4, "max_landmarks": 80}, "loss": {"reprojection": "huber"}}\n' \
  >"$CORPUS/fuzz_estimator_config/partial"
printf '{"noise": {"imu": {"gyro_noise_density": 1.7e-4, "accel_random_walk": 3e-3}, "pixel_sigma": 1.5}, "solver": {"linear_solver": "DENSE_QR", "max_iterations": 20}}\n' \
  >"$CORPUS/fuzz_estimator_config/noise_solver"
printf '1.0 0 0 0 0 0 0 1\n1.1 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n' >"$CORPUS/fuzz_tum/synthetic"
printf '1 0 0 0 0 1 0 0 0 0 1 0\n' >"$CORPUS/fuzz_kitti_poses/synthetic"
# Velodyne: no real scans are bundled; three float32 points.
python3 -c "import struct,sys; sys.stdout.buffer.write(b''.join(struct.pack('<4f',x,y,z,r) for x,y,z,r in [(1,2,3,.5),(-4,5,.25,0),(10,-1,-2,1)]))" \
  >"$CORPUS/fuzz_velodyne/three_points.bin"

# ---- regressions, then bounded runs ------------------------------------------
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
targets=${AVSLAM_FUZZ_TARGETS:-fuzz_oxts fuzz_kitti_calib fuzz_kitti_poses fuzz_tum fuzz_euroc fuzz_velodyne fuzz_json_config fuzz_estimator_config}
# The targets run side by side, one per core; each prints its lines when done.
run_target() {  # run_target TARGET -> exit 0 / 1, report on stdout
  local t=$1 exe="$BUILD/tests/fuzz/$1" reg="$SRC/tests/fuzz/regressions/$1" rc=0
  if [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ]; then
    echo "== $t: regression inputs"
    "$exe" "$reg"/* >"$BUILD/$t.regress.log" 2>&1 || { echo "FAIL $t regression"; tail -30 "$BUILD/$t.regress.log"; rc=1; }
  fi
  mkdir -p "$BUILD/crashes/$t"
  local dict=()  # tests/fuzz/<target>.dict: the format's keywords, when there is one
  if [ -f "$SRC/tests/fuzz/$t.dict" ]; then dict=(-dict="$SRC/tests/fuzz/$t.dict"); fi
  echo "== $t: ${SECONDS_EACH} s"
  if "$exe" "${dict[@]}" -max_total_time="$SECONDS_EACH" -max_len=8192 -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$BUILD/crashes/$t/" "$CORPUS/$t" >"$BUILD/$t.log" 2>&1; then
    grep -E '^(Done|#[0-9]+ *DONE)' "$BUILD/$t.log" | tail -1 || tail -1 "$BUILD/$t.log"
  else
    echo "FAIL $t: crash input kept in $BUILD/crashes/$t/"
    tail -40 "$BUILD/$t.log"
    rc=1
  fi
  return $rc
}
JOBS=${AVSLAM_FUZZ_JOBS:-$(nproc)}
pids=()
names=()
for t in $targets; do
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do sleep 1; done
  run_target "$t" >"$BUILD/$t.report" 2>&1 &
  pids+=($!)
  names+=("$t")
done
fail=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || fail=1
  cat "$BUILD/${names[$i]}.report"
done
exit $fail
