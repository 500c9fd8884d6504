#!/usr/bin/env bash
# Installs the Debian 12 packages pelletcell needs (only those missing), then configures and
# builds. Idempotent: with everything present it installs nothing and rebuilds only what changed.
#   BUILD_DIR   build folder (default: build)
#   BUILD_TYPE  CMake build type (default: Release)
#   JOBS        parallel build jobs (default: nproc)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$here/build}"
build_type="${BUILD_TYPE:-Release}"
jobs="${JOBS:-$(nproc)}"

packages=(
  build-essential cmake pkg-config ccache git
  libeigen3-dev libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev catch2
  libbullet-dev libopencv-dev libpcl-dev libmodbus-dev libboost-dev libsystemd-dev libbenchmark-dev
  libaravis-dev
  systemd
)

missing=()
for pkg in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if ((${#missing[@]})); then
  echo "setup: installing missing packages: ${missing[*]}" >&2
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" >&2
cmake --build "$build_dir" -j "$jobs" >&2
