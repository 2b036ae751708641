#!/usr/bin/env bash
# Installs every Debian 12 package that radish's build, tests and services need.
# Idempotent: packages already present are left alone. Run as root (or with sudo).
# Usage: deploy/setup.sh [--runtime] [--list]
#   --runtime  only the shared libraries the installed programs load (the
#              Docker runtime stage; tests/deploy checks the list against ldd)
#   --list     print the selected packages, one a line, and install nothing
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git clang-format
  # tests/build: clang's thread-safety analysis (gcc ignores the annotations)
  clang
  # RPC
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  # libraries
  libabsl-dev libspdlog-dev libfmt-dev libflann-dev liblz4-dev libopenmesh-dev
  # glTF input: tinygltf (header-only) and the JSON library it uses
  libtinygltf-dev nlohmann-json3-dev
  # COLLADA, 3MF, FBX, 3DS, .x and DXF input; Draco-compressed glTF
  libassimp-dev libdraco-dev
  libeigen3-dev libpng-dev zlib1g-dev
  # the CLI's --json output and results files
  nlohmann-json3-dev
  # metrics: Prometheus registry and the /metrics HTTP exposer
  prometheus-cpp-dev
  # headless rendering: EGL with Mesa (llvmpipe when there is no GPU)
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libgles-dev
  # tests
  libgtest-dev libgmock-dev
  # TLS tests make their certificates with it
  openssl
  # tests: headless Chromium screenshots the CLI's HTML pages (radish query
  # --html); about 115 MB of .debs (chromium, chromium-common) plus GTK/X libs
  chromium
  # benchmarks only: FAISS HNSW as the peer of tests/bench/index_bench
  libfaiss-dev libblas-dev liblapack-dev libgomp1
  # benchmarks only: the rotated evaluation set (make_rotated.py) and loso_defaults.py
  python3-numpy
  # Python client and its tests (stubs made by protobuf-compiler-grpc's
  # protoc and grpc_python_plugin, above; pip installs it into a venv;
  # descriptors are python3-numpy arrays; python3-mypy checks its types)
  python3 python3-grpcio python3-protobuf python3-venv python3-pip
  python3-setuptools python3-wheel python3-mypy
  # tests/deploy: YAML manifests, `systemd-analyze verify` on the units
  python3-yaml systemd
)

RUNTIME_PACKAGES=(
  libc6 libgcc-s1 libstdc++6 zlib1g
  libabsl20220623 libgrpc++1.51 libgrpc29 libprotobuf32 libc-ares2 libre2-9 libssl3
  libspdlog1.10 libfmt9 liblz4-1 libopenmesh1 libpng16-16
  # assimp (COLLADA, 3MF, FBX, ...) and what it loads
  libassimp5 libdraco7 libminizip1
  libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libcivetweb1
  # EGL through glvnd, and Mesa's drivers it loads at run time (llvmpipe)
  libegl1 libopengl0 libglvnd0 libegl-mesa0 libgl1-mesa-dri
)

list_only=0
for arg in "$@"; do
  case "$arg" in
    --runtime) PACKAGES=("${RUNTIME_PACKAGES[@]}") ;;
    --list) list_only=1 ;;
    *) echo "setup: unknown argument '$arg' (usage: setup.sh [--runtime] [--list])" >&2; exit 2 ;;
  esac
done
if [ "$list_only" -eq 1 ]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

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
