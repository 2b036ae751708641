#!/usr/bin/env bash
# The descriptor table of docs/retrieval.md, end to end: every descriptor
# through the real services (one radish-index each), `radish eval` of each,
# LightField and ShapeSPH from their matrices, and one PR plot of them all.
#
#   tests/bench/descriptor_table.sh [BUILD_DIR] [SHAPES_DEV_DIR] [OUT.svg]
#
# Prints one line of metrics per descriptor; the results JSON files stay in
# a temporary folder that is removed at the end.
set -euo pipefail
BUILD=${1:-build}
DEV=${2:-../shared/data/shapes-dev}
SVG=${3:-docs/figures/pr-descriptors.svg}
R="$BUILD/clients/radish/radish"
# shellcheck source=tests/bench/services_common.sh
source "$(dirname "$0")/services_common.sh"
line() { /usr/bin/python3 -c 'import json, sys; m = json.load(open(sys.argv[1])); print("%-26s" % m["label"], " ".join("%s %.3f" % (c, m[c]) for c in ["NN", "FT", "ST", "E", "DCG", "AP"]))' "$1"; }
start_extractor
JSONS=()
i=0
# run INGEST_FLAGS "LABEL|EVAL_FLAGS"...: one index, ingested once, evaluated per spec.
run() {
  i=$((i + 1))
  local ix pid
  ix=$(port)
  "$BUILD/services/index/radish-index" --listen "127.0.0.1:$ix" --data "$WORK/index$i" --metrics_listen "" >"$WORK/index$i.log" 2>&1 &
  pid=$!
  wait_listening "$WORK/index$i.log"
  # shellcheck disable=SC2086  # the flags are words
  "$R" --extractor "127.0.0.1:$EX" --index "127.0.0.1:$ix" ingest $1 "$DEV/meshes" >"$WORK/ingest$i.log"
  shift
  for spec in "$@"; do
    local label=${spec%%|*} flags=${spec#*|} json="$WORK/$i-${#JSONS[@]}.json"
    # shellcheck disable=SC2086
    "$R" --index "127.0.0.1:$ix" eval --cla "$DEV/shapes-dev.cla" $flags --label "$label" --out "$json" --json >/dev/null
    JSONS+=("$json")
    line "$json"
  done
  kill "$pid"
  wait "$pid" 2>/dev/null || true
}
run "" "radish defaults|" "local (defaults' index)|--descriptor local" "global (defaults' index)|--descriptor global"
run "--profile paper" "hybrid paper-exact|--profile paper"
run "--descriptor d2" "D2|--descriptor d2 --context_k 0"
run "--descriptor shell" "SHELL|--descriptor shell --context_k 0"
run "--descriptor sector" "SECTOR|--descriptor sector --context_k 0"
run "--descriptor spider" "SPIDER|--descriptor spider --context_k 0"
run "--descriptor spider --align cpca" "SPIDER cpca|--descriptor spider --align cpca --context_k 0"
for b in "lightfield-v1.8|LightField v1.8" "shapesph|ShapeSPH"; do
  json="$WORK/${b%%|*}.json"
  "$R" eval --cla "$DEV/shapes-dev.cla" --models "$DEV/models.txt" --from_matrix "$DEV/baselines/${b%%|*}.f32" --label "${b#*|}" --out "$json" --json >/dev/null
  JSONS+=("$json")
  line "$json"
done
"$R" plot "${JSONS[@]}" --out "$SVG"
