#!/usr/bin/env bash
# Fuzzing campaign (docs/reliability.md, "Fuzzing"): configures a clang libFuzzer build in build-fuzz/
# (-DHULLCAP_FUZZ=ON: ASan, UBSan, coverage), builds every target of tests/fuzz and runs each for the
# given time, then prints one summary line per target.
#
#   scripts/fuzz-campaign.sh [seconds-per-target] [target ...]     (default 180 s, every target)
#
# Environment: HULLCAP_FUZZ_PARALLEL (targets run at once, default 1), HULLCAP_FUZZ_BUILD_DIR
# (default build-fuzz). Each target starts from its seeds in tests/fuzz/corpus/<target>/ and grows its
# own corpus in <build>/fuzz-corpus/<target>/; a crash, hang, leak or out-of-memory input is written
# to <build>/fuzz-artifacts/<target>/ and its log to <build>/fuzz-logs/<target>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-180}
shift || true
BUILD=${HULLCAP_FUZZ_BUILD_DIR:-build-fuzz}
PARALLEL=${HULLCAP_FUZZ_PARALLEL:-1}

# The normal build does not need these; libFuzzer's runtime comes with clang's compiler-rt.
if ! command -v clang++ >/dev/null || ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then
  apt-get install -y --no-install-recommends clang libclang-rt-14-dev libfuzzer-14-dev
fi

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHULLCAP_FUZZ=ON \
    -DHULLCAP_BUILD_BENCHMARKS=OFF -DHULLCAP_WITH_MPI=OFF
fi
if [ $# -gt 0 ]; then
  TARGETS=("$@")
  cmake --build "$BUILD" -j"$(nproc)" --target "${TARGETS[@]/#/fuzz_}"
else
  cmake --build "$BUILD" -j"$(nproc)" --target fuzz_targets
  TARGETS=()
  for f in tests/fuzz/fuzz_*.cpp; do
    name=$(basename "$f" .cpp)
    name=${name#fuzz_}
    [ "$name" = driver_main ] || [ "$name" = support ] && continue
    [ -x "$BUILD/tests/fuzz/fuzz_$name" ] && TARGETS+=("$name")
  done
fi

mkdir -p "$BUILD/fuzz-logs"
run_target() {
  local name=$1
  local corpus="$BUILD/fuzz-corpus/$name" artifacts="$BUILD/fuzz-artifacts/$name"
  mkdir -p "$corpus" "$artifacts"
  local start=$(date +%s)
  # Inputs up to 64 KiB: room for a recording's index and records, a template, a 16 x 12 image.
  "$BUILD/tests/fuzz/fuzz_$name" -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -timeout=5 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" "tests/fuzz/corpus/$name" \
    >"$BUILD/fuzz-logs/$name.log" 2>&1 || true
  echo $(($(date +%s) - start)) >"$BUILD/fuzz-logs/$name.seconds"
}

running=0
for name in "${TARGETS[@]}"; do
  run_target "$name" &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait

printf '%-18s %12s %7s %7s %6s  %s\n' target executions cov ft seconds result
for name in "${TARGETS[@]}"; do
  log="$BUILD/fuzz-logs/$name.log"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  secs=$(cat "$BUILD/fuzz-logs/$name.seconds" 2>/dev/null || true)
  # The last status line ("#123 DONE cov: 456 ft: 789 ...", or the last pulse before a crash).
  status=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  found=$(ls "$BUILD/fuzz-artifacts/$name" 2>/dev/null | wc -l)
  if grep -q "ERROR: libFuzzer\|ERROR: AddressSanitizer\|runtime error:\|SUMMARY: " "$log"; then
    result="FOUND: $(grep -m1 -E 'ERROR: libFuzzer|ERROR: AddressSanitizer|runtime error:|SUMMARY: ' "$log" | cut -c1-100)"
  elif [ "$found" -gt 0 ]; then
    result="artifacts in $BUILD/fuzz-artifacts/$name"
  else
    result=ok
  fi
  printf '%-18s %12s %7s %7s %6s  %s\n' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${secs:-?}" "$result"
done
