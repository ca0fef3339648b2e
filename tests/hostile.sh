#!/usr/bin/env bash
# The hostile-input battery (issues 15 and 20): inputs and command lines a careless user or script, or a
# hostile local user, would try, across every command. Every case must
#   - exit with its expected code (2 for bad input or usage),
#   - print exactly one line on stderr, starting "ribbonlap" and containing the case's pattern (the file or
#     option concerned, and what is wrong),
#   - create, change, replace or remove nothing in its folder (a snapshot of names, types, inodes, modes, link
#     targets and contents before and after),
#   - finish within its timeout (no hang).
# The cases are in tests/hostile/cases_*.sh, sourced in name order; each calls
#   hcase NAME EXIT PATTERN [--setup 'SHELL'] -- ARGUMENTS...
# which runs "ribbonlap ARGUMENTS..." in a fresh copy of the fixtures (folder $fix, built once below: road.csv,
# road2d.csv, veh.yaml, path.csv, left.kml, right.kml, channels.csv, logged.csv, spec.yaml, part.csv), after
# running SETUP there (links, folders: part of the "before"). Add a file cases_<topic>.sh to add cases.
# usage: hostile.sh RIBBONLAP SOURCE_DIR WORK_DIR [NAME_GLOB]
set -u
rbl=$(readlink -f "$1"); src=$(readlink -f "$2"); work=$(readlink -m "$3"); only=${4:-*}
rm -rf "$work"; mkdir -p "$work/cases"
fix=$work/fixtures
mkdir -p "$fix"
total=0; pass=0; fail=0
failed_names=()
declare -A seen

# ---- fixtures: small but valid inputs for every command (Mugello at a 4 m step) ----
setup_fixtures() {
  cd "$fix" || exit 1
  cp "$src/examples/data/mugello/mugello_left_3d.kml" left.kml
  cp "$src/examples/data/mugello/mugello_right_3d.kml" right.kml
  cp "$src/examples/vehicles/supersport.yaml" veh.yaml
  "$rbl" road build left.kml right.kml --step 4 -o road.csv > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }
  "$rbl" road build left.kml right.kml --step 4 --2d -o road2d.csv > /dev/null 2>&1 || { echo "setup: 2d road failed"; exit 1; }
  printf 's_m,n_m\n0,0.5\n1300,0.5\n2600,-0.5\n3900,0.5\n' > path.csv
  "$rbl" lap --road road.csv --vehicle veh.yaml --step 4 -o channels.csv > /dev/null 2>&1 || { echo "setup: lap failed"; exit 1; }
  # a "logged" lap at 4 Hz from the simulated one (as examples/telemetry_job.sh)
  awk -F, 'BEGIN { OFS = ","; print "time_s,speed_kph,x_m,y_m"; next_t = 0.1 }
    NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
    { t = $col["t_s"]; if (t >= next_t) { print t, $col["v_mps"] * 3.6, $col["x_m"], $col["y_m"]; next_t += 0.25 } }' \
    channels.csv > logged.csv
  cat > spec.yaml <<EOF
circuits:
  - name: mugello
    ribbon: road.csv
vehicles:
  - file: veh.yaml
axes:
  - key: chassis.mass
    values: [255]
levels: [0]
step: 4
EOF
  "$rbl" sweep spec.yaml -o part.csv --jobs 1 --quiet > /dev/null 2>&1 || { echo "setup: sweep failed"; exit 1; }
  echo "plain" > plain.txt
  cd "$work" || exit 1
}

# what a folder holds: every entry's type, name, inode, mode, link target and, for files, contents
snapshot() {
  (cd "$1" && find . -printf '%y %p %i %m %l\n' | sort && find . -type f -exec md5sum {} + | sort -k 2)
}

# hcase NAME EXIT PATTERN [--setup 'SHELL'] -- ARGUMENTS...
hcase() {
  local name=$1 want=$2 pat=$3 setup=""
  shift 3
  if [ "${1:-}" = "--setup" ]; then setup=$2; shift 2; fi
  [ "${1:-}" = "--" ] && shift
  # shellcheck disable=SC2053
  [[ $name == $only ]] || return 0
  total=$((total + 1))
  local dir=$work/cases/$name
  if [ -n "${seen[$name]:-}" ]; then
    fail=$((fail + 1)); echo "FAIL $name: a second case of that name (case names must be unique)"; return 0
  fi
  seen[$name]=1
  mkdir -p "$dir" && cp -a "$fix/." "$dir/"
  if [ -n "$setup" ]; then (cd "$dir" && eval "$setup") > /dev/null 2>&1; fi
  snapshot "$dir" > "$dir.before"
  (cd "$dir" && timeout "${HOSTILE_TIMEOUT:-120}" "$rbl" "$@" > "$dir.out" 2> "$dir.err")
  local code=$?
  snapshot "$dir" > "$dir.after"
  local lines why=""
  lines=$(wc -l < "$dir.err")
  [ "$code" -eq 124 ] && why="timed out"
  [ -z "$why" ] && [ "$code" -ne "$want" ] && why="exit $code, expected $want"
  [ -z "$why" ] && [ "$lines" -ne 1 ] && why="$lines lines on stderr, expected 1"
  [ -z "$why" ] && ! grep -q '^ribbonlap' "$dir.err" && why="stderr does not start with 'ribbonlap'"
  [ -z "$why" ] && ! grep -qF -- "$pat" "$dir.err" && why="stderr lacks '$pat'"
  [ -z "$why" ] && ! cmp -s "$dir.before" "$dir.after" && why="files created or changed: $(diff "$dir.before" "$dir.after" | grep '^[<>]' | head -3 | tr '\n' ' ')"
  if [ -z "$why" ]; then
    pass=$((pass + 1))
    rm -rf "$dir" "$dir.before" "$dir.after" "$dir.out" "$dir.err"
  else
    fail=$((fail + 1))
    failed_names+=("$name")
    echo "FAIL $name: $why"
    echo "    ribbonlap $*"
    head -3 "$dir.err" | sed 's/^/    stderr: /'
  fi
}

setup_fixtures
for cases in "$src"/tests/hostile/cases_*.sh; do
  # shellcheck source=/dev/null
  . "$cases"
done
echo "hostile: $total cases, $pass passed, $fail failed"
[ "$fail" -gt 0 ] && echo "failed: ${failed_names[*]}"
[ "$total" -gt 0 ] && [ "$fail" -eq 0 ]
