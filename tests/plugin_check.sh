#!/usr/bin/env bash
# Pay only for what you use: a lap on a ribbon loads no plugin and few libraries; each command that needs a
# plugin (geographic input, plots, the server) loads it, and without it stops with one line and exit 2.
# usage: plugin_check.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -uo pipefail
cli=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work/empty" "$work/broken"
passed=0; failed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }
bad() { echo "FAILED: $*"; failed=$((failed + 1)); }
data=$src/examples/data/mugello
vehicle=$src/examples/vehicles/supersport.yaml

# the ribbon, with the geo plugin where the build put it
"$cli" road build "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" --2d -o "$work/road.csv" > /dev/null 2>&1 \
  && ok "road build from KML through libribbonlap-geo.so" || bad "road build with the plugins in place"

# a fixed-path lap on a ribbon: no plugin, and the libraries the dynamic loader initialises are counted
LD_DEBUG=libs "$cli" lap --road "$work/road.csv" --vehicle "$vehicle" --integrator grid > "$work/lap.out" 2> "$work/lap.libs"
inits=$(grep "calling init:" "$work/lap.libs" | grep -v -c -E "libasan|libubsan|liblsan")  # (not the sanitizers' runtimes)
plugins=$(grep "calling init:" "$work/lap.libs" | grep -c -E "libribbonlap-|libgdal|libproj|libplplot|libmicrohttpd|libjansson|libfcl|liboctomap" || true)
[ "$plugins" -eq 0 ] && [ "$inits" -le 20 ] && grep -q "^lap time" "$work/lap.out" \
  && ok "lap on a ribbon: $inits libraries initialised, no plugin, no GDAL/PROJ/PLplot/FCL/libmicrohttpd" \
  || bad "lap on a ribbon initialised $inits libraries, $plugins of them plugins or their libraries"

printf 's_m,n_m\n0,0.5\n1000,0.5\n2000,0.5\n3000,0.5\n' > "$work/line.csv"
# RIBBONLAP_PLUGIN_DIR=empty: each plugin-needing command stops with one line naming the plugin, exit 2
expect_missing() { # NAME PLUGIN OUTPUT COMMAND...
  local name=$1 plugin=$2 output=$3; shift 3
  RIBBONLAP_PLUGIN_DIR=$work/empty "$@" > /dev/null 2> "$work/$name.err"
  local code=$? lines; lines=$(wc -l < "$work/$name.err")
  if [ "$code" -eq 2 ] && [ "$lines" -eq 1 ] && grep -q "^ribbonlap: $plugin: .*needs this plugin: not found (looked in $work/empty)" "$work/$name.err" \
     && { [ -z "$output" ] || [ ! -e "$output" ]; }; then
    ok "$name without $plugin: exit 2, one line: $(cut -c1-110 "$work/$name.err")..."
  else
    bad "$name without $plugin: exit $code, $lines line(s): $(cat "$work/$name.err")"
  fi
}
expect_missing "road build (KML)" libribbonlap-geo.so "$work/x.csv" \
  "$cli" road build "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" -o "$work/x.csv"
expect_missing "lap --plot-dir" libribbonlap-plot.so "$work/plots/lap_speed.png" \
  "$cli" lap --road "$work/road.csv" --vehicle "$vehicle" --integrator grid --plot-dir "$work/plots"
expect_missing "check" libribbonlap-fcl.so "" \
  "$cli" check --road "$work/road.csv" --vehicle "$vehicle" --path "$work/line.csv"
expect_missing "serve" libribbonlap-serve.so "" \
  "$cli" serve --road "$work/road.csv" --vehicle "$vehicle" --port 0
# (the MPI mode only where it was built: the plugin beside the others)
[ -e "$(dirname "$cli")/../libribbonlap-mpi.so" ] && expect_missing "sweep under mpirun" libribbonlap-mpi.so "$work/sweep.csv" \
  env OMPI_COMM_WORLD_SIZE=1 OMPI_COMM_WORLD_RANK=0 "$cli" sweep "$src/examples/sweep/mugello_level1.yaml" -o "$work/sweep.csv"
# and the lap itself needs none
RIBBONLAP_PLUGIN_DIR=$work/empty "$cli" lap --road "$work/road.csv" --vehicle "$vehicle" --integrator grid > /dev/null 2>&1 \
  && ok "lap on a ribbon without any plugin" || bad "lap on a ribbon without plugins failed"

# a file that is there but does not load: dlopen's reason, one line, exit 2
head -c 4096 /dev/zero > "$work/broken/libribbonlap-geo.so"
RIBBONLAP_PLUGIN_DIR=$work/broken "$cli" road build "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" -o "$work/y.csv" \
  > /dev/null 2> "$work/broken.err"
code=$?
[ "$code" -eq 2 ] && [ "$(wc -l < "$work/broken.err")" -eq 1 ] && grep -q "libribbonlap-geo.so: .*invalid ELF header" "$work/broken.err" \
  && ok "a broken plugin: exit 2, dlopen's reason on one line" || bad "broken plugin: exit $code: $(cat "$work/broken.err")"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
