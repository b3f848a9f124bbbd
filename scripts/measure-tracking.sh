#!/usr/bin/env bash
# Tracking accuracy on the simulated studio, as docs/icp.md reports it: a scan and six performances
# are simulated (16 cameras, 640x480), keyed and carved (scan 5 mm, performances 1 cm); the template
# is built from the scan; then icp_accuracy compares the hierarchical ICP (ground-truth and built
# templates, the paper's hierarchy alone) and PCL's per-segment rigid ICP with the ground truth.
#
#   bash scripts/measure-tracking.sh [work folder, default /tmp/hullcap-tracking] [frames per motion]
#
# Needs a build (scripts/build.sh). Takes about an hour on 2 cores; sessions are kept for re-runs.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${HULLCAP_BUILD_DIR:-build}
HC="$BUILD_DIR/studio_app/hullcap"
WORK=${1:-/tmp/hullcap-tracking}
FRAMES=${2:--1}
mkdir -p "$WORK"
prepare() {  # name motion voxel frames
  local dir="$WORK/$1"
  if [ -f "$dir/hulls/carve.json" ]; then echo "$1: carved already"; return; fi
  "$HC" simulate --out "$dir" --motion "$2" --frames "$4" --overwrite
  "$HC" key "$dir" --quiet
  "$HC" carve "$dir" --voxel "$3" --no-mesh
}
prepare scan scan 0.005 3
[ -f "$WORK/scan/template/template.json" ] || "$HC" scan "$WORK/scan"
MOTIONS="walk_in_place walk_path gestures squat_lift turn arm_against_torso"
for m in $MOTIONS; do prepare "$m" "$m" 0.01 "$FRAMES"; done
sessions=()
for m in $MOTIONS; do sessions+=("$WORK/$m"); done
"$BUILD_DIR/tests/bench/icp_accuracy" --scan "$WORK/scan" --template "$WORK/scan/template/template.json" \
  --paper --pcl "${sessions[@]}"
