#!/usr/bin/env bash
# Installs what ubsrl needs on Debian 12 and builds it into build/.
# Idempotent: packages already present are not fetched again, and an existing build/ is
# reused (Ninja rebuilds only what changed). Needs root for the package step.
#
#   deploy/setup.sh                 # install + configure + build (native code, Release)
#   UBSRL_PORTABLE=1 deploy/setup.sh  # x86-64-v3 code, for images that move between hosts
#   UBSRL_SKIP_BUILD=1 deploy/setup.sh  # packages only
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libode-dev libboost-dev libprotobuf-dev protobuf-compiler
  libgrpc++-dev protobuf-compiler-grpc libabsl-dev catch2 libdnnl-dev ocl-icd-opencl-dev
  libcli11-dev libbenchmark-dev zlib1g-dev libspdlog-dev
  python3-grpcio python3-protobuf openssl iproute2
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: these Debian packages are missing and installing them needs root: ${missing[*]}" >&2
    echo "setup: run 'sudo $0' once, or install them with apt-get." >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

[ "${UBSRL_SKIP_BUILD:-0}" = 1 ] && exit 0

build="${UBSRL_BUILD_DIR:-$here/build}"
native=ON
[ "${UBSRL_PORTABLE:-0}" = 1 ] && native=OFF
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DUBSRL_NATIVE="$native" >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
