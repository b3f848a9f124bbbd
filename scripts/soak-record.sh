#!/usr/bin/env bash
# Soak test of the recorder: the simulated studio's 16 cameras (in-process Aravis fake cameras, the
# studio's own acquisition, assembly and writer) x 640x480 Mono8 x 30 fps for SECONDS (default 600)
# through `hullcap record --simulated --loop`, the recorder's VmRSS sampled every 10 s.
#
#   bash scripts/soak-record.sh [SECONDS] [FOLDER]     # FOLDER default: build/soak
#
# FOLDER keeps record.log (the recorder's output, a line a second) and stats.json; the take itself
# is removed.
#
# The recorder writes every byte to the disk as in a real take (page cache, writeback, fsync every
# 2 s): 147 MB/s, 88 GB in 10 minutes. So that the disk is not filled, the script frees the blocks of
# each camera file behind the writer every 10 s (fallocate --punch-hole, all but the newest
# KEEP_MB=256 per camera) and the recording is deleted at the end: it measures the recorder, not the
# disk's size, and keeps nothing. The recorder's start-up check of the free space is told that the
# space is there (HULLCAP_FREE_SPACE_BYTES), since the script frees it as it goes.
#
# Passes (exit 0) when the recording ends ok with 0 dropped and 0 incomplete framesets and VmRSS
# grew by at most MAX_GROWTH_MB=64 between the 60 s sample and the end. docs/reliability.md has the
# figures. Uses about one core for its duration: run it on a machine that is otherwise quiet.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
folder=${2:-build/soak}
hullcap=${HULLCAP_EXE:-build/studio_app/hullcap}
keep_mb=${KEEP_MB:-256}
max_growth_mb=${MAX_GROWTH_MB:-64}
[ -x "$hullcap" ] || { echo "soak-record.sh: build hullcap first ($hullcap not found)" >&2; exit 2; }
command -v fallocate > /dev/null || { echo "soak-record.sh: fallocate (util-linux) is needed" >&2; exit 2; }
rm -rf "$folder"
mkdir -p "$folder"
free_gb=$(df -P -B1G "$folder" | awk 'NR == 2 {print $4}')
[ "$free_gb" -ge 10 ] || { echo "soak-record.sh: $folder has ${free_gb} GB free; the run needs about 5 GB at a time" >&2; exit 2; }
take=$folder/take
log=$folder/record.log
trap 'rm -rf "$take"' EXIT

HULLCAP_FREE_SPACE_BYTES=$((1 << 40)) "$hullcap" record --simulated --loop --frames 30 --pixel-format Mono8 \
  --fps 30 --seconds "$seconds" --out "$take" > "$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2> /dev/null || true; rm -rf "$take"' EXIT
start=$(date +%s)
keep=$((keep_mb << 20))
rss_60=""
rss_max=0
printf '%8s %10s %14s %12s\n' seconds VmRSS_MB written_GB on_disk_GB
while kill -0 "$pid" 2> /dev/null; do
  sleep 10
  kill -0 "$pid" 2> /dev/null || break
  rss=$(awk '/^VmRSS:/ {print int($2 / 1024)}' "/proc/$pid/status" 2> /dev/null || true)
  [ -n "$rss" ] || break  # it has just ended
  written=0
  for f in "$take"/cameras/*.raw; do
    [ -f "$f" ] || continue
    size=$(stat -c %s "$f")
    written=$((written + size))
    # Free everything but the 4 KiB file header and the newest $keep bytes (whole 4 KiB blocks).
    len=$(((size - keep - 4096) / 4096 * 4096))
    if [ "$len" -gt 0 ]; then fallocate --punch-hole --offset 4096 --length "$len" "$f"; fi
  done
  on_disk=$(du -s -B1 "$take" 2> /dev/null | cut -f1)  # blocks in use, not the files' sizes
  t=$(($(date +%s) - start))
  [ -z "$rss_60" ] && [ "$t" -ge 60 ] && rss_60=$rss
  [ "$rss" -gt "$rss_max" ] && rss_max=$rss
  rss_last=$rss
  awk -v t="$t" -v r="$rss" -v w="$written" -v d="${on_disk:-0}" 'BEGIN { printf "%8d %10d %14.1f %12.2f\n", t, r, w / 1e9, d / 1e9 }'
done
rc=0
wait "$pid" || rc=$?
tail -n 25 "$log"
[ -f "$take/stats.json" ] || { echo "soak-record.sh: the recorder wrote no stats.json (exit $rc)" >&2; exit 1; }
stats=$folder/stats.json  # kept beside the log: which framesets were lost, and why
cp "$take/stats.json" "$stats"
dropped=$(python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['framesets']; print(f['incomplete_dropped'] + f['skipped'] + f['not_written'])" "$stats")
breakdown=$(python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['framesets']; print(', '.join(k + ' ' + str(f[k]) for k in ('incomplete_dropped', 'skipped', 'not_written', 'incomplete_kept')))" "$stats")
incomplete=$(python3 -c "import json,sys; f=json.load(open(sys.argv[1]))['framesets']; print(f['incomplete_kept'] + f['incomplete_dropped'])" "$stats")
written=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['framesets']['written'])" "$stats")
min_fps=$(python3 -c "import json,sys; print(min(c['fps'] for c in json.load(open(sys.argv[1]))['cameras']))" "$stats")
growth=$(( ${rss_last:-0} - ${rss_60:-${rss_last:-0}} ))
echo "soak: exit $rc, $written framesets written, $dropped dropped, $incomplete incomplete ($breakdown), slowest camera $min_fps fps;" \
  "VmRSS ${rss_60:-?} MB at 60 s, ${rss_last:-?} MB at the end, at most $rss_max MB (growth $growth MB)"
[ "$rc" -eq 0 ] && [ "$dropped" -eq 0 ] && [ "$incomplete" -eq 0 ] && [ "$growth" -le "$max_growth_mb" ]
