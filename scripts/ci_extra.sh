#!/usr/bin/env bash
# CI stages after the Release test run (scripts/test.sh calls this):
#  1. AddressSanitizer + UndefinedBehaviorSanitizer build of the library and
#     tests, and the whole test suite under it (benchmarks excluded: they are
#     timing programs, already run in the Release pass; tests labelled
#     `nosan`, and those listed in tests/sanitizer_exclude.txt, are too slow
#     under the sanitizers and run in the Release pass only);
#  2. libFuzzer targets for every parser, each for a bounded time
#     (scripts/fuzz.sh), when clang is available.
# Each stage prints its wall time ("== time ...") for the CI time budget.
#   AVSLAM_SAN_BUILD_DIR  sanitizer build folder (default build-asan)
#   AVSLAM_SKIP_SAN=1     skip stage 1;  AVSLAM_SKIP_FUZZ=1  skip stage 2
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=$(nproc)
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(pwd)}  # see scripts/setup.sh
SAN_DIR=${AVSLAM_SAN_BUILD_DIR:-build-asan}
stage_start=$SECONDS
stage_done() { echo "== time $1: $((SECONDS - stage_start)) s"; stage_start=$SECONDS; }

if [ "${AVSLAM_SKIP_SAN:-0}" != "1" ]; then
  san_ok=1
  echo "== sanitizer build (ASan + UBSan) in $SAN_DIR"
  # -O1 (the level ASan documents) and -g1 (line tables: enough for the
  # reports' stack traces) compile much faster than RelWithDebInfo's -O2 -g.
  cmake -S . -B "$SAN_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    -DAVSLAM_SANITIZE=ON -DAVSLAM_BUILD_BENCHMARKS=OFF ${AVSLAM_CMAKE_ARGS:-} >/dev/null || san_ok=0
  if [ "$san_ok" = 1 ]; then cmake --build "$SAN_DIR" -j "$JOBS" || san_ok=0; fi
  stage_done "sanitizer build"
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  # tests/sanitizer_exclude.txt -> ^(A|B|...)$ for ctest -E (dots escaped).
  exclude=$(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' -e 's/\./\\./g' tests/sanitizer_exclude.txt | paste -sd '|' -)
  if [ "$san_ok" = 1 ]; then
    ctest --test-dir "$SAN_DIR" -j "$JOBS" --output-on-failure --timeout 1800 -LE "bench|nosan" \
      ${exclude:+-E "^($exclude)\$"} || san_ok=0
  fi
  stage_done "sanitizer tests"
  if [ "$san_ok" != 1 ]; then
    echo "== SANITIZER STAGE FAILED (see the reports above)"
    # AVSLAM_SAN_STRICT=0 reports the failure without failing the run; the
    # default fails it.
    [ "${AVSLAM_SAN_STRICT:-1}" = "0" ] || exit 1
  fi
fi
if [ -f scripts/fuzz.sh ] && [ "${AVSLAM_SKIP_FUZZ:-0}" != "1" ]; then
  echo "== fuzzing"
  bash scripts/fuzz.sh
  stage_done "fuzzing"
fi
