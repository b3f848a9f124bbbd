#!/usr/bin/env bash
# Throughput of the per-frame stages as a studio runs them on a recorded performance: hullcap key,
# hullcap carve (1 cm, no meshes) and hullcap track, each over the whole session, in frames per second
# (wall clock, every core of this machine), and the three together.
#
#   bash scripts/bench-pipeline.sh [work folder, default /tmp/hullcap-pipeline] [frames, default 100]
#
# Needs a build (scripts/build.sh). The simulated sessions are made once and kept.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${HULLCAP_BUILD_DIR:-build}
HC="$(pwd)/$BUILD_DIR/studio_app/hullcap"
WORK=${1:-/tmp/hullcap-pipeline}
FRAMES=${2:-100}
mkdir -p "$WORK"
if [ ! -f "$WORK/scan/template/template.json" ]; then
  "$HC" simulate --out "$WORK/scan" --motion scan --frames 3 --overwrite > /dev/null 2>&1
  "$HC" key "$WORK/scan" --quiet > /dev/null
  "$HC" carve "$WORK/scan" --voxel 0.005 > /dev/null
  "$HC" scan "$WORK/scan" > /dev/null
fi
if [ ! -f "$WORK/performance/session.json" ] || [ "$(grep -o '"frame_count": *[0-9]*' "$WORK/performance/session.json" | grep -o '[0-9]*$')" != "$FRAMES" ]; then
  "$HC" simulate --out "$WORK/performance" --motion gestures --frames "$FRAMES" --overwrite > /dev/null 2>&1
fi
now() { date +%s.%N; }
stage() {  # label, command...
  local label=$1; shift
  local t0 t1
  t0=$(now)
  "$@" > "$WORK/$label.log" 2>&1
  t1=$(now)
  python3 -c "import sys; s=float(sys.argv[2])-float(sys.argv[1]); print(f'{sys.argv[3]:6s} {s:8.2f} s  {int(sys.argv[4])/s:7.2f} frames/s  {1000*s/int(sys.argv[4]):8.1f} ms/frame')" "$t0" "$t1" "$label" "$FRAMES"
  echo "$t0 $t1" > "$WORK/$label.time"
}
echo "hullcap per-frame stages over $FRAMES frames (16 cameras 640x480, 1 cm voxels), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
stage key "$HC" key "$WORK/performance" --quiet --no-previews --recompute
stage carve "$HC" carve "$WORK/performance" --no-mesh --recompute
stage track "$HC" track "$WORK/performance" --template "$WORK/scan/template/template.json" --quiet --recompute
python3 - "$WORK" "$FRAMES" <<'PY'
import sys
work, n = sys.argv[1], int(sys.argv[2])
total = 0.0
for s in ("key", "carve", "track"):
    t0, t1 = map(float, open(f"{work}/{s}.time").read().split())
    total += t1 - t0
print(f"all    {total:8.2f} s  {n/total:7.2f} frames/s  {1000*total/n:8.1f} ms/frame")
PY
