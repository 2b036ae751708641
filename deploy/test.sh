#!/usr/bin/env bash
# Builds radish (Release) and runs the whole test suite under CTest.
# Usage: deploy/test.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-build}
JOBS=$(nproc 2>/dev/null || echo 2)
# RADISH_CMAKE_ARGS: more configure options, e.g. -DRADISH_WERROR=ON (CI).
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${RADISH_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
