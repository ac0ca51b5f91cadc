#!/bin/sh
# Whole-process realtime factor of the lockstep simulator per site, and the executor's cycle
# time inside the simulation (issue 9's bench item): runs `swath sim` on each site, one at a
# time, and prints sim.json's figures: the executor's thread CPU time per step(), mean, p50,
# p99 and max. Reported, never asserted.
# Usage: bench/sim/sim_sites.sh [BUILD_DIR] [SITE...]   (default build/release, seq01-seq05)
#   SWATH_SIM_ARGS   extra `swath sim` arguments (default: --scenario sim/table2.toml)
#   SWATH_SIM_OUT    keep the runs in this folder (default: a temporary one, removed)
#   SWATH_SIM_BY_STATE=1  also the cycle time per mission state (sim.json exec_cycle_by_state)
#   SWATH_SIM_REPEAT runs per site (default 1). The simulation is deterministic, so every run
#                    does the same work cycle by cycle: a maximum that moves from run to run is
#                    the machine (on a VM the thread CPU clock is charged for time the host
#                    takes), one that stays is the executor's.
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
printf '%-8s %8s %8s %7s %8s %8s %8s %8s %8s %9s %7s %7s\n' site sim_s wall_s rt_x cpu_s rt_x_cpu \
  mean_us p50_us p99_us max_us eta_c success
for site in $sites; do
  run=1
  while [ "$run" -le "${SWATH_SIM_REPEAT:-1}" ]; do
    name=$site
    [ "${SWATH_SIM_REPEAT:-1}" -gt 1 ] && name=$site.$run
    # shellcheck disable=SC2086
    "$swath" sim "sites/$site" ${SWATH_SIM_ARGS:---scenario sim/table2.toml} -o "$out/$name" \
        > "$out/$name.log" 2>&1 || { echo "$name: swath sim failed, see $out/$name.log" >&2; run=$((run + 1)); continue; }
    python3 - "$out/$name/sim.json" "$name" "${SWATH_SIM_BY_STATE:-0}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print('%-8s %8.0f %8.1f %7.1f %8.1f %8.1f %8.1f %8.1f %8.1f %9.1f %7.4f %7s' % (
    sys.argv[2], j['sim_time_s'], j['sim_wall_s'], j['realtime_factor'], j['sim_cpu_s'],
    j['realtime_factor_cpu'], j['exec_cycle_mean_us'], j.get('exec_cycle_p50_us', 0),
    j.get('exec_cycle_p99_us', 0), j['exec_cycle_max_us'], j['eta_c'], j['mission_success']))
if len(sys.argv) > 3 and sys.argv[3] == '1':
    for state, c in j.get('exec_cycle_by_state', {}).items():
        print('  %-17s cycles %7d  p50 %7.1f  p99 %7.1f  max %9.1f us' % (
            state, c['cycles'], c['p50_us'], c['p99_us'], c['max_us']))
PY
    run=$((run + 1))
  done
done
