#!/usr/bin/env bash
# radish's main job on an embedded default: installs what is missing, builds
# (Release), starts radish-extractor on loopback, and describes a generated
# sample collection through it. Run again, it reuses the build and samples.
# Ctrl-C stops everything cleanly.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${RADISH_BUILD_DIR:-build}
DATA=${RADISH_DATA_DIR:-radish-data}
EXTRACTOR_ADDR=${RADISH_EXTRACTOR:-127.0.0.1:50051}

bash deploy/setup.sh
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target radish radish-extractor

mkdir -p "$DATA"
[ -d "$DATA/samples" ] || python3 deploy/make_samples.py "$DATA/samples"

"$BUILD/services/extractor/radish-extractor" --listen "$EXTRACTOR_ADDR" \
  >"$DATA/extractor.log" 2>&1 &
EXTRACTOR_PID=$!
cleanup() {
  kill -TERM "$EXTRACTOR_PID" 2>/dev/null || true
  wait "$EXTRACTOR_PID" 2>/dev/null || true
}
trap cleanup EXIT INT TERM

# Wait until it serves (the first Describe would fail fast otherwise).
for _ in $(seq 1 50); do
  if ! kill -0 "$EXTRACTOR_PID" 2>/dev/null; then
    echo "radish-extractor failed to start; see $DATA/extractor.log" >&2
    cat "$DATA/extractor.log" >&2
    exit 1
  fi
  grep -q "listening on" "$DATA/extractor.log" && break
  sleep 0.2
done

echo "== describing $(ls "$DATA/samples" | wc -l) sample meshes through radish-extractor at $EXTRACTOR_ADDR"
"$BUILD/clients/radish/radish" describe --extractor "$EXTRACTOR_ADDR" "$DATA"/samples/*.obj
echo "== rendering the 13 views of torus-a into $DATA/views/torus-a"
"$BUILD/clients/radish/radish" render --extractor "$EXTRACTOR_ADDR" \
  "$DATA/samples/torus-a.obj" --out "$DATA/views/torus-a" | tail -n 1
echo "== done (extractor log: $DATA/extractor.log)"
