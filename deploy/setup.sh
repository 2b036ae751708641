#!/usr/bin/env bash
# Installs every Debian 12 package that radish's build, tests and services need.
# Idempotent: packages already present are left alone. Run as root (or with sudo).
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git clang-format
  # RPC
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  # libraries
  libabsl-dev libspdlog-dev libfmt-dev libflann-dev liblz4-dev libopenmesh-dev
  libeigen3-dev libpng-dev zlib1g-dev
  # headless rendering: EGL with Mesa (llvmpipe when there is no GPU)
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libgles-dev
  # tests
  libgtest-dev libgmock-dev
  # benchmarks only: FAISS HNSW as the peer of tests/bench/index_bench
  libfaiss-dev libblas-dev liblapack-dev libgomp1
  # Python client and its tests
  python3 python3-grpcio python3-grpc-tools
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
