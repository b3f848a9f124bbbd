#!/usr/bin/env bash
# Builds hullcap with a sanitizer into its own folder and runs the tests under it.
#
#   bash scripts/sanitize.sh address [ctest arguments...]   # AddressSanitizer + UndefinedBehaviorSanitizer, build-asan/
#   bash scripts/sanitize.sh thread  [ctest arguments...]   # ThreadSanitizer, build-tsan/ (default: the threaded parts)
#
# A sanitizer's finding fails the test it happens in (halt_on_error, and UBSan's reports are
# errors). ThreadSanitizer runs the tests of the threaded parts (capture, the frame runner, the
# tracker's parallel session, the recorder) unless ctest arguments say otherwise. Build folders
# are kept, so a second run only rebuilds what changed. docs/reliability.md has the last figures.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-address}
shift || true
bash scripts/install-deps.sh
case "$kind" in
  address)
    dir=${HULLCAP_SANITIZE_DIR:-build-asan}
    flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
    export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=0:strict_init_order=1}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
    default_tests=()
    ;;
  thread)
    dir=${HULLCAP_SANITIZE_DIR:-build-tsan}
    flags="-fsanitize=thread -fno-omit-frame-pointer"
    export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1}
    default_tests=(-R "SimulatedStudio|Recording|Recorder|CameraArray|Frameset|FrameRunner|Distributed|TrackSession|KeySession|SessionCarver|Live")
    ;;
  *) echo "sanitize.sh: the sanitizer must be 'address' or 'thread'" >&2; exit 2 ;;
esac
# Benchmarks are left out (they time, not test); -O1 keeps the tests' run time reasonable.
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHULLCAP_BUILD_BENCHMARKS=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags"
cmake --build "$dir" -j"$(nproc)"
cd "$dir"
if [ $# -gt 0 ]; then
  ctest --output-on-failure -j"$(nproc)" --timeout 3600 "$@"
else
  ctest --output-on-failure -j"$(nproc)" --timeout 3600 "${default_tests[@]}"
fi
