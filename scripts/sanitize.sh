#!/usr/bin/env bash
# Builds hullcap with a sanitizer into its own folder and runs the tests under it.
#
#   bash scripts/sanitize.sh address [ctest arguments...]   # AddressSanitizer + UndefinedBehaviorSanitizer, build-asan/
#   bash scripts/sanitize.sh thread  [ctest arguments...]   # ThreadSanitizer, build-tsan/ (default: the threaded parts)
#
# HULLCAP_SANITIZE_TARGETS="target ..." builds only those targets (and what they need) instead of
# everything; "all" builds everything. ThreadSanitizer's default is the test executables of the
# threaded parts (about a third of the build), so that it can run on a busy 2-core machine:
#   bash scripts/sanitize.sh thread       # those targets, their tests
#   HULLCAP_SANITIZE_JOBS=1 bash scripts/sanitize.sh thread -R 'LivePipeline'
#
# The tests' time limits, and their own deadlines, are stretched by HULLCAP_TEST_TIME_SCALE (a whole
# number; by default 3 for AddressSanitizer, 10 for ThreadSanitizer, about their slowdowns at -O1 on
# a busy machine): the same tests run, with proportionate limits (docs/reliability.md).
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
    default_targets=all
    default_scale=3
    ;;
  thread)
    dir=${HULLCAP_SANITIZE_DIR:-build-tsan}
    flags="-fsanitize=thread -fno-omit-frame-pointer"
    export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:history_size=7}
    # Suppressions for third-party code only (tests/tsan.supp says why each is there).
    export TSAN_OPTIONS="$TSAN_OPTIONS:suppressions=$PWD/tests/tsan.supp"
    # The threaded parts without the hullcap executable (whose tests drive whole commands): frameset
    # assembly, the camera array and the recorder through simulated cameras, the frame runner, the
    # live pipeline, the skeleton stream sender and receiver.
    default_targets="capture_unit_test capture_recording_test capture_studio_test capture_kill_test
      distributed_test live_pipeline_test live_overload_test skeleton_stream_sender_test skeleton_stream_format_test
      skeleton_stream_receiver_test"
    default_scale=10
    default_tests=(-R "SimulatedStudio|Recording|Recorder|CameraArray|Frameset|FrameIdGap|FrameRunner|LivePipeline|LiveOverload|SkeletonStream|StreamReceiver")
    ;;
  *) echo "sanitize.sh: the sanitizer must be 'address' or 'thread'" >&2; exit 2 ;;
esac
# The build's tests get the factor on their ctest limits, and (through the environment) on theirs.
export HULLCAP_TEST_TIME_SCALE=${HULLCAP_TEST_TIME_SCALE:-$default_scale}
# Benchmarks are left out (they time, not test); -O1 keeps the tests' run time reasonable.
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHULLCAP_BUILD_BENCHMARKS=OFF \
  -DHULLCAP_TEST_TIMEOUT_SCALE="$HULLCAP_TEST_TIME_SCALE" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags"
jobs=${HULLCAP_SANITIZE_JOBS:-$(nproc)}
targets=${HULLCAP_SANITIZE_TARGETS:-$default_targets}
if [ "$targets" = all ]; then
  cmake --build "$dir" -j"$jobs"
else
  # shellcheck disable=SC2086  # one word per target
  cmake --build "$dir" -j"$jobs" --target $targets
fi
cd "$dir"
if [ $# -gt 0 ]; then
  ctest --output-on-failure -j"$jobs" --timeout 3600 "$@"
else
  ctest --output-on-failure -j"$jobs" --timeout 3600 "${default_tests[@]}"
fi
