#!/usr/bin/env bash
# Runs the reference jobs with two hullcap programs and compares everything they wrote: the outputs
# of a change that must not alter results must be byte-identical, timing fields aside
# (scripts/compare-outputs.py says which fields those are).
#
#   bash scripts/compare-runs.sh OLD_HULLCAP NEW_HULLCAP [WORK, default /tmp/hullcap-compare-runs]
#
# Reference jobs, each run exactly the same way with both programs:
#   1. `hullcap demo` with its default options (WORK/<old|new>/demo);
#   2. a second studio day (WORK/<old|new>/sessions) that runs the per-stage commands: a scan and a
#      short performance of another performer (height, build, body seed, clothing, noise seed, hard
#      shadows) and motion (squat_lift), `key`, `carve`, `scan`, `track`, `export` (every format, the
#      filtered copies; Mixamo names, A-pose rest), `report`, `export-video`, and `batch --stages
#      key,carve,track` over a copy of the same simulated performance.
# The outputs are written to WORK/old and WORK/new and compared; each command's console output goes
# to WORK/old.logs and WORK/new.logs, which are not compared (progress lines depend on speed).
# HULLCAP_COMPARE_JOBS="demo sessions" (the default) chooses the jobs, e.g. "sessions" for a quick check.
# The demo records in real time through the simulated cameras; a run whose recording missed frames
# (a loaded machine) is repeated, up to HULLCAP_COMPARE_DEMO_ATTEMPTS (default 3) times.
# Exit status: 0 when the outputs match, 1 when they differ, 2 when a job failed.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 OLD_HULLCAP NEW_HULLCAP [WORK]" >&2
  exit 2
fi
HERE="$(cd "$(dirname "$0")" && pwd)"
OLD=$(realpath "$1")
NEW=$(realpath "$2")
WORK=${3:-/tmp/hullcap-compare-runs}
JOBS=${HULLCAP_COMPARE_JOBS:-demo sessions}
for hc in "$OLD" "$NEW"; do
  if [ ! -x "$hc" ]; then
    echo "$hc is not an executable hullcap program" >&2
    exit 2
  fi
done
mkdir -p "$WORK"
WORK=$(realpath "$WORK")

DEMO_ATTEMPTS=${HULLCAP_COMPARE_DEMO_ATTEMPTS:-3}

now() { date +%s.%N; }

# recording_losses RUN: the sessions of a demo run that miss camera frames (empty when none do).
recording_losses() {
  python3 - "$1" <<'PY'
import glob, json, os, sys
lost = []
for path in sorted(glob.glob(os.path.join(sys.argv[1], "sessions", "*", "session.json"))):
    with open(path) as f:
        capture = json.load(f).get("capture", {})
    if capture.get("frames_missing", 0):
        lost.append(f"{os.path.basename(os.path.dirname(path))}: {capture['frames_missing']} camera frames missing")
print("; ".join(lost))
PY
}
elapsed() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$1" "$2"; }

# step LOGDIR NAME COMMAND...: runs one job step, its console output into LOGDIR/NAME.log.
step() {
  local logs=$1 name=$2
  shift 2
  local t0 t1
  t0=$(now)
  if ! "$@" > "$logs/$name.log" 2>&1; then
    echo "  $name failed: $* (output in $logs/$name.log)" >&2
    tail -n 20 "$logs/$name.log" >&2
    exit 2
  fi
  t1=$(now)
  printf '  %-22s %6s s\n' "$name" "$(elapsed "$t0" "$t1")"
}

# run_jobs HULLCAP OUT: every reference job with one program.
run_jobs() {
  local hc=$1 out=$2 logs=$2.logs
  rm -rf "$out" "$logs"
  mkdir -p "$out" "$logs"
  if [[ " $JOBS " == *" demo "* ]]; then
    # The demo records through the simulated cameras in real time: on a loaded machine the recorder
    # can miss framesets, and a run that lost frames is not comparable. Such a run is repeated.
    local attempt=1
    while true; do
      step "$logs" demo "$hc" demo --out "$out/demo"
      local lost
      lost=$(recording_losses "$out/demo")
      [ -z "$lost" ] && break
      if [ "$attempt" -ge "$DEMO_ATTEMPTS" ]; then
        echo "  the demo's recordings lost frames in $attempt runs ($lost): the machine is too loaded for the" \
          "real-time recording; nothing compared" >&2
        exit 2
      fi
      echo "  the demo's recordings lost frames ($lost), machine load $(cut -d' ' -f1 /proc/loadavg): running it again"
      attempt=$((attempt + 1))
    done
  fi
  if [[ " $JOBS " != *" sessions "* ]]; then
    return
  fi

  local s=$out/sessions
  local performer=(--height 1.62 --build 0.7 --body-seed 4 --clothing navy_trousers --seed 3)
  step "$logs" simulate-scan "$hc" simulate --out "$s/scan" --motion scan --frames 1 --clean-plate 8 \
    --truth-voxel 0 "${performer[@]}"
  step "$logs" simulate-performance "$hc" simulate --out "$s/performance" --motion squat_lift --frames 6 \
    --first-frame 30 --clean-plate 8 --truth-voxel 0.02 --shadows hard "${performer[@]}"
  # The batch runs over a copy of the same simulated performance, before any stage touched it.
  cp -a "$s/performance" "$s/performance_batch"

  step "$logs" key-scan "$hc" key "$s/scan" --quiet
  step "$logs" carve-scan "$hc" carve "$s/scan" --voxel 0.005
  step "$logs" scan "$hc" scan "$s/scan" --performer "reference performer"
  local template=$s/scan/template/template.json

  step "$logs" key "$hc" key "$s/performance" --quiet --evaluate --preview-every 2
  step "$logs" carve "$hc" carve "$s/performance" --voxel 0.01 --obj
  step "$logs" track "$hc" track "$s/performance" --template "$template" --quiet
  step "$logs" export "$hc" export "$s/performance" --formats bvh,fbx,gltf,c3d,trc,mot,csv,json --filter
  step "$logs" export-mixamo "$hc" export "$s/performance" --out "$s/performance/export_mixamo" \
    --formats bvh,fbx,gltf --names mixamo --rest apose --avatar-triangles 2000
  step "$logs" report "$hc" report "$s/performance" --size 240
  step "$logs" export-video "$hc" export-video "$s/performance" --quiet --tile-width 160

  step "$logs" batch "$hc" batch "$s/performance_batch" --stages key,carve,track --template "$template" \
    --quiet --progress 0
}

T0=$(now)
echo "old: $OLD ($("$OLD" --version 2>/dev/null || echo 'no --version'))"
run_jobs "$OLD" "$WORK/old"
T1=$(now)
echo "old jobs: $(elapsed "$T0" "$T1") s"
echo "new: $NEW ($("$NEW" --version 2>/dev/null || echo 'no --version'))"
run_jobs "$NEW" "$WORK/new"
T2=$(now)
echo "new jobs: $(elapsed "$T1" "$T2") s"

status=0
python3 "$HERE/compare-outputs.py" "$WORK/old" "$WORK/new" || status=$?
T3=$(now)
echo "comparison: $(elapsed "$T2" "$T3") s; total $(elapsed "$T0" "$T3") s"
exit "$status"
