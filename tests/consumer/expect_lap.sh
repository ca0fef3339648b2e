#!/usr/bin/env bash
# Run a consumer program (tests/consumer/lap.c or lap.cpp) and check its lap line: the program must exit 0
# and print "lap: ..., T s, ..." with |T - EXPECTED| <= TOL.
# usage: expect_lap.sh EXPECTED TOL PROGRAM ARGS...
set -euo pipefail
expected=$1; tol=$2; shift 2
out=$("$@")
echo "$out"
t=$(echo "$out" | sed -n 's/^lap: .* m, \([0-9.]*\) s, .*/\1/p')
if [ -n "$t" ] && awk -v a="$t" -v b="$expected" -v tol="$tol" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= tol) }'; then
  echo "1 passed, 0 failed (lap $t s, expected $expected +- $tol s)"
else
  echo "0 passed, 1 failed (lap '${t}' s, expected $expected +- $tol s)"
  exit 1
fi
