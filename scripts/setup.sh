#!/usr/bin/env bash
# Installs the Debian 12 packages avslam needs (skipping those present), then
# configures and builds avslam in Release. Idempotent; runs as root without a
# terminal. Usage: scripts/setup.sh [--no-build] [--build-dir DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${AVSLAM_BUILD_DIR:-build}
DO_BUILD=1
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) DO_BUILD=0 ;;
    --build-dir) BUILD_DIR=$2; shift ;;
    *) echo "setup.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
  shift
done

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libceres-dev libsuitesparse-dev libgoogle-glog-dev
  libopencv-dev ccache
  libpcl-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libbz2-dev zlib1g-dev clang libclang-rt-14-dev
  libopenblas0-serial
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ "$DO_BUILD" -eq 1 ]; then
  JOBS=$(nproc)
  # ccache (when installed) hashes paths relative to the checkout, so clones
  # in other folders share one cache.
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(pwd)}
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${AVSLAM_CMAKE_ARGS:-} >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
fi
