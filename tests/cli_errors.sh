#!/usr/bin/env bash
# Bad input across all commands: a missing file, an empty file, a file of the wrong kind, a NaN and a value
# out of range each exit with code 2 and one line "ribbonlap: <file>...: <what>, expected <what>" on stderr,
# and leave no output file (nor a temporary .rbl-* one) behind. Also --help/--version and the malformed-CSV
# row number.
# usage: cli_errors.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -u
rbl=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
pass=0; fail=0
veh=$src/examples/vehicles/supersport.yaml

# a small valid ribbon to test against
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" \
  -o road.csv --step 4 > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }

# expect_fail NAME OUTPUT_FILE PATTERN -- command...
expect_fail() {
  local name=$1 out=$2 pat=$3; shift 4
  rm -f "$out"
  "$@" > stdout.txt 2> stderr.txt
  local code=$?
  local lines; lines=$(wc -l < stderr.txt)
  if [ "$code" -eq 2 ] && [ "$lines" -eq 1 ] && grep -q "^ribbonlap" stderr.txt && grep -q -- "$pat" stderr.txt \
     && [ ! -e "$out" ] && ! compgen -G "$out.tmp.*" > /dev/null && ! compgen -G ".rbl-*" > /dev/null; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $name: exit $code, $lines stderr line(s), output left: $( [ -e "$out" ] && echo yes || echo no )"
    sed 's/^/    /' stderr.txt | head -5
  fi
}

printf 'x_m,y_m\n' > empty_rows.csv
: > empty.csv
printf 'kind: motorcycle\n' > notaroad.csv
awk -F, 'BEGIN{OFS=","} /^[0-9]/{n++; if(n==3){$2="nan"}} {print}' road.csv > nan_road.csv
awk 'NR==10{$0="1,2,3"}1' road.csv > malformed.csv
printf 's_m,n_m\n0,0\n10,nan\n20,0\n30,0\n' > nan_path.csv
printf 's_m,n_m\n0,0\n10,50\n20,0\n30,0\n' > far_path.csv
# racing lines of plan positions (x_m,y_m): too few points, a NaN, a line nowhere near the road
printf 'x_m,y_m\n0,0\n10,0\n10,10\n' > xy_short.csv
printf 'x_m,y_m\n0,0\n10,0\nnan,10\n0,10\n' > xy_nan.csv
printf 'x_m,y_m\n50000,50000\n50010,50000\n50010,50010\n50000,50010\n' > xy_far.csv
sed 's/  mass: 255 /  mass: -3 /' "$veh" > neg_mass.yaml
printf '' > empty.yaml

for cmd in "road info" "lap --vehicle $veh --road" "optimize --vehicle $veh -o out.csv --road" "check --vehicle $veh --path far_path.csv --road"; do
  name=${cmd%% *}
  # shellcheck disable=SC2086
  expect_fail "$name missing" out.csv "missing.csv" -- "$rbl" $cmd missing.csv
  # shellcheck disable=SC2086
  expect_fail "$name empty" out.csv "empty.csv" -- "$rbl" $cmd empty.csv
  # shellcheck disable=SC2086
  expect_fail "$name wrong kind" out.csv "notaroad.csv" -- "$rbl" $cmd notaroad.csv
  # shellcheck disable=SC2086
  expect_fail "$name nan" out.csv "nan_road.csv" -- "$rbl" $cmd nan_road.csv
done
# the malformed CSV row: the right row number
expect_fail "road info malformed row" none "malformed.csv:10:" -- "$rbl" road info malformed.csv
# road build
expect_fail "road build missing" built.csv "missing_left.kml" -- "$rbl" road build missing_left.kml missing_right.kml -o built.csv
expect_fail "road build empty" built.csv "empty.csv" -- "$rbl" road build empty.csv -o built.csv
expect_fail "road build wrong kind" built.csv "notaroad.csv" -- "$rbl" road build notaroad.csv -o built.csv
expect_fail "road build nan" built.csv "nan" -- "$rbl" road build nan_road.csv -o built.csv
expect_fail "road build step range" built.csv "step" -- "$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o built.csv --step 0
expect_fail "road build dem not raster" built.csv "empty.csv" -- "$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o built.csv --dem empty.csv
# road inputs of issue 14/20: plausibility with --strict, bad selections, mixed elevation, header-only files,
# ribbons that cross themselves (refused at read by every command), the comparison of two ribbons
awk 'BEGIN{print "x_m,y_m,z_m"; R=200; L=2*3.14159265*R; for(i=0;i<63;i++){s=L*i/63; a=s/R; h=int(s/120)*120;
  z=20*sin(2*3.14159265*h/L); printf "%.3f,%.3f,%d\n", R*cos(a), R*sin(a), (z<0?-int(-z+0.5):int(z+0.5))}}' > stairs.csv
expect_fail "road build strict staircase" built.csv "staircase\|crest\|pitch" -- "$rbl" road build stairs.csv --width 12 --step 4 -o built.csv --strict
"$rbl" road build stairs.csv --width 12 --step 4 -o stairs_road.csv > /dev/null 2>&1
expect_fail "road info strict" none "stairs_road.csv" -- "$rbl" road info stairs_road.csv --strict
expect_fail "road build camber value" built.csv "camber" -- "$rbl" road build stairs.csv --width 12 -o built.csv --camber tilted
expect_fail "road build part value" built.csv "part" -- "$rbl" road build stairs.csv --width 12 -o built.csv --part first
expect_fail "road build g-floor and radius" built.csv "exclude" -- "$rbl" road build stairs.csv --width 12 -o built.csv --g-floor 0.3 --min-vertical-radius 500
printf 'lat,lon,elev\n' > header_only.csv
expect_fail "road build header-only edge" built.csv "header_only.csv" -- "$rbl" road build header_only.csv "$src/examples/data/mugello/mugello_right_3d.kml" -o built.csv
expect_fail "road build feature missing" built.csv "no line feature named" -- "$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o built.csv --feature pitlane
awk 'BEGIN{print "x_m,y_m"; for(i=0;i<400;i++){a=2*3.14159265*i/400; printf "%.3f,%.3f\n", 300*sin(2*a), 200*sin(a)}}' > eight.csv
expect_fail "road build figure-8 undeclared" built.csv "crosses itself" -- "$rbl" road build eight.csv --width 10 --2d --step 4 -o built.csv
"$rbl" road build eight.csv --width 10 --2d --step 4 --allow-crossing -o eight_road.csv > /dev/null 2>&1 || { echo "FAIL figure-8 with --allow-crossing"; fail=$((fail + 1)); }
sed 's/; crossing=allowed//' eight_road.csv > eight_bare.csv
expect_fail "road info crossing ribbon" none "crosses itself" -- "$rbl" road info eight_bare.csv
expect_fail "lap crossing ribbon" ch.csv "crosses itself" -- "$rbl" lap --road eight_bare.csv --vehicle "$veh" -o ch.csv
expect_fail "optimize crossing ribbon" out.csv "crosses itself" -- "$rbl" optimize --road eight_bare.csv --vehicle "$veh" -o out.csv
if "$rbl" road info eight_road.csv > /dev/null 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL declared figure-8 refused"; fi
expect_fail "road compare one file" none "two ribbon files" -- "$rbl" road compare road.csv -o cmp
expect_fail "road compare other track" none "same track" -- "$rbl" road compare road.csv eight_road.csv -o cmp
# TUM's Las Vegas ribbon closes without a phantom corner: Level 0 on their line within 0.02 s of their 27.12 s
lv=$src/../shared/data/tumrt-sampling-3d
if [ -f "$lv/track_data_smoothed/lvms_3d_smoothed.csv" ]; then
  t=$("$rbl" lap --road "$lv/track_data_smoothed/lvms_3d_smoothed.csv" --path "$lv/global_racing_lines/lvms_3d_dallaraAV21_gg_0.1.csv" \
      --vehicle "$src/examples/vehicles/av21_ggg.yaml" 2> /dev/null | awk '/^lap time/{print $3}')
  if awk -v t="$t" 'BEGIN{exit !(t > 27.10 && t < 27.14)}'; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL LVMS lap $t s, expected 27.12 +- 0.02 s"; fi
else
  echo "skipped: the LVMS lap ($lv absent)"
fi
# envelope
expect_fail "envelope missing" table.csv "missing.yaml" -- "$rbl" envelope --vehicle missing.yaml -o table.csv
expect_fail "envelope empty" table.csv "empty.yaml" -- "$rbl" envelope --vehicle empty.yaml -o table.csv
expect_fail "envelope wrong kind" table.csv "road.csv" -- "$rbl" envelope --vehicle road.csv -o table.csv
expect_fail "envelope negative mass" table.csv "chassis.mass = -3" -- "$rbl" envelope --vehicle neg_mass.yaml -o table.csv
expect_fail "envelope query nan" table.csv "query" -- "$rbl" envelope --vehicle "$veh" --query nan,9.81,0
# lap with bad vehicle / path
expect_fail "lap negative mass" ch.csv "chassis.mass" -- "$rbl" lap --road road.csv --vehicle neg_mass.yaml -o ch.csv
# a bad --set value names the option, not the (valid) file
expect_fail "lap --set negative mass" ch.csv "^ribbonlap: --set chassis.mass=-5: chassis.mass = -5" -- "$rbl" lap --road road.csv --vehicle "$veh" --set chassis.mass=-5 -o ch.csv
expect_fail "lap --set unknown key" ch.csv "^ribbonlap: --set chassis.mas=200: unknown vehicle key" -- "$rbl" lap --road road.csv --vehicle "$veh" --set chassis.mas=200 -o ch.csv
expect_fail "lap path nan" ch.csv "nan_path.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path nan_path.csv -o ch.csv
expect_fail "lap path off road" ch.csv "far_path.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path far_path.csv -o ch.csv
expect_fail "lap xy path short" ch.csv "xy_short.csv: 3 points" -- "$rbl" lap --road road.csv --vehicle "$veh" --path xy_short.csv -o ch.csv
expect_fail "lap xy path nan" ch.csv "xy_nan.csv:4: column x_m" -- "$rbl" lap --road road.csv --vehicle "$veh" --path xy_nan.csv -o ch.csv
expect_fail "lap xy path far" ch.csv "xy_far.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path xy_far.csv -o ch.csv
expect_fail "lap step range" ch.csv "step" -- "$rbl" lap --road road.csv --vehicle "$veh" --step 1000 -o ch.csv
expect_fail "lap jerk value" ch.csv "jerk" -- "$rbl" lap --road road.csv --vehicle "$veh" --jerk sometimes -o ch.csv
expect_fail "lap integrator value" ch.csv "integrator" -- "$rbl" lap --road road.csv --vehicle "$veh" --integrator rk4 -o ch.csv
expect_fail "lap omega-rate value" ch.csv "omega-rate" -- "$rbl" lap --road road.csv --vehicle "$veh" --omega-rate central -o ch.csv
expect_fail "lap geometry value" ch.csv "geometry" -- "$rbl" lap --road road.csv --vehicle "$veh" --geometry twisted -o ch.csv
expect_fail "lap exact without wdot" ch.csv "no-wdot" -- "$rbl" lap --road road.csv --vehicle "$veh" --geometry exact --no-wdot -o ch.csv
expect_fail "lap cog-terms without a CoG" ch.csv "CoG height" -- "$rbl" lap --road road.csv --vehicle "$src/examples/vehicles/grto_ggv.yaml" --cog-terms -o ch.csv
expect_fail "lap explicit at Level 1" ch.csv "explicit" -- "$rbl" lap --road road.csv --vehicle "$veh" --integrator explicit --jerk long -o ch.csv
expect_fail "optimize margin range" out.csv "margin" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --margin -1
expect_fail "optimize margin too wide" out.csv "narrower" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --margin 6
expect_fail "optimize hessian-every" out.csv "hessian-every" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --hessian-every -3
expect_fail "optimize knots range" out.csv "knots" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --knots 0.5
expect_fail "optimize init-stages with init-warm" out.csv "not both" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --init-stages --init-warm
# optimize checks every output before the work starts: a missing folder, a folder for a file, an input as output
expect_fail "optimize -o missing folder" nodir/out.csv "does not exist" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o nodir/out.csv
expect_fail "optimize -o a folder" out.csv "names a folder" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o .
expect_fail "optimize --summary missing folder" out.csv "does not exist" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --summary nodir/s.json
expect_fail "optimize --plot-dir under a file" out.csv "not a folder" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o out.csv --plot-dir road.csv/plots
cp road.csv road_copy.csv
expect_fail "optimize -o its road" none "names the input of --road" -- "$rbl" optimize --road road_copy.csv --vehicle "$veh" -o ./road_copy.csv
if cmp -s road.csv road_copy.csv; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL optimize -o its road: the road was changed"; fi
expect_fail "check jerk value" none "jerk" -- "$rbl" check --road road.csv --vehicle "$veh" --path far_path.csv --jerk half
expect_fail "unknown command" none "unknown command" -- "$rbl" fly
expect_fail "unknown option" none "unknown option" -- "$rbl" lap --road road.csv --vehicle "$veh" --speed 3
# a slip of one or two characters is answered with the option meant (and only then)
expect_fail "misspelt option" line.csv "unknown option --multistart (did you mean --multi-start?)" -- "$rbl" optimize --road road.csv --vehicle "$veh" --multistart -o line.csv
expect_fail "misspelt option" ch.csv "unknown option --sumary (did you mean --summary?)" -- "$rbl" lap --road road.csv --vehicle "$veh" --sumary s.json -o ch.csv
expect_fail "far from any option" none "unknown option --speed, expected" -- "$rbl" lap --road road.csv --vehicle "$veh" --speed 3

# plots and reports
expect_fail "lap report format" ch.csv "report" -- "$rbl" lap --road road.csv --vehicle "$veh" -o ch.csv --report r.docx
expect_fail "lap units" ch.csv "units" -- "$rbl" lap --road road.csv --vehicle "$veh" -o ch.csv --units mph
expect_fail "lap sectors" ch.csv "sectors" -- "$rbl" lap --road road.csv --vehicle "$veh" -o ch.csv --sectors 3000,1000
expect_fail "lap sectors beyond the lap" ch.csv "sectors" -- "$rbl" lap --road road.csv --vehicle "$veh" -o ch.csv --sectors 9000
expect_fail "study report format" study_out/study.csv "report" -- "$rbl" study --vehicle "$veh" --road road.csv --road road.csv -o study_out --report r.txt
expect_fail "envelope units" table.csv "units" -- "$rbl" envelope --vehicle "$veh" -o table.csv --units furlongs

# telemetry: a logged lap generated from a simulated one (4 Hz), then inputs that do not belong together
"$rbl" lap --road road.csv --vehicle "$veh" -o sim.csv > /dev/null
awk -F, 'BEGIN { OFS = ","; print "time_s,speed_kph,x_m,y_m" } /^#/ { next } !h++ { for (i = 1; i <= NF; ++i) c[$i] = i; next }
  { t = $c["t_s"]; if (t >= nt) { print t, $c["v_mps"] * 3.6, $c["x_m"], $c["y_m"]; nt += 0.25 } }' sim.csv > logged.csv
awk -F, 'BEGIN { OFS = "," } NR == 1 { print; next } { $3 += 10000; print }' logged.csv > far.csv
awk -F, 'BEGIN { OFS = "," } NR == 1 { print; next } { x = $3; $3 = -$4; $4 = x; print }' logged.csv > rotated.csv
awk -F, 'BEGIN { OFS = ","; print "time_s,speed_kph,x_m,y_m" } NR > 1 { print $1, $2 / 3.6, $3, $4 }' logged.csv > mps_as_kmh.csv
awk -F, 'NR == 1 || $1 < 40' logged.csv > partial.csv
printf 'time,lat,lon\n0,43.9976,11.3714\n1,43.9977,11.3716\n2,43.9978,11.3718\n3,43.9979,11.3720\n' > latlon.csv
awk -F, 'BEGIN { OFS = "," } /^#/ { next } { print $2, $3, $11 < 0 ? -$11 : $11 }' road.csv | sed '1s/.*/x_m,y_m,w_tr_left_m/' > centre.csv
"$rbl" road build centre.csv --no-fit --width 10 -o local_road.csv > /dev/null 2>&1
expect_fail "telemetry log 10 km away" tele/telemetry.csv "km beyond the edges" -- "$rbl" telemetry --road road.csv --log far.csv -o tele
expect_fail "telemetry log in a rotated frame" tele/telemetry.csv "add --register" -- "$rbl" telemetry --road road.csv --log rotated.csv -o tele
expect_fail "telemetry simulated lap against a log in another frame" tele/telemetry.csv "sim.csv: " -- "$rbl" telemetry --log rotated.csv --against sim.csv -o tele
expect_fail "telemetry speed in the wrong unit" tele/telemetry.csv "m/s read as km/h" -- "$rbl" telemetry --road road.csv --log mps_as_kmh.csv -o tele
expect_fail "telemetry part of a lap" tele/telemetry.csv "covers only part" -- "$rbl" telemetry --road road.csv --log partial.csv -o tele
expect_fail "telemetry lat/lon on a ribbon without a georeference" tele/telemetry.csv "no georeference" -- "$rbl" telemetry --road local_road.csv --log latlon.csv -o tele
expect_fail "telemetry register without a road" tele/telemetry.csv "needs --road" -- "$rbl" telemetry --register --log logged.csv -o tele
expect_fail "telemetry lap number" tele/telemetry.csv "lap" -- "$rbl" telemetry --road road.csv --log logged.csv -o tele --lap 0
expect_fail "telemetry tolerance" tele/telemetry.csv "tolerance" -- "$rbl" telemetry --road road.csv --log logged.csv -o tele --tolerance -1
expect_fail "telemetry sectors" tele/telemetry.csv "sectors" -- "$rbl" telemetry --road road.csv --log logged.csv -o tele --sectors 200,100
expect_fail "telemetry report format" tele/telemetry.csv "report" -- "$rbl" telemetry --road road.csv --log logged.csv -o tele --report r.png
# the good inputs pass, registered or not
if "$rbl" telemetry --road road.csv --log logged.csv --against sim.csv -o tele > /dev/null 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL telemetry on good inputs"; fi
if "$rbl" telemetry --road road.csv --register --log rotated.csv -o tele_reg > stdout.txt 2>&1 && grep -q "registered onto the road" stdout.txt; then
  pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL telemetry --register"; sed 's/^/    /' stdout.txt | head -3; fi

# help and version succeed
for c in "--help" "--version" "road --help" "road compare --help" "envelope --help" "lap --help" "optimize --help" "check --help" "telemetry --help" "study --help"; do
  # shellcheck disable=SC2086
  if "$rbl" $c > /dev/null 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $c"; fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
