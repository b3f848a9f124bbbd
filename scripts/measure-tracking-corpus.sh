#!/usr/bin/env bash
# Tracking on bodies and motion the project did not make, as docs/icp.md ("Held-out bodies and real
# motion") reports it. For each validation-corpus performer (sim/performer_corpus.h) a scan session
# is simulated in the performer's own scan pose, keyed, carved at 5 mm and built into a template
# (hullcap scan), which a range-of-motion trial of the same performer then refines (hullcap scan
# --rom); then stretches of real motion-capture clips are simulated with that performer, keyed,
# carved at 1 cm and tracked with the template from the scan alone, the refined template and the
# ground-truth template (icp_accuracy), which tells the template's share of an error from the
# tracker's. Frames whose hull the capture volume cut off (the performer partly outside it: the
# carver flags them) are counted apart by icp_accuracy.
#
#   bash scripts/measure-tracking-corpus.sh [work folder] [tune|heldout] [performer ...]
#
# Defaults: /tmp/hullcap-tracking-corpus, heldout, heldout-01 .. heldout-06 (tune: tune-01 .. tune-04).
# The two parts differ in bodies, clips and rig:
#   tune:    the default rig (16 cameras, 640x480, 2 x 2 m); clips: walk 02_01, two parts of the
#            dance (jete) 05_16, a crouch and broad jump from the playground jumps 01_01
#   heldout: 16 cameras at 1024x768 on other heights, radius and azimuths around a 2.5 x 2.5 m volume
#            (written below); clips: walk 07_01, run 02_03, jump and balance 02_04, dance with
#            folding arms 05_03, basketball dribble 06_05, salsa 60_10
# CLIP_FILTER (a regular expression on the clip names) runs a subset.
# Clips from HULLCAP_MOCAP_DIR (default ../shared/mocap beside the repository; the script stops
# when they are missing). Sessions (frames, silhouettes, hulls) are kept and re-used, the templates
# are built again each run; ICP_ACCURACY_ARGS adds options (e.g.
# "--per-frame", "--skip-gt", "--set recover=0"). Needs a build (HULLCAP_BUILD_DIR, default build).
# About 15 minutes for the tune part and 40 for the held-out part on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${HULLCAP_BUILD_DIR:-build}
HC="$BUILD_DIR/studio_app/hullcap"
ACC="$BUILD_DIR/tests/bench/icp_accuracy"
MOCAP=${HULLCAP_MOCAP_DIR:-../shared/mocap}
WORK=${1:-/tmp/hullcap-tracking-corpus}
PART=${2:-heldout}
shift $(( $# > 2 ? 2 : $# ))
if [ ! -d "$MOCAP" ]; then echo "no motion-capture clips in $MOCAP (set HULLCAP_MOCAP_DIR)" >&2; exit 2; fi

# A larger studio for the held-out part: 16 cameras at 1024x768 on two rings (0.7 m and 2.2 m high,
# 3.9 m out, turned 22.5 degrees from the default ring), no lens distortion, around a capture volume
# of 2.5 x 2.5 x 2.2 m, so that walks and dances stay in it for longer stretches.
write_heldout_rig() {  # file
  python3 - "$1" <<'PY'
import json, math, sys
W, H, margin = 1024, 768, 0.04
lo, hi = [-1.25, -1.25, 0.0], [1.25, 1.25, 2.2]
centre = [(a + b) / 2 for a, b in zip(lo, hi)]
corners = [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
def sub(a, b): return [x - y for x, y in zip(a, b)]
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
def unit(a): n = math.sqrt(dot(a, a)); return [x / n for x in a]
cams = []
for i in range(16):
    height = 0.7 if i < 8 else 2.2
    az = 2 * math.pi * (i % 8) / 8 + math.radians(22.5) + (math.pi / 8 if i >= 8 else 0.0)
    c = [3.9 * math.cos(az), 3.9 * math.sin(az), height]
    z = unit(sub(centre, c))
    x = unit(cross([0, 0, -1], z))
    y = cross(z, x)
    R = [x, y, z]
    t = [-dot(r, c) for r in R]
    f = 1e9
    for p in corners:
        q = [dot(r, p) + tt for r, tt in zip(R, t)]
        f = min(f, (W / 2) * (1 - margin) / abs(q[0] / q[2] + 1e-12), (H / 2) * (1 - margin) / abs(q[1] / q[2] + 1e-12))
    cams.append({"name": "cam%02d" % i, "serial": "HL16-%04d" % i, "width": W, "height": H,
                 "K": [f, 0, (W - 1) / 2, 0, f, (H - 1) / 2, 0, 0, 1], "R": sum(R, []), "t": t, "dist": [0.0] * 5})
json.dump({"format": "hullcap-rig/1", "name": "heldout16_1024x768", "cameras": cams,
           "capture_volume": {"min": lo, "max": hi}}, open(sys.argv[1], "w"), indent=1)
PY
}

# name:clip file:start (s):frames at 30 fps -- stretches that stay inside the capture volume.
case "$PART" in
  tune)  # the default rig (16 cameras, 640x480, a 2 x 2 m volume)
    PERFORMERS=(tune-01 tune-02 tune-03 tune-04)
    CLIPS=(walk_02_01:cmu_002_01_walk_ccrig.bvh:0.6:30
           jete_05_16_a:cmu_005_16_dance_jete_ccrig.bvh:0.0:40
           jete_05_16_b:cmu_005_16_dance_jete_ccrig.bvh:2.2:30
           jumps_01_01:cmu_01_01_playground_jumps.bvh:1.2:40)
    RIG_ARGS=()
    ;;
  heldout)
    PERFORMERS=(heldout-01 heldout-02 heldout-03 heldout-04 heldout-05 heldout-06)
    CLIPS=(walk_07_01:cmu_007_01_walk_ccrig.bvh:0.4:40
           run_02_03:cmu_002_03_run_ccrig.bvh:0.2:20
           jump_balance_02_04:cmu_002_04_jump_balance_ccrig.bvh:0.0:90
           folding_arms_05_03:cmu_005_03_dance_folding_arms_ccrig.bvh:0.2:90
           basketball_06_05:cmu_006_05_basketball_dribble_ccrig.bvh:0.0:60
           salsa_60_10:cmu_60_10_salsa_daz.bvh:0.2:90)
    mkdir -p "$WORK"
    RIG="$WORK/rig_heldout16_1024x768.json"
    [ -f "$RIG" ] || write_heldout_rig "$RIG"
    RIG_ARGS=(--rig "$RIG")
    ;;
  *) echo "part must be tune or heldout" >&2; exit 2 ;;
esac
[ $# -eq 0 ] || PERFORMERS=("$@")
[ -z "${CLIP_FILTER:-}" ] || { keep=(); for c in "${CLIPS[@]}"; do [[ "${c%%:*}" =~ $CLIP_FILTER ]] && keep+=("$c"); done; CLIPS=("${keep[@]}"); }

prepare() {  # dir voxel simulate-args...
  local dir=$1 voxel=$2; shift 2
  if [ -f "$dir/hulls/carve.json" ]; then return; fi
  "$HC" simulate --out "$dir" "${RIG_ARGS[@]}" --overwrite "$@" >/dev/null
  "$HC" key "$dir" --quiet >/dev/null
  "$HC" carve "$dir" --voxel "$voxel" --no-mesh >/dev/null
}

for p in "${PERFORMERS[@]}"; do
  body="$WORK/$PART/$p"
  prepare "$body/scan" 0.005 --corpus-performer "$p" --motion scan --frames 1
  # The studio's template: the scan, refined by a range-of-motion trial of the same performer (the
  # procedural trial: arm circles, elbow bends, leg swings; 60 frames over its 6 s), as a studio
  # records one after the scan. template_seed.json is the scan alone, template.json the refined one.
  prepare "$body/rom" 0.01 --corpus-performer "$p" --motion range_of_motion --frames 60 --fps 10
  # Built afresh every run (a few seconds): the template is the code under test, the sessions are not.
  rm -rf "$body/scan/template"
  "$HC" scan "$body/scan" --rom "$body/rom" >"$body/scan_command.log" 2>&1 || true  # its report and progress
  sessions=()
  for c in "${CLIPS[@]}"; do
    IFS=: read -r name file start frames <<<"$c"
    prepare "$body/$name" 0.01 --corpus-performer "$p" --bvh "$MOCAP/$file" --bvh-start "$start" --frames "$frames"
    sessions+=("$body/$name")
  done
  echo "## $p ($PART): $(grep -o '"corpus_performer"[^,]*' "$body/scan/simulate_options.json" 2>/dev/null || true)"
  if [ ! -f "$body/scan/template/template.json" ]; then
    echo "$p: the template builder refused the scan ($body/scan); ground-truth template only"
    "$ACC" --scan "$body/scan" --scan-frame 0 --joints ${ICP_ACCURACY_ARGS:-} "${sessions[@]}"
  elif [ ! -f "$body/scan/template/template_seed.json" ]; then
    echo "$p: the range-of-motion trial did not refine the template ($body/rom); the scan's template only"
    "$ACC" --scan "$body/scan" --scan-frame 0 --template "scan=$body/scan/template/template.json" --joints \
      ${ICP_ACCURACY_ARGS:-} "${sessions[@]}"
  else
    "$ACC" --scan "$body/scan" --scan-frame 0 --template "scan=$body/scan/template/template_seed.json" \
      --template "scan + trial=$body/scan/template/template.json" --joints ${ICP_ACCURACY_ARGS:-} "${sessions[@]}"
  fi
done
