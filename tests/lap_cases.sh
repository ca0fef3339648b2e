#!/usr/bin/env bash
# ribbonlap lap on inputs that used to give a plausible wrong lap with exit 0 (issues 13 and 20):
#  - a path that leaves the road between its file's points is exit 2 naming the stations (or, with
#    --off-road warn, a lap with a path_off_road warning in the summary);
#  - a path file covering more than one lap is exit 2 naming the row;
#  - --v-start is a lap from that speed at s = 0 on open roads and closed circuits, equal between CVODE and the
#    station grid to 1e-4 at Levels 0-1 (2e-4 at Level 2), slower than the flying lap, and ordered by Level;
#  - the summary carries each warning's count, first and worst station (low_load with its minimum g~).
# usage: lap_cases.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -u
rbl=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
pass=0; fail=0
veh=$src/examples/vehicles/supersport.yaml
kml="$src/examples/data/mugello/mugello_left_3d.kml $src/examples/data/mugello/mugello_right_3d.kml"
"$rbl" road build $kml -o closed.csv > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }
"$rbl" road build $kml --open -o open.csv > /dev/null 2>&1 || { echo "setup: open road build failed"; exit 1; }

check() { # NAME CONDITION-EXIT-CODE (0 = passed) MESSAGE
  if [ "$2" -eq 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $1: $3"; fi
}
lap_time() { "$rbl" lap "$@" | awk '/^lap time/{print $3}'; }
# rel_close A B TOL: |A/B - 1| <= TOL
rel_close() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a/b-1; if(d<0)d=-d; exit !(d<=t)}'; }

# a 4-point path: every point inside the edges, the periodic spline between them not (Mugello is 9.7 m wide at
# 1300 m): exit 2 with the stations, or a warning with --off-road warn
printf 's_m,n_m\n0,0\n1312,4.5\n2625,-4.5\n3937,4.5\n' > four.csv
"$rbl" lap --road closed.csv --path four.csv --vehicle "$veh" > out.txt 2> err.txt; code=$?
grep -q "leaves the road at [0-9]* of [0-9]* stations: first at s = .* m, worst .* m beyond the edge at s = " err.txt
check off_road_exit "$(( code != 2 || $? ))" "exit $code: $(cat err.txt)"
"$rbl" lap --road closed.csv --path four.csv --vehicle "$veh" --off-road warn --summary warn.json > out.txt 2> err.txt
code=$?
grep -q "^warning     path_off_road: [0-9]* stations" out.txt && grep -q '"path_off_road": {"count": ' warn.json
check off_road_warn "$(( code != 0 || $? ))" "exit $code: $(head -3 out.txt err.txt)"

# a path file covering three laps: exit 2 naming the first row past one lap
awk 'BEGIN{print "s_m,n_m"; for (k = 0; k < 3; ++k) for (s = 0; s < 5249; s += 50) printf "%.3f,0.5\n", k * 5249.4936 + s}' \
  > three_laps.csv
"$rbl" lap --road closed.csv --path three_laps.csv --vehicle "$veh" > out.txt 2> err.txt; code=$?
grep -q "three_laps.csv:[0-9]*: s = .* m is past one lap" err.txt
check three_laps "$(( code != 2 || $? ))" "exit $code: $(cat err.txt)"

# --v-start: CVODE and the grid agree to 1e-4 at every Level, on the open and the closed road, from rest and
# from 20 m/s; the lap from rest is slower than from 20 m/s, which is slower than the flying lap; T2 >= T1 >= T0
for road in open closed; do
  fly=$(lap_time --road $road.csv --vehicle "$veh")
  for vs in 0 20; do
    prev=0
    for level in none long full; do
      tc=$(lap_time --road $road.csv --vehicle "$veh" --v-start $vs --jerk $level)
      tg=$(lap_time --road $road.csv --vehicle "$veh" --v-start $vs --jerk $level --integrator grid)
      # (Level 2: 2e-4, the two integrators' own difference on the flying lap is 1.6e-4 there)
      tol=1e-4; [ "$level" = full ] && tol=2e-4
      rel_close "$tc" "$tg" $tol; check "v_start_${road}_${vs}_$level" $? "CVODE $tc s against grid $tg s"
      awk -v a="$tc" -v b="$prev" 'BEGIN{exit !(a >= b * (1 - 1e-9))}'
      check "v_start_order_${road}_${vs}_$level" $? "Level $level $tc s below the Level before, $prev s"
      prev=$tc
      [ "$level" = none ] && eval "t_${vs}=$tc"
    done
  done
  awk -v a="$t_0" -v b="$t_20" -v c="$fly" 'BEGIN{exit !(a > b + 1 && b > c + 0.5)}'
  check "v_start_${road}_slower" $? "from rest $t_0 s, from 20 m/s $t_20 s, flying $fly s"
done

# warnings in the summary: count, first and worst station, the worst value and its unit; Mugello's crest on
# the main straight passes below 0.3 g (low_load), and contact-capped speed limits are their own warning
"$rbl" lap --road closed.csv --vehicle "$veh" --summary sum.json > out.txt 2> err.txt
grep -q '"low_load": {"count": [1-9][0-9]*, "first_s_m": [0-9.]*, "worst_s_m": 2[0-9][0-9]\.[0-9]*, "worst_value": [0-9.]*, "unit": "m/s^2"}' sum.json \
  && grep -q '"contact_cap": {"count": ' sum.json && grep -q "^warning     low_load: .* minimum 0\.[0-2][0-9] g at s = 2[0-9][0-9]\.[0-9] m" out.txt
check warnings_summary $? "$(grep -o '"warnings".*' sum.json)"

# crosscheck: a lap's own channel file against the lap is exact; the same speeds 1 m/s faster over 200 m are
# one interval above the QSS there, worth the time the section shows
"$rbl" lap --road closed.csv --vehicle "$veh" -o own.csv > /dev/null 2>&1
"$rbl" crosscheck --road closed.csv --ocp own.csv --vehicle "$veh" --summary cc.json > cc.txt 2> err.txt
code=$?
grep -q '"dv_rms_mps": 0,\|"dv_rms_mps": [0-9.]*e-[0-9]*,' cc.json && grep -q '"stations_above": 0,' cc.json \
  && grep -q '"stations_below": 0,' cc.json
check crosscheck_self "$(( code != 0 || $? ))" "exit $code: $(head -3 cc.txt err.txt)"
awk -F, '/^#/ {print; next} !h++ {for (k = 1; k <= NF; ++k) if ($k == "v_mps") c = k; print; next}
         {if ($1 >= 3000 && $1 < 3200) $c += 1.0; print}' OFS=, own.csv > faster.csv
"$rbl" crosscheck --road closed.csv --ocp faster.csv --vehicle "$veh" --summary cc2.json -o cc2.csv --plot-dir ccp \
  > cc2.txt 2> err.txt
code=$?
grep -q '"above": {"intervals": 1, "largest": \[{"s0_m": 3000\.[0-9]*, "s1_m": 3199\.[0-9]*, "peak_mps": 1\.0' cc2.json \
  && grep -q '"s0_m": 3000, "dv_mean_mps": 1\.0000, "dt_s": -0\.[0-9]*' cc2.json && [ -s ccp/crosscheck_speed.png ] \
  && [ "$(wc -l < cc2.csv)" -gt 5000 ]
check crosscheck_faster "$(( code != 0 || $? ))" "exit $code: $(grep -o '"above": {[^]]*' cc2.json) $(cat err.txt)"
# bad input: an OCP file without a speed column
printf 's,n\n0,0\n10,0\n20,0\n30,0\n' > nov.csv
"$rbl" crosscheck --road closed.csv --ocp nov.csv --vehicle "$veh" > out.txt 2> err.txt; code=$?
grep -q "nov.csv: missing the v column" err.txt
check crosscheck_no_v "$(( code != 2 || $? ))" "exit $code: $(cat err.txt)"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
