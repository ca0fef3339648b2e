#!/usr/bin/env bash
# The sweep example: mass x power x lateral grip of the Supersport on Mugello at Level 1 (27 cases), and the
# sensitivity of the lap time to every vehicle parameter on the same ribbon, with its tornado plot.
# usage: examples/sweep_job.sh RIBBONLAP OUT
set -euo pipefail
rbl=${1:?path to the ribbonlap program}
out=${2:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
# a fresh table: sweep refuses to extend a table written from other inputs (the example may have changed)
rm -f "$out/sweep.csv" "$out/sweep.csv.partial"
"$rbl" sweep "$here/sweep/mugello_level1.yaml" -o "$out/sweep.csv" --quiet
# the fastest and the slowest case: case, mass, torque_scale, mu_y, lap time
awk 'NR > 2' "$out/sweep.csv" | sort -t, -k10,10g | sed -n '1p;$p' | cut -d, -f1,7-10
"$rbl" road build "$here/data/mugello/mugello_left_3d.kml" "$here/data/mugello/mugello_right_3d.kml" \
  -o "$out/mugello_ribbon.csv" > /dev/null
"$rbl" sensitivity --road "$out/mugello_ribbon.csv" --vehicle "$here/vehicles/supersport.yaml" --jerk long \
  -o "$out/sensitivity.csv" --plot "$out/tornado.png" --quiet
echo "sweep job done: results in $out"
