#!/usr/bin/env bash
# Installs hxdem's build dependencies (Debian 12 packages) and builds it.
# Usage: scripts/setup.sh [BUILD_DIR]   (default: build)
# Safe to run again: installs only what is missing, rebuilds incrementally.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}

packages=(build-essential cmake pkg-config libeigen3-dev libgrpc++-dev protobuf-compiler-grpc
          libprotobuf-dev protobuf-compiler libsqlite3-dev libhdf5-dev libgtest-dev
          openssl)  # openssl: the TLS tests make a CA at test time
# The Python package python/hxdem (`hxdem report`, hxdem.load, hxdem.Client)
# and its pytest suites. Chromium (Debian `chromium`, large) is optional: the
# report's headless-browser test runs where it is installed and skips otherwise.
packages+=(python3 python3-numpy python3-h5py python3-matplotlib python3-grpcio python3-protobuf
           python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "hxdem setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    sudo=sudo
  else
    sudo=
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
