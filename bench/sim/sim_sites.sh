#!/bin/sh
# Whole-process realtime factor of the lockstep simulator per site, and the executor's cycle
# time inside the simulation (issue 9's bench item): runs `swath sim` on each site, one at a
# time, and prints sim.json's figures. Reported, never asserted.
# Usage: bench/sim/sim_sites.sh [BUILD_DIR] [SITE...]   (default build/release, seq01-seq05)
#   SWATH_SIM_ARGS   extra `swath sim` arguments (default: --scenario sim/table2.toml)
#   SWATH_SIM_OUT    keep the runs in this folder (default: a temporary one, removed)
# realtime_factor is simulated over wall time, so on a loaded machine it measures the
# neighbours too; realtime_factor_cpu (simulated over process CPU time) does not.
set -eu
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$repo/build/release}
[ $# -gt 0 ] && shift
sites=${*:-seq01 seq02 seq03 seq04 seq05}
swath=$build/bin/swath
[ -x "$swath" ] && [ -x "$build/bin/swath-sim" ] || {
  echo "no $swath or swath-sim: build the swath and swath-sim targets first" >&2; exit 1; }
if [ -n "${SWATH_SIM_OUT:-}" ]; then
  out=$SWATH_SIM_OUT
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
cd "$repo"
printf '%-6s %8s %8s %8s %8s %8s %10s %10s %7s %7s\n' site sim_s wall_s rt_x cpu_s rt_x_cpu cycle_us max_us eta_c success
for site in $sites; do
  # shellcheck disable=SC2086
  "$swath" sim "sites/$site" ${SWATH_SIM_ARGS:---scenario sim/table2.toml} -o "$out/$site" \
      > "$out/$site.log" 2>&1 || { echo "$site: swath sim failed, see $out/$site.log" >&2; continue; }
  python3 - "$out/$site/sim.json" "$site" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print('%-6s %8.0f %8.1f %8.1f %8.1f %8.1f %10.1f %10.1f %7.4f %7s' % (
    sys.argv[2], j['sim_time_s'], j['sim_wall_s'], j['realtime_factor'], j['sim_cpu_s'],
    j['realtime_factor_cpu'], j['exec_cycle_mean_us'], j['exec_cycle_max_us'], j['eta_c'],
    j['mission_success']))
PY
done
