#!/usr/bin/env bash
# radish's main job on an embedded default: installs what is missing, builds
# (Release), starts radish-extractor and radish-index on loopback with the
# data directory ./radish-data, ingests a sample collection that it generates
# (15 meshes in 5 shape classes), and streams the answer to "which stored
# models look like this one?". Run again, it reuses the build and the data
# (ingest skips what is stored). On a terminal the services then keep
# running until Ctrl-C, which stops everything cleanly.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${RADISH_BUILD_DIR:-build}
DATA=${RADISH_DATA_DIR:-radish-data}
EXTRACTOR_ADDR=${RADISH_EXTRACTOR:-127.0.0.1:50051}
INDEX_ADDR=${RADISH_INDEX:-127.0.0.1:50052}

bash deploy/setup.sh
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target radish radish-extractor radish-index

mkdir -p "$DATA"
[ -d "$DATA/samples" ] || /usr/bin/python3 deploy/make_samples.py "$DATA/samples"

PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'echo; echo "stopping"; exit 130' INT TERM

start() {  # NAME LOG ARGS...: starts a service and waits until it listens
  local name=$1 log=$2
  shift 2
  "$@" >"$log" 2>&1 &
  local pid=$!
  PIDS+=("$pid")
  for _ in $(seq 1 100); do
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "$name failed to start; its log ($log):" >&2
      cat "$log" >&2
      exit 1
    fi
    grep -q "listening on" "$log" && return 0
    sleep 0.1
  done
  echo "$name did not start listening; see $log" >&2
  exit 1
}

start radish-extractor "$DATA/extractor.log" \
  "$BUILD/services/extractor/radish-extractor" --listen "$EXTRACTOR_ADDR"
start radish-index "$DATA/index.log" \
  "$BUILD/services/index/radish-index" --listen "$INDEX_ADDR" --data "$DATA/index"

RADISH=("$BUILD/clients/radish/radish" --extractor "$EXTRACTOR_ADDR" --index "$INDEX_ADDR")
echo "== ingesting $DATA/samples"
"${RADISH[@]}" ingest "$DATA/samples"
echo "== which stored models look like torus-a.obj? (streamed as they arrive)"
"${RADISH[@]}" query "$DATA/samples/torus-a.obj" -k 5
echo "== the index"
"${RADISH[@]}" stats
if [ -t 0 ] && [ -t 1 ]; then
  # On a terminal the stack stays up to be tried; Ctrl-C stops it cleanly.
  echo "== radish is running: extractor $EXTRACTOR_ADDR, index $INDEX_ADDR (data in $DATA/index)"
  echo "   try: ${RADISH[*]} query $DATA/samples/cone-a.obj -k 5"
  echo "   Ctrl-C stops both services."
  wait
else
  echo "== done; logs in $DATA/*.log (services stop now)"
fi
