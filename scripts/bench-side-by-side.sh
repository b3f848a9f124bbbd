#!/usr/bin/env bash
# The per-frame stage benchmarks of two builds side by side, in one run: old, new, old, new, ... so
# that both see the same machine load. Prints per benchmark the median time of each build and the
# ratio new/old (real time, and CPU time, which a shared machine disturbs less; Google Benchmark's CPU
# time is the calling thread's, except in the process_time benchmarks, which count every thread).
#
#   bash scripts/bench-side-by-side.sh OLD_BIN_DIR NEW_BIN_DIR
#
# A bin folder holds bench_keying, bench_carve and bench_icp (a build's build/tests/bench, or an
# installed copy). Environment: ROUNDS (default 3), MIN_TIME (seconds per benchmark and round,
# --benchmark_min_time, default 0.2), OUT (folder of the JSON results, default a temporary one), and
# KEYING_FILTER, CARVE_FILTER, ICP_FILTER (--benchmark_filter regexes) to choose other benchmarks.
#
# Default benchmarks (list them all with `bench_<x> --benchmark_list_tests`):
#   bench_keying  the kernel, the clean-up, a frame on one core, a 16-camera frameset
#   bench_carve   the octree carver at 1 cm and 5 mm (640x480), the surface and the mesh stages
#                 (the dense reference carver is no product path)
#   bench_icp     FitFrame with and without refinement and trunk starts, preparing the model
#                 (PCL's baseline is not hullcap's code)
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 OLD_BIN_DIR NEW_BIN_DIR" >&2
  exit 2
fi
OLD=$(realpath "$1")
NEW=$(realpath "$2")
ROUNDS=${ROUNDS:-3}
MIN_TIME=${MIN_TIME:-0.2}
OUT=${OUT:-$(mktemp -d /tmp/bench-side-by-side.XXXXXX)}
mkdir -p "$OUT"
declare -A FILTER=(
  [bench_keying]=${KEYING_FILTER:-'^BM_(KernelOneCore|CleanupOneCore|KeyFrameOneCore|KeyFrameset16/real_time)$'}
  [bench_carve]=${CARVE_FILTER:-'^BM_(Carve/640/(10|5)/0/|SurfaceAndMesh/)'}
  [bench_icp]=${ICP_FILTER:-'^BM_(FitFrame/|PrepareModel/)'}
)
PROGRAMS=(bench_keying bench_carve bench_icp)
for dir in "$OLD" "$NEW"; do
  for p in "${PROGRAMS[@]}"; do
    if [ ! -x "$dir/$p" ]; then
      echo "$dir/$p is missing: give the folders holding the built benchmarks (build/tests/bench)" >&2
      exit 2
    fi
  done
done

echo "old: $OLD"
echo "new: $NEW"
echo "$ROUNDS rounds, --benchmark_min_time=$MIN_TIME, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); results in $OUT"
for round in $(seq 1 "$ROUNDS"); do
  for p in "${PROGRAMS[@]}"; do
    for side in old new; do
      dir=$OLD
      [ "$side" = new ] && dir=$NEW
      out="$OUT/$p.$side.$round.json"
      if ! "$dir/$p" --benchmark_filter="${FILTER[$p]}" --benchmark_min_time="$MIN_TIME" \
          --benchmark_out="$out" --benchmark_out_format=json > "$OUT/$p.$side.$round.log" 2>&1; then
        echo "$dir/$p failed (output in $OUT/$p.$side.$round.log)" >&2
        tail -n 20 "$OUT/$p.$side.$round.log" >&2
        exit 2
      fi
      echo "  round $round: $p $side done"
    done
  done
done

python3 - "$OUT" "$ROUNDS" "${PROGRAMS[@]}" <<'PY'
import json, statistics, sys

out, rounds, programs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
to_ms = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def times(program, side):
    """name -> ([real ms per round], [cpu ms per round]) in the order the benchmarks ran."""
    found = {}
    for r in range(1, rounds + 1):
        with open(f"{out}/{program}.{side}.{r}.json") as f:
            for b in json.load(f)["benchmarks"]:
                if b.get("run_type", "iteration") != "iteration":
                    continue
                k = to_ms[b.get("time_unit", "ns")]
                real, cpu = found.setdefault(b["name"], ([], []))
                real.append(b["real_time"] * k)
                cpu.append(b["cpu_time"] * k)
    return found


print()
print(f"{'benchmark':52s} {'old ms':>10s} {'new ms':>10s} {'new/old':>8s}   {'CPU old':>9s} {'CPU new':>9s} {'new/old':>8s}")
worst = []
for program in programs:
    old, new = times(program, "old"), times(program, "new")
    for name in list(old) + [n for n in new if n not in old]:
        if name not in old or name not in new:
            print(f"{program}:{name}: only in the {'old' if name in old else 'new'} build")
            continue
        ro, co = map(statistics.median, old[name])
        rn, cn = map(statistics.median, new[name])
        ratio, cratio = rn / ro if ro else float("nan"), cn / co if co else float("nan")
        worst.append((ratio, f"{program}:{name}"))
        label = f"{program.replace('bench_', '')}:{name}"
        print(f"{label:52s} {ro:10.3f} {rn:10.3f} {ratio:8.3f}   {co:9.3f} {cn:9.3f} {cratio:8.3f}")
print()
print(f"medians of {rounds} rounds; new/old above 1 is slower. Slowest relative to old: "
      + ", ".join(f"{n} {r:.3f}" for r, n in sorted(worst, reverse=True)[:3]))
PY
