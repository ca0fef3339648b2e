#!/usr/bin/env bash
# The plots open (PNG signature, non-trivial size), and one plot's data CSV matches the numbers it was drawn
# from: study.csv's speed of the first road against that road's own lap channels at the same distances.
# usage: plots_check.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -euo pipefail
rbl=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
veh=$src/examples/vehicles/supersport.yaml
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o 3d.csv --step 3 > /dev/null
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o 2d.csv --step 3 --2d > /dev/null
"$rbl" study --vehicle "$veh" --road 2d.csv --road 3d.csv -o study > /dev/null
"$rbl" lap --road 2d.csv --vehicle "$veh" -o lap2d.csv --plot-dir plots --plot-format svg > /dev/null
fail=0; pass=0
for f in study/*.png; do
  sig=$(od -An -tx1 -N8 "$f" | tr -d ' \n')
  size=$(stat -c %s "$f")
  if [ "$sig" = "89504e470d0a1a0a" ] && [ "$size" -gt 10000 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $f: signature $sig, $size bytes"; fi
done
for f in plots/*.svg; do
  if head -c 400 "$f" | grep -q "<svg" && [ "$(stat -c %s "$f")" -gt 10000 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $f"; fi
done
# speed of road 0 in study.csv against lap2d.csv (distance_m, v_mps), interpolated at each metre; both files
# carry 9 significant digits, so they agree to 1e-5 m/s
awk -F, '/^#/ { next } NR == FNR { if (!h1++) { for (i = 1; i <= NF; ++i) c[$i] = i; next } d[n] = $c["distance_m"]; v[n] = $c["v_mps"]; n++; next }
         !h2++ { for (i = 1; i <= NF; ++i) k[$i] = i; next }
         { x = $k["distance_m"] * scale; while (j + 1 < n && d[j + 1] < x) j++;
           if (j + 1 >= n) next; f = (x - d[j]) / (d[j + 1] - d[j]); ref = v[j] + f * (v[j + 1] - v[j]);
           diff = $k["v_mps_2d"] - ref; if (diff < 0) diff = -diff; if (diff > worst) worst = diff; m++ }
         END { printf "study.csv speed against the lap channels: %d points, largest difference %.3g m/s\n", m, worst;
               exit (m > 1000 && worst < 1e-5) ? 0 : 1 }' scale=1 lap2d.csv study/study.csv && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL study.csv values"; }
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
