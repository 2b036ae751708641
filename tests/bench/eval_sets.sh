#!/usr/bin/env bash
# radish against LightField v1.8 and ShapeSPH on the three evaluation sets of
# ../shared/data (shapes-dev, shapes-dev-rotated, shapes-dev2), end to end
# through the real services: per set a fresh radish-index, `radish ingest`
# of the meshes with the CLI's defaults, `radish eval`, and the two
# baselines' matrices scored by the same `radish eval`. Prints one markdown
# table and writes one PR plot (three curves) per set.
#
#   tests/bench/eval_sets.sh [--out DIR] [--sets dev,rotated,dev2] [--json] ...
#
# --help lists every flag.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=/tmp/radish-eval-sets
SETS=dev,rotated,dev2
BUILD="$ROOT/build"
SHARED="$ROOT/../shared"
KEEP=0
JSON=0
INGEST_ARGS=""
EVAL_ARGS=""

usage() {
  cat <<EOF
usage: tests/bench/eval_sets.sh [flags]

radish (the CLI's defaults), LightField v1.8 and ShapeSPH on the evaluation
sets, all scored by \`radish eval\`; one markdown table on stdout, one PR plot
per set in the output folder.

  --out DIR          results, plots and the rotated meshes' cache
                     (default /tmp/radish-eval-sets)
  --sets LIST        comma-separated subset of dev,rotated,dev2 (default all)
  --build DIR        the build folder with the binaries (default $ROOT/build)
  --shared DIR       the folder holding data/ (default $ROOT/../shared)
  --keep             keep each set's index data folder (DIR/index-SET)
  --json             also print one JSON object with every number, last line
  --ingest_args STR  extra flags for every \`radish ingest\`, split on spaces
  --eval_args STR    extra flags for radish's \`radish eval\` (not the
                     baselines', whose matrices are fixed), split on spaces;
                     eval reads the profile ingest gave the index, so only
                     ranking flags (--weight_local, --context_k) go here
  --help             this text

example: tests/bench/eval_sets.sh --sets dev --ingest_args "--grid 3" --eval_args "--context_k 0"
EOF
}

die() {
  echo "eval_sets.sh: $*" >&2
  exit 1
}
# Progress on stderr, so that with --json the JSON is stdout's last line.
say() { echo "eval_sets.sh: $*" >&2; }

while [ $# -gt 0 ]; do
  case $1 in
    --out | --sets | --build | --shared | --ingest_args | --eval_args)
      [ $# -ge 2 ] || die "$1 needs a value (--help)"
      case $1 in
        --out) OUT=$2 ;;
        --sets) SETS=$2 ;;
        --build) BUILD=$2 ;;
        --shared) SHARED=$2 ;;
        --ingest_args) INGEST_ARGS=$2 ;;
        --eval_args) EVAL_ARGS=$2 ;;
      esac
      shift 2
      ;;
    --out=* | --sets=* | --build=* | --shared=* | --ingest_args=* | --eval_args=*)
      # Re-parsed as two words by the branch above.
      set -- "${1%%=*}" "${1#*=}" "${@:2}"
      ;;
    --keep) KEEP=1 && shift ;;
    --json) JSON=1 && shift ;;
    -h | --help) usage && exit 0 ;;
    *) echo "eval_sets.sh: unknown argument '$1'" >&2 && usage >&2 && exit 2 ;;
  esac
done

# Word-split without glob expansion: the strings are flags, not patterns.
read -r -a INGEST_FLAGS <<<"$INGEST_ARGS"
read -r -a EVAL_FLAGS <<<"$EVAL_ARGS"

R="$BUILD/clients/radish/radish"
for bin in "$R" "$BUILD/services/extractor/radish-extractor" "$BUILD/services/index/radish-index"; do
  [ -x "$bin" ] || die "missing binary $bin: build first (deploy/test.sh or cmake --build build), or pass --build DIR"
done
DATA="$SHARED/data"
[ -d "$DATA" ] || die "no evaluation data at $DATA (shapes-dev, shapes-dev-rotated, shapes-dev2 live there); pass --shared DIR"
DATA=$(cd "$DATA" && pwd)  # absolute, for the messages and the report

# Short name -> data folder; its class file is FOLDER.cla.
declare -A FOLDER=([dev]=shapes-dev [rotated]=shapes-dev-rotated [dev2]=shapes-dev2)
IFS=, read -r -a SET_LIST <<<"$SETS"
[ ${#SET_LIST[@]} -gt 0 ] || die "--sets is empty"
declare -A SEEN=()
for s in "${SET_LIST[@]}"; do
  [ -z "${SEEN[$s]:-}" ] || die "set '$s' named twice in --sets"
  SEEN[$s]=1
  [ -n "${FOLDER[$s]:-}" ] || die "unknown set '$s' in --sets (known: dev, rotated, dev2)"
  d="$DATA/${FOLDER[$s]}"
  for f in "$d/${FOLDER[$s]}.cla" "$d/models.txt" "$d/baselines/lightfield-v1.8.f32" "$d/baselines/shapesph.f32" "$d/baselines/metrics.json"; do
    [ -f "$f" ] || die "set $s: missing $f"
  done
  if [ "$s" = rotated ]; then
    [ -f "$d/make_rotated.py" ] || die "set rotated: missing $d/make_rotated.py"
    [ -d "$DATA/shapes-dev/meshes" ] || die "set rotated: its meshes are made from $DATA/shapes-dev/meshes, which is missing"
  else
    [ -d "$d/meshes" ] || die "set $s: missing $d/meshes"
  fi
done
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# shellcheck source=tests/bench/services_common.sh
source "$(dirname "$0")/services_common.sh"

# The rotated meshes are not stored: made once into OUT and reused while they
# are complete. Checked against the README's digests, since another numpy may
# draw other rotations than the baselines were computed on.
ROTATED_OK=true
rotated_meshes() {
  local d="$DATA/shapes-dev-rotated" cache="$OUT/meshes/shapes-dev-rotated"
  local n=0
  [ -d "$cache" ] && n=$(find "$cache" -maxdepth 1 -name '*.obj' | wc -l)
  if [ ! -f "$cache/rotations.tsv" ] || [ "$n" -ne 300 ]; then
    say "rotated: making the meshes into $cache"
    /usr/bin/python3 -c 'import numpy' 2>/dev/null || die "set rotated: make_rotated.py needs numpy (apt-get install python3-numpy)"
    # A partial folder never counts as the cache: made aside, then renamed.
    rm -rf "$cache.partial" "$cache"
    mkdir -p "$(dirname "$cache")"
    /usr/bin/python3 "$d/make_rotated.py" "$DATA/shapes-dev/meshes" "$cache.partial" >&2
    mv "$cache.partial" "$cache"
  fi
  local digest
  digest=$(cd "$cache" && LC_ALL=C md5sum -- *.obj | md5sum | cut -d' ' -f1)
  if [ "$digest" != 6331d10224a311cdd83212cc8263880d ] || ! cmp -s "$cache/rotations.tsv" "$d/rotations.tsv"; then
    ROTATED_OK=false
    say "WARNING: the rotated meshes in $cache differ from those the baselines were computed on" \
      "(md5 $digest, want 6331d10224a311cdd83212cc8263880d; rotations.tsv vs $d/rotations.tsv); radish and the baselines see different meshes"
  fi
  MESHES=$cache
}

start_extractor
say "radish-extractor on 127.0.0.1:$EX"
RESULTS=()  # set:method:json, for the report
TIMES=()    # set:seconds:meshes
for s in "${SET_LIST[@]}"; do
  name=${FOLDER[$s]}
  d="$DATA/$name"
  sd="$OUT/$name"
  mkdir -p "$sd"
  if [ "$s" = rotated ]; then rotated_meshes; else MESHES="$d/meshes"; fi
  data="$WORK/index-$s"
  if [ "$KEEP" = 1 ]; then
    data="$OUT/index-$s"
    rm -rf "$data"  # always a fresh index: ingest must not skip stored ids
  fi
  ix=$(port)
  "$BUILD/services/index/radish-index" --listen "127.0.0.1:$ix" --data "$data" --metrics_listen "" >"$sd/index.log" 2>&1 &
  ix_pid=$!
  PIDS+=("$ix_pid")  # stopped by services_common's cleanup if we fail
  wait_listening "$sd/index.log"
  cli=("$R" --extractor "127.0.0.1:$EX" --index "127.0.0.1:$ix")

  # The files radish ingest takes: by extension, in every subfolder.
  meshes=$(find "$MESHES" -type f \( -iname '*.off' -o -iname '*.obj' -o -iname '*.ply' -o -iname '*.stl' \) | wc -l)
  say "$name: ingesting $meshes meshes from $MESHES"
  start=$(date +%s.%N)
  if ! "${cli[@]}" ingest "${INGEST_FLAGS[@]}" "$MESHES" >"$sd/ingest.log" 2>&1; then
    tail -n 20 "$sd/ingest.log" >&2
    die "$name: radish ingest failed (log: $sd/ingest.log)"
  fi
  secs=$(/usr/bin/python3 -c "import time; print('%.1f' % (time.time() - $start))")
  TIMES+=("$name:$secs:$meshes")
  say "$name: ingest ${secs} s"

  if ! "${cli[@]}" eval --cla "$d/$name.cla" --models "$d/models.txt" "${EVAL_FLAGS[@]}" \
    --label radish --out "$sd/radish.json" >"$sd/eval-radish.log" 2>&1; then
    cat "$sd/eval-radish.log" >&2
    die "$name: radish eval failed"
  fi
  RESULTS+=("$name:radish:$sd/radish.json")
  for b in "lightfield-v1.8|LightField v1.8" "shapesph|ShapeSPH"; do
    id=${b%%|*}
    if ! "$R" eval --cla "$d/$name.cla" --models "$d/models.txt" --from_matrix "$d/baselines/$id.f32" \
      --label "${b#*|}" --out "$sd/$id.json" >"$sd/eval-$id.log" 2>&1; then
      cat "$sd/eval-$id.log" >&2
      die "$name: radish eval --from_matrix $id.f32 failed"
    fi
    RESULTS+=("$name:$id:$sd/$id.json")
  done
  "$R" plot "$sd/radish.json" "$sd/lightfield-v1.8.json" "$sd/shapesph.json" --out "$sd/pr.svg" >/dev/null
  kill "$ix_pid"
  wait "$ix_pid" 2>/dev/null || true
  [ "$KEEP" = 0 ] || say "$name: index data kept in $data"
done

# The report: the table, the DCG margins, the ingest times, and a check that
# each baseline row equals the set's baselines/metrics.json (the independent
# evaluator) to 3 decimals.
/usr/bin/python3 - "$OUT" "$DATA" "$JSON" "$ROTATED_OK" "$INGEST_ARGS" "$EVAL_ARGS" "${#RESULTS[@]}" "${RESULTS[@]}" "${TIMES[@]}" <<'EOF'
import json, sys

out, data, want_json, rotated_ok, ingest_args, eval_args, n = sys.argv[1:8]
rest = sys.argv[8:]
results, times = rest[:int(n)], rest[int(n):]
KEYS = ["NN", "FT", "ST", "E", "DCG", "AP"]
NAMES = {"radish": "radish", "lightfield-v1.8": "LightField v1.8", "shapesph": "ShapeSPH"}
sets, rows = [], {}
for r in results:
    name, method, path = r.split(":", 2)
    if name not in sets:
        sets.append(name)
    rows[name, method] = json.load(open(path))

flags = " ".join(x for x in [ingest_args and "ingest " + ingest_args, eval_args and "eval " + eval_args] if x)
print("radish: " + (flags if flags else "the CLI's defaults (no flags)"))
print()
print("| set | method | NN | FT | ST | E | DCG | AP |")
print("|---|---|---|---|---|---|---|---|")
for s in sets:
    for m in NAMES:
        print("| %s | %s | %s |" % (s, NAMES[m], " | ".join("%.3f" % rows[s, m][k] for k in KEYS)))

print()
print("| set | radish DCG | LightField DCG | radish - LightField |")
print("|---|---|---|---|")
for s in sets:
    a, b = rows[s, "radish"]["DCG"], rows[s, "lightfield-v1.8"]["DCG"]
    print("| %s | %.3f | %.3f | %+.3f |" % (s, a, b, a - b))
mean_r = sum(rows[s, "radish"]["DCG"] for s in sets) / len(sets)
mean_l = sum(rows[s, "lightfield-v1.8"]["DCG"] for s in sets) / len(sets)
print("| mean of %d | %.3f | %.3f | %+.3f |" % (len(sets), mean_r, mean_l, mean_r - mean_l))

ingest = {}
for t in times:
    name, secs, meshes = t.rsplit(":", 2)
    ingest[name] = {"seconds": float(secs), "meshes": int(meshes)}
print()
print("ingest wall time: " + ", ".join("%s %.1f s (%d meshes)" % (s, ingest[s]["seconds"], ingest[s]["meshes"]) for s in sets))

# The baselines' rows against the independent evaluator's numbers.
check, bad = {}, []
for s in sets:
    ref = json.load(open("%s/%s/baselines/metrics.json" % (data, s)))
    for m in ("lightfield-v1.8", "shapesph"):
        diff = max(abs(rows[s, m][k] - ref[m][k]) for k in KEYS)
        check["%s/%s" % (s, m)] = diff
        if any("%.3f" % rows[s, m][k] != "%.3f" % ref[m][k] for k in KEYS):
            bad.append("%s %s (largest difference %.2g)" % (s, m, diff))
if bad:
    print("WARNING: differs from baselines/metrics.json at 3 decimals: " + "; ".join(bad))
else:
    print("baseline rows = baselines/metrics.json to 3 decimals (largest difference %.1g)" % max(check.values()))
if rotated_ok != "true":
    print("WARNING: the rotated meshes are not those the rotated baselines were computed on (see stderr)")
print("plots: " + ", ".join("%s/%s/pr.svg" % (out, s) for s in sets))

if want_json == "1":
    print(json.dumps({
        "ingest_args": ingest_args, "eval_args": eval_args,
        "sets": {s: {"ingest_s": ingest[s]["seconds"], "meshes": ingest[s]["meshes"],
                     "plot": "%s/%s/pr.svg" % (out, s),
                     **{m: {k: rows[s, m][k] for k in KEYS + ["queries", "models"]} for m in NAMES},
                     "dcg_radish_minus_lightfield": rows[s, "radish"]["DCG"] - rows[s, "lightfield-v1.8"]["DCG"]}
                 for s in sets},
        "mean_dcg": {"radish": mean_r, "lightfield-v1.8": mean_l, "radish_minus_lightfield": mean_r - mean_l},
        "baseline_check": {"max_abs_diff": check, "ok": not bad},
        "rotated_meshes_verified": rotated_ok == "true" if "shapes-dev-rotated" in sets else None,
    }))
EOF
