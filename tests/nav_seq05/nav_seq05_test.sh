#!/bin/sh
# Plans seq05 into a fresh directory and runs the Seq05 closed-loop case on that route.
# Usage: nav_seq05_test.sh SWATH NAVIGATOR_LOOP_TEST SITE_DIR
set -eu
swath=$1 loop=$2 site=$3
out=$(mktemp -d /tmp/swath-nav-seq05-XXXXXX)
trap 'rm -rf "$out"' EXIT
trap 'exit 1' INT TERM  # so the EXIT trap also cleans up when ctest times the test out
"$swath" plan "$site" -o "$out/plan"
test -s "$out/plan/route.swr" || { echo "nav_seq05_test: swath plan wrote no route.swr" >&2; exit 1; }
SWATH_NAV_ROUTE="$out/plan/route.swr" "$loop" --gtest_filter=NavigatorLoop.Seq05PlannedRouteFollowed \
  >"$out/log" 2>&1 || { cat "$out/log"; exit 1; }
cat "$out/log"
# A skipped case exits 0 too: demand that it really ran and passed.
if grep -q "SKIPPED" "$out/log" || ! grep -q "\[  PASSED  \] 1 test" "$out/log"; then
  echo "nav_seq05_test: the Seq05 case did not run and pass" >&2
  exit 1
fi
