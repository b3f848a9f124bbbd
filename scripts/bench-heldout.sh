#!/usr/bin/env bash
# Every held-out table against the accuracy targets, in one command: the template builder on the
# held-out performers of the validation corpus (bench_template --corpus heldout, refined by a
# range-of-motion trial), keying under hard shadows on the held-out cases (bench_keying_accuracy
# --held-out), and tracking of real motion by the held-out performers with their own templates
# (scripts/measure-tracking-corpus.sh heldout); then scripts/heldout_summary.py prints per target the
# figure measured and whether it is met, and the tables per body and motion, segment and joint.
#
#   bash scripts/bench-heldout.sh [work folder] [heldout-01 ...]
#
# Defaults: /tmp/hullcap-heldout, every held-out performer of the tracking corpus (heldout-01 ..
# heldout-06). The simulated sessions are kept in the work folder and re-used by a second run (about
# 30 minutes per performer the first time on 2 cores, a few minutes after); the outputs of each part
# are in <work>/report/. Environment: HULLCAP_BUILD_DIR (default build), ROM_FRAMES (the template
# bench's trial, default 30), KEYING_FRAMES (default 4), SKIP_TEMPLATES=1 / SKIP_KEYING=1 /
# SKIP_TRACKING=1 to leave a part out (its earlier output, if any, is summarised again), and those of
# measure-tracking-corpus.sh (HULLCAP_MOCAP_DIR, CLIP_FILTER, ICP_ACCURACY_ARGS).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${HULLCAP_BUILD_DIR:-build}
WORK=${1:-/tmp/hullcap-heldout}
shift $(( $# > 0 ? 1 : 0 ))
PERFORMERS=("$@")
[ ${#PERFORMERS[@]} -gt 0 ] || PERFORMERS=(heldout-01 heldout-02 heldout-03 heldout-04 heldout-05 heldout-06)
REPORT="$WORK/report"
mkdir -p "$REPORT"
for tool in tests/bench/bench_template tests/bench/bench_keying_accuracy tests/bench/icp_accuracy studio_app/hullcap; do
  [ -x "$BUILD_DIR/$tool" ] || { echo "$BUILD_DIR/$tool is missing: build the benchmarks first (cmake --build $BUILD_DIR)" >&2; exit 2; }
done

if [ "${SKIP_TEMPLATES:-0}" != 1 ]; then
  echo "templates: bench_template --corpus heldout --rom ${ROM_FRAMES:-30} -> $REPORT/templates.txt" >&2
  "$BUILD_DIR/tests/bench/bench_template" --corpus heldout --rom "${ROM_FRAMES:-30}" > "$REPORT/templates.txt"
fi
if [ "${SKIP_KEYING:-0}" != 1 ]; then
  echo "keying: bench_keying_accuracy --held-out --frames ${KEYING_FRAMES:-4} -> $REPORT/keying.txt" >&2
  "$BUILD_DIR/tests/bench/bench_keying_accuracy" --held-out --frames "${KEYING_FRAMES:-4}" \
    --studios soft,hard,hard_uneven > "$REPORT/keying.txt"
fi
if [ "${SKIP_TRACKING:-0}" != 1 ]; then
  for p in "${PERFORMERS[@]}"; do
    echo "tracking: $p -> $REPORT/tracking-$p.txt" >&2
    HULLCAP_BUILD_DIR="$BUILD_DIR" bash scripts/measure-tracking-corpus.sh "$WORK" heldout "$p" > "$REPORT/tracking-$p.txt"
  done
fi
python3 scripts/heldout_summary.py "$REPORT" | tee "$REPORT/summary.md"
