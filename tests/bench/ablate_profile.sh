#!/usr/bin/env bash
# Ablations around the CLI's default profile, end to end through the real
# services (docs/retrieval.md "The default configuration"): for each line of
# flags, a fresh radish-index, `radish ingest FLAGS meshes/`, then
# `radish eval FLAGS` with the default context and with --context_k 0.
#
#   tests/bench/ablate_profile.sh [BUILD_DIR] [SHAPES_DEV_DIR] < flags.txt
#
# One line of flags per configuration on stdin (an empty line: the default).
# Prints one line per configuration and context: the flags, k, the ingest
# time and the metrics of radish eval --json.
set -euo pipefail
BUILD=${1:-build}
DEV=${2:-../shared/data/shapes-dev}
R="$BUILD/clients/radish/radish"
# shellcheck source=tests/bench/services_common.sh
source "$(dirname "$0")/services_common.sh"
start_extractor
i=0
while IFS= read -r flags; do
  i=$((i + 1))
  IX=$(port)
  "$BUILD/services/index/radish-index" --listen "127.0.0.1:$IX" --data "$WORK/index$i" --metrics_listen "" >"$WORK/index$i.log" 2>&1 &
  pid=$!
  wait_listening "$WORK/index$i.log"
  cli=("$R" --extractor "127.0.0.1:$EX" --index "127.0.0.1:$IX")
  # shellcheck disable=SC2086  # the flags are words
  start=$(date +%s.%N)
  "${cli[@]}" ingest $flags "$DEV/meshes" >"$WORK/ingest$i.log"
  seconds=$(/usr/bin/python3 -c "import time; print('%.1f' % (time.time() - $start))")
  for k in 20 0; do
    # shellcheck disable=SC2086
    metrics=$("${cli[@]}" eval --cla "$DEV/shapes-dev.cla" $flags --context_k "$k" --json |
      /usr/bin/python3 -c 'import json, sys; m = json.load(sys.stdin); print(" ".join("%s %.3f" % (c, m[c]) for c in ["NN", "FT", "ST", "E", "DCG", "AP"]))')
    echo "[$flags] context_k=$k ingest_s=$seconds $metrics"
  done
  kill "$pid"
  wait "$pid" 2>/dev/null || true
done
