#!/bin/sh
# Whole-process `swath prepare` time and peak memory per site, under /usr/bin/time -v.
# Usage: bench/prepare/prepare_sites.sh [BUILD_DIR] [RUNS]   (default build/release, 3 runs)
# Reports the median wall time of RUNS runs; numbers are reported, never asserted.
set -eu
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$repo/build/release}
runs=${2:-3}
swath=$build/bin/swath
[ -x "$swath" ] || { echo "no $swath: build the swath target first" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-6s %10s %10s %12s %14s %10s\n' site wall_s max_rss_MB field_m2 admissible_m2 obstacles
for dir in "$repo"/sites/*/; do
  site=$(basename "$dir")
  times=""
  rss=0
  for i in $(seq "$runs"); do
    /usr/bin/time -v "$swath" prepare "$dir" -o "$out/$site" 2> "$out/time.txt" > /dev/null || {
      echo "$site: swath prepare failed:" >&2; tail -1 "$out/time.txt" >&2; continue 2; }
    t=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$out/time.txt" | awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; print s }')
    r=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$out/time.txt")
    times="$times $t"
    [ "$r" -gt "$rss" ] && rss=$r
  done
  median=$(echo "$times" | tr ' ' '\n' | sed '/^$/d' | sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }')
  python3 - "$out/$site/prepare.json" "$site" "$median" "$rss" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print('%-6s %10s %10.1f %12.1f %14.1f %10d' % (sys.argv[2], sys.argv[3], int(sys.argv[4]) / 1024,
      j['field_area_m2'], j['admissible_area_m2'], j['obstacles']))
PY
done
