# Sourced by the benchmark scripts that drive the real services
# (ablate_profile.sh, descriptor_table.sh): a scratch folder removed on exit,
# the background processes stopped on exit, free loopback ports, and
# start_extractor, which sets EX to the extractor's port.
WORK=$(mktemp -d /tmp/radish-bench.XXXXXX)
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

# A free loopback port.
port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

# Waits until the service logging to $1 says it listens.
wait_listening() {
  for _ in $(seq 1 100); do
    grep -q "listening on" "$1" && return 0
    sleep 0.1
  done
  echo "not listening: $1" >&2
  exit 1
}

# Starts radish-extractor from $BUILD on a free port, EX.
start_extractor() {
  EX=$(port)
  "$BUILD/services/extractor/radish-extractor" --listen "127.0.0.1:$EX" --metrics_listen "" >"$WORK/extractor.log" 2>&1 &
  PIDS+=($!)
  wait_listening "$WORK/extractor.log"
}
