#!/usr/bin/env bash
# Example 3: a telemetry comparison on data the project may ship: a "logged" lap generated from a simulated
# Mugello lap (4 Hz, 0.5 m position noise, 1 km/h speed noise), aligned to the ribbon and compared with the
# simulation it came from: gains and losses by corner and sector, plots, and a one-page HTML report.
# usage: examples/telemetry_job.sh RIBBONLAP OUT
set -euo pipefail
rbl=${1:?path to the ribbonlap program}
out=${2:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
"$rbl" road build "$here/data/mugello/mugello_left_3d.kml" "$here/data/mugello/mugello_right_3d.kml" -o "$out/mugello.csv" > /dev/null
"$rbl" lap --road "$out/mugello.csv" --vehicle "$here/vehicles/supersport.yaml" -o "$out/simulated.csv" > "$out/lap.txt"
# the logger: 4 Hz samples of t, speed (km/h) and x/y with noise (deterministic seed)
awk -F, 'BEGIN { srand(7); OFS = ","; print "time_s,speed_kph,x_m,y_m"; next_t = 0.1 }
  /^#/ { next } !h++ { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { t = $col["t_s"]; if (t >= next_t) {
      g1 = (rand() + rand() + rand() - 1.5) * 0.58; g2 = (rand() + rand() + rand() - 1.5) * 0.58; g3 = (rand() + rand() + rand() - 1.5) * 1.16
      print t, $col["v_mps"] * 3.6 + g3, $col["x_m"] + g1, $col["y_m"] + g2; next_t += 0.25 } }' \
  "$out/simulated.csv" > "$out/logged.csv"
"$rbl" telemetry --road "$out/mugello.csv" --log "$out/logged.csv" --against "$out/simulated.csv" -o "$out/telemetry" \
  --report "$out/telemetry/telemetry_report.html"
