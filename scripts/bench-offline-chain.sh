#!/usr/bin/env bash
# The offline chain as an operator runs it on a recorded performance: `hullcap key S`, `hullcap carve
# S`, `hullcap track S --template T` one after another with their default options (meshes, previews,
# the comparison with ground truth where the session has it), each frame computed. Prints per stage
# and for the chain the wall time, the CPU time of every thread (user + system) and frames/s, for one
# build or two side by side: rounds alternate old, new, old, new, ... on fresh copies of the session,
# so both see the same machine load. The chain's frames/s counts the whole commands (the keyer
# models built once per session included); "per frame" leaves out each command's fixed start-up,
# measured as the same command over the session's first frame only (--count 1). Then the same work as
# one command, `hullcap batch S --stages key,carve,track --template T` (the stages chained frame by
# frame in memory), timed the same way, side by side with the three commands.
#
#   bash scripts/bench-offline-chain.sh SESSION TEMPLATE HULLCAP [OTHER_HULLCAP]
#
# SESSION: a performance session with frames/ (and clean_plate/), e.g. sessions/performance of
# `hullcap demo --out D --frames 60 --no-report --live-seconds 0`; it is only read (copied to the
# work folder). TEMPLATE: its performer's template.json (D/sessions/scan/template/template.json).
# Environment: ROUNDS (default 2), WORK (default a temporary folder, removed at the end unless KEEP=1).
set -euo pipefail
if [ $# -lt 3 ] || [ $# -gt 4 ]; then
  echo "usage: $0 SESSION TEMPLATE HULLCAP [OTHER_HULLCAP]" >&2
  exit 2
fi
SESSION=$(realpath "$1")
TEMPLATE=$(realpath "$2")
BUILDS=("$(realpath "$3")")
[ $# -eq 4 ] && BUILDS+=("$(realpath "$4")")
ROUNDS=${ROUNDS:-2}
WORK=${WORK:-$(mktemp -d /tmp/bench-offline-chain.XXXXXX)}
mkdir -p "$WORK"
for hc in "${BUILDS[@]}"; do
  [ -x "$hc" ] || { echo "$hc is not an executable hullcap program" >&2; exit 2; }
done
[ -d "$SESSION/frames" ] || { echo "$SESSION has no frames/ folder" >&2; exit 2; }
FRAMES=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['frame_count'])" "$SESSION/session.json")

# A fresh copy of the session's inputs (no silhouettes, hulls or tracking of an earlier run).
fresh() {
  rm -rf "$1"
  mkdir -p "$1"
  for x in frames clean_plate ground_truth rig.json session.json; do
    [ -e "$SESSION/$x" ] && cp -a "$SESSION/$x" "$1/"
  done
}

# timed BUILD_INDEX LABEL STAGE LOG COMMAND...: runs it, appends "build label stage wall cpu".
timed() {
  local b=$1 label=$2 stage=$3 log=$4
  shift 4
  /usr/bin/time -f "%e %U %S" -o "$WORK/time.txt" "$@" > "$log" 2>&1 || {
    echo "$* failed (output in $log)" >&2
    exit 2
  }
  read -r wall user sys < <(tail -n 1 "$WORK/time.txt")
  echo "$b $label $stage $wall $(python3 -c "print(float('$user') + float('$sys'))")" >> "$WORK/results.txt"
}

# run_batch BUILD_INDEX LABEL SESSION_COPY EXTRA...: the chained batch; appends a "batch" line.
run_batch() {
  local b=$1 label=$2 s=$3
  shift 3
  timed "$b" "$label" batch "$WORK/$label-batch.log" "${BUILDS[$b]}" batch "$s" --stages key,carve,track \
    --template "$TEMPLATE" --quiet "$@"
}

# run BUILD_INDEX LABEL SESSION_COPY EXTRA...: the three commands; appends "label stage wall cpu" lines.
run_chain() {
  local b=$1 label=$2 s=$3
  shift 3
  local hc=${BUILDS[$b]}
  for stage in key carve track; do
    local args
    case $stage in
      key) args=(key "$s" --quiet) ;;
      carve) args=(carve "$s") ;;
      track) args=(track "$s" --template "$TEMPLATE" --quiet) ;;
    esac
    timed "$b" "$label" "$stage" "$WORK/$label-$stage.log" "$hc" "${args[@]}" "$@"
  done
}

: > "$WORK/results.txt"
echo "offline chain over $FRAMES frames of $SESSION, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) at the start"
for r in $(seq 1 "$ROUNDS"); do
  for b in "${!BUILDS[@]}"; do
    fresh "$WORK/s"
    run_chain "$b" "all" "$WORK/s"
    fresh "$WORK/s"
    run_chain "$b" "one" "$WORK/s" --count 1
    fresh "$WORK/s"
    run_batch "$b" "all" "$WORK/s"
    fresh "$WORK/s"
    run_batch "$b" "one" "$WORK/s" --key-count 1 --carve-count 1 --track-count 1
  done
done
echo "load $(cut -d' ' -f1-3 /proc/loadavg) at the end"
python3 - "$WORK/results.txt" "$FRAMES" "${BUILDS[@]}" <<'PY'
import statistics, sys
path, frames, builds = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
rows = [l.split() for l in open(path)]
def med(b, label, stage, col):
    v = [float(r[col]) for r in rows if r[0] == str(b) and r[1] == label and r[2] == stage]
    return statistics.median(v)
print(f"{'':28s} {'wall s':>8s} {'cpu s':>8s} {'frames/s':>9s} {'per frame: wall ms':>19s} {'cpu ms':>8s}")
for b, hc in enumerate(builds):
    print(f"{hc}  (median of {sum(1 for r in rows if r[0] == str(b) and r[1] == 'all' and r[2] == 'key')} rounds)")
    tw = tc = ow = oc = 0.0
    for stage in ("key", "carve", "track"):
        w, c = med(b, "all", stage, 3), med(b, "all", stage, 4)
        w1, c1 = med(b, "one", stage, 3), med(b, "one", stage, 4)
        tw, tc, ow, oc = tw + w, tc + c, ow + w1, oc + c1
        pw, pc = (w - w1) / max(frames - 1, 1), (c - c1) / max(frames - 1, 1)
        print(f"  {stage:26s} {w:8.2f} {c:8.2f} {frames / w:9.2f} {1000 * pw:19.1f} {1000 * pc:8.1f}")
    pw, pc = (tw - ow) / max(frames - 1, 1), (tc - oc) / max(frames - 1, 1)
    print(f"  {'chain':26s} {tw:8.2f} {tc:8.2f} {frames / tw:9.2f} {1000 * pw:19.1f} {1000 * pc:8.1f}"
          f"   (start-up of the 3 commands: {ow:.2f} s wall, {oc:.2f} s cpu)")
    bw, bc = med(b, "all", "batch", 3), med(b, "all", "batch", 4)
    bw1, bc1 = med(b, "one", "batch", 3), med(b, "one", "batch", 4)
    pw, pc = (bw - bw1) / max(frames - 1, 1), (bc - bc1) / max(frames - 1, 1)
    print(f"  {'batch key,carve,track':26s} {bw:8.2f} {bc:8.2f} {frames / bw:9.2f} {1000 * pw:19.1f} {1000 * pc:8.1f}"
          f"   (start-up: {bw1:.2f} s wall, {bc1:.2f} s cpu; chained batch / 3 commands: wall {bw / tw:.2f}, "
          f"frames/s {tw / bw:.2f}x)")
PY
[ "${KEEP:-0}" = 1 ] || rm -rf "$WORK"
