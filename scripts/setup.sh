#!/usr/bin/env bash
# Installs the Debian 12 packages facetrack needs (when missing), then
# configures and builds a Release build in build/, executables in build/bin/.
# Idempotent: a second run with nothing changed takes a few seconds.
#   scripts/setup.sh            # build type Release
#   BUILD_TYPE=Debug BUILD_DIR=build-debug scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

# The one list of packages (Debian 12 names).
PACKAGES=(
  cmake g++ make pkg-config
  libopencv-dev opencv-data   # OpenCV 4.6 and its Haar cascades
  libeigen3-dev               # Eigen 3.4
  libceres-dev                # Ceres Solver 2.1
  libgoogle-glog-dev          # glog 0.6
  libgflags-dev               # gflags 2.2
  catch2                      # Catch2 2.13
  libdlib-dev libdlib-data    # dlib 19.24 and its 68-point model: the landmark placement (FACETRACK_WITH_DLIB)
  clang libclang-rt-14-dev    # the fuzz targets (scripts/fuzz.sh): libFuzzer and clang's sanitizers
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

BUILD_DIR=${BUILD_DIR:-build}
BUILD_TYPE=${BUILD_TYPE:-Release}
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ] || [ ! -f "$BUILD_DIR/Makefile" ]; then  # also after a configure that failed
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" ${CMAKE_ARGS:-} >/dev/null
fi
# The build log goes to a file; on failure its end is shown.
if ! cmake --build "$BUILD_DIR" -j "$(nproc)" >"$BUILD_DIR/build.log" 2>&1; then
  grep -E -B2 -A8 'error|Error' "$BUILD_DIR/build.log" | head -80 >&2
  echo "setup: the build failed; the whole log is $BUILD_DIR/build.log" >&2
  exit 1
fi
echo "setup: built $BUILD_DIR/bin: $(ls "$BUILD_DIR/bin" | tr '\n' ' ')"
