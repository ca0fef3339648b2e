#!/usr/bin/env bash
# valgrind memcheck on the command-line program (issues 15 and 20): a lap, a short optimisation and a
# boundary check on a line along the wall (every station near the walls: FCL's box-against-mesh collision and
# distance queries at each one) must show 0 errors (no uninitialised-value read, no invalid access) and 0
# bytes definitely lost. The counts of each run are printed.
# Not for a sanitizer build (valgrind cannot run AddressSanitizer binaries): CTest registers it only without
# RBL_SANITIZE; 'cmake --build BUILD --target memcheck' runs it on demand.
# usage: memcheck.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -u
rbl=$(readlink -f "$1"); src=$(readlink -f "$2"); work=$(readlink -m "$3")
if ! command -v valgrind > /dev/null; then
  echo "[  SKIPPED ] valgrind is not installed (apt-get install valgrind)"; exit 77
fi
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
veh=$src/examples/vehicles/supersport.yaml
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" \
  -o road.csv > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }
# 3.9 m off the spine: the leaned body touches a wall in several corners (check exits 3)
printf "s_m,n_m\n0,3.9\n1000,3.9\n2000,3.9\n3000,3.9\n4000,3.9\n5000,3.9\n" > wall.csv
pass=0; fail=0

# memcheck NAME ARGUMENTS...: exit code of the program ignored (check exits 3 on a contact), valgrind's verdict not
memcheck() {
  local name=$1; shift
  valgrind --tool=memcheck --error-limit=no --leak-check=full --errors-for-leak-kinds=definite \
    --log-file="$name.vg" "$rbl" "$@" > "$name.out" 2> "$name.err"
  local errors lost
  errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9,]*\) errors.*/\1/p' "$name.vg" | tr -d ,)
  lost=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$name.vg" | tr -d ,)
  [ -z "$lost" ] && grep -q 'All heap blocks were freed' "$name.vg" && lost=0
  echo "memcheck $name: ${errors:-?} errors, ${lost:-?} bytes definitely lost"
  if [ "${errors:-1}" = 0 ] && [ "${lost:-1}" = 0 ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $name"; grep -m 20 -A 12 '^==[0-9]*== [A-Z]' "$name.vg" | head -60
  fi
}

memcheck lap lap --road road.csv --vehicle "$veh" -o lap.csv --summary lap.json
memcheck optimize optimize --road road.csv --vehicle "$veh" --max-iter 2 --quiet -o line.csv --summary opt.json
memcheck check check --road road.csv --vehicle "$veh" --path wall.csv --summary check.json
grep -q '"lap_time_s"' lap.json && grep -q '"lap_time_s"' opt.json && [ -s check.json ] || { echo "FAIL: outputs missing"; fail=$((fail + 1)); }
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
