#!/usr/bin/env bash
# The main job on the bundled example: fastest-lap's Mugello 3D KML edges -> ribbon -> the Supersport bike's
# lap (and, when the optimiser is built, its optimised racing line), with the plots and the one-page report
# (mugello_report.pdf) in OUT.
# usage: examples/main_job.sh RIBBONLAP OUT
set -euo pipefail
rbl=${1:?path to the ribbonlap program}
out=${2:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
"$rbl" road build "$here/data/mugello/mugello_left_3d.kml" "$here/data/mugello/mugello_right_3d.kml" \
  -o "$out/mugello_ribbon.csv" --report "$out/mugello_road_report.json"
# RBL_QUICK=1 (the CTest run) caps the optimiser's iterations
iters=${RBL_QUICK:+--max-iter 3}
if "$rbl" --help | grep -q '^  optimize'; then
  # shellcheck disable=SC2086
  # the line is optimised for the Level it is evaluated at: a Level-0 line ignores the lateral-jerk cap and
  # comes out 12 s slower at Level 1
  "$rbl" optimize --road "$out/mugello_ribbon.csv" --vehicle "$here/vehicles/supersport.yaml" --jerk long \
    -o "$out/mugello_line.csv" --summary "$out/mugello_optimize.json" --plot-dir "$out" $iters
  "$rbl" lap --road "$out/mugello_ribbon.csv" --vehicle "$here/vehicles/supersport.yaml" \
    --path "$out/mugello_line.csv" --jerk long -o "$out/mugello_channels.csv" --summary "$out/mugello_lap.json" \
    --plot-dir "$out" --report "$out/mugello_report.pdf"
  # one line, one number: lap on the written line gives the lap time optimize reported (to 1e-5), and check at
  # the same Level finds the body clear of the walls
  t_opt=$(sed -n 's/^  "lap_time_s": \(.*\),$/\1/p' "$out/mugello_optimize.json")
  t_lap=$(sed -n 's/^  "lap_time_s": \(.*\),$/\1/p' "$out/mugello_lap.json")
  awk -v a="$t_opt" -v b="$t_lap" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d;
    printf "round trip: optimize %s s, lap --path %s s (relative %.1e)\n", a, b, d; exit !(d <= 1e-5) }'
  "$rbl" check --road "$out/mugello_ribbon.csv" --vehicle "$here/vehicles/supersport.yaml" \
    --path "$out/mugello_line.csv" --jerk long
else
  "$rbl" lap --road "$out/mugello_ribbon.csv" --vehicle "$here/vehicles/supersport.yaml" \
    -o "$out/mugello_channels.csv" --summary "$out/mugello_lap.json" --plot-dir "$out" --report "$out/mugello_report.pdf"
fi
echo "main job done: results in $out"
