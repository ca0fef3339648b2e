#!/usr/bin/env bash
# The sweep and sensitivity commands end to end on the bundled Mugello edges (4 m ribbon):
# - the table on 1 and 2 workers is the same but for run_time_s, and a row is the lap run by hand (lap --set);
# - an interrupted sweep (--max-cases, a cut last line) continues to the same table;
# - shards merged give the same table, and a missing shard is an error;
# - under mpirun with 2 ranks (when built with MPI) the table is the threaded one;
# - bad specs exit 2 with one line naming the spec, the key and the value, and leave no table behind;
# - sensitivity's central difference against one done by hand with edited vehicle files and 'lap'.
# usage: sweep_check.sh RIBBONLAP SOURCE_DIR WORK_DIR MPIEXEC|none
set -u
rbl=$1; src=$2; work=$3; mpiexec=${4:-none}
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
veh=$src/examples/vehicles/supersport.yaml
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" \
  -o road.csv --step 4 > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }
cat > spec.yaml <<EOF
circuits:
  - name: mugello
    ribbon: road.csv
    sectors: [1500, 3600]
vehicles:
  - file: $veh
axes:
  - key: chassis.mass
    values: [245, 255, 265]
  - key: engine.torque_scale
    from: 0.95
    to: 1.05
    count: 3
levels: [0, 1]
step: 2
EOF
# the table without run_time_s (the last column)
body() { sed 's/,[^,]*$//' "$1"; }

# workers: 1 and 2 give the same rows; 18 cases and a header
"$rbl" sweep spec.yaml -o t1.csv --jobs 1 --quiet > /dev/null || bad "sweep --jobs 1"
"$rbl" sweep spec.yaml -o t2.csv --jobs 2 --quiet > /dev/null || bad "sweep --jobs 2"
if [ "$(wc -l < t1.csv)" -eq 20 ] && diff <(body t1.csv) <(body t2.csv) > /dev/null; then ok; else bad "1 vs 2 workers"; fi
# a row is the lap run by hand: case 16 is Level 1, mass 265, torque_scale 1.0
row=$(awk -F, '$1 == 16' t1.csv)
"$rbl" lap --road road.csv --vehicle "$veh" --jerk long --integrator grid --step 2 --set chassis.mass=265 \
  --set engine.torque_scale=1 --summary lap16.json > /dev/null || bad "lap --set"
T_row=$(echo "$row" | cut -d, -f9); T_lap=$(sed -n 's/.*"lap_time_s": \([0-9.]*\).*/\1/p' lap16.json)
if awk -v a="$T_row" -v b="$T_lap" 'BEGIN { d = a - b; exit !(d < 1e-6 && d > -1e-6 && a > 100) }'; then ok; else
  bad "case 16: row $T_row s, lap $T_lap s"; fi
# the sectors add up to the lap time
if awk -F, 'NR > 2 { d = $9 - ($10 + $11 + $12); if (d > 1e-9 || d < -1e-9) bad = 1 } END { exit bad }' t1.csv; then ok; else
  bad "sectors do not add up"; fi

# resumption: 5 cases, the last line cut, then the rest
"$rbl" sweep spec.yaml -o r.csv --max-cases 5 --quiet > /dev/null || bad "sweep --max-cases"
if [ ! -e r.csv ] && [ "$(wc -l < r.csv.partial)" -eq 7 ]; then ok; else bad "partial run left r.csv or no journal"; fi
head -c -25 r.csv.partial > cut && mv cut r.csv.partial
out=$("$rbl" sweep spec.yaml -o r.csv --quiet)
if echo "$out" | grep -q "18 cases (14 run, 4 from earlier runs)" && [ ! -e r.csv.partial ] \
   && diff <(body t1.csv) <(body r.csv) > /dev/null; then ok; else bad "resume: $out"; fi
# a finished table is not redone
out=$("$rbl" sweep spec.yaml -o r.csv --quiet)
if echo "$out" | grep -q "(0 run, 18 from earlier runs)"; then ok; else bad "rerun: $out"; fi

# shards and merge
"$rbl" sweep spec.yaml -o s0.csv --shard 0/2 --quiet > /dev/null && "$rbl" sweep spec.yaml -o s1.csv --shard 1/2 --quiet > /dev/null \
  || bad "shards"
"$rbl" sweep merge -o m.csv s1.csv s0.csv > /dev/null || bad "merge"
if diff <(body t1.csv) <(body m.csv) > /dev/null; then ok; else bad "merged shards differ"; fi
"$rbl" sweep merge -o m1.csv s0.csv > /dev/null 2> err.txt
if [ $? -eq 2 ] && grep -q "9 of 18 cases missing" err.txt && [ ! -e m1.csv ]; then ok; else bad "merge of one shard"; fi

# MPI: 2 ranks on this machine
if [ "$mpiexec" != none ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  timeout 300 "$mpiexec" -n 2 --oversubscribe "$rbl" sweep spec.yaml -o mpi.csv --quiet > mpi.log 2>&1 || bad "mpirun: $(tail -3 mpi.log)"
  if diff <(body t1.csv) <(body mpi.csv) > /dev/null; then ok; else bad "MPI table differs from the threaded one"; fi
fi

# the 2D road of a ribbon (flattened) against 'road build --2d' of the KML edges, both fitted on the 2 m grid,
# Level 1: within 0.05 s (137.292 s and 137.275 s)
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" \
  -o road2.csv > /dev/null 2>&1 || bad "road build, 2 m"
cat > flat.yaml <<EOF
circuits:
  - name: ribbon
    ribbon: road2.csv
  - name: kml
    edges: [$src/examples/data/mugello/mugello_left_3d.kml, $src/examples/data/mugello/mugello_right_3d.kml]
vehicles:
  - file: $veh
levels: [1]
road_models: [2d]
EOF
"$rbl" sweep flat.yaml -o flat.csv --quiet > /dev/null || bad "2D sweep"
if awk -F, 'NR == 3 { a = $7 } NR == 4 { b = $7 } END { d = a - b; exit !(d < 0.05 && d > -0.05 && a > 130) }' flat.csv; then ok; else
  bad "2D of the ribbon vs 2D of the edges: $(cut -d, -f2,7 flat.csv | tail -2 | tr '\n' ' ')"; fi

# a re-optimised case (2 iterations from the minimum-curvature line): 'lap --path' on the line written by
# --lines gives the row's lap time
cat > opt.yaml <<EOF
circuits:
  - name: mugello
    ribbon: road.csv
vehicles:
  - file: $veh
axes:
  - key: chassis.mass
    values: [262]
levels: [1]
lines: [optimised]
step: 2
optimise: {warm_start: mincurv, max_iterations: 2}
EOF
"$rbl" sweep opt.yaml -o opt.csv --lines lines --quiet > /dev/null || bad "optimised sweep"
"$rbl" lap --road road.csv --vehicle "$veh" --path lines/case_0.csv --jerk long --integrator grid --step 2 \
  --set chassis.mass=262 --summary opt.json > /dev/null || bad "lap on the written line"
T_row=$(awk -F, 'NR == 3 { print $8 }' opt.csv); T_lap=$(sed -n 's/.*"lap_time_s": \([0-9.]*\).*/\1/p' opt.json)
if [ -s lines/case_0_channels.csv ] && awk -v a="$T_row" -v b="$T_lap" 'BEGIN { d = a - b; exit !(d < 1e-6 && d > -1e-6 && a > 100) }'; then
  ok; else bad "optimised case: row $T_row s, lap --path $T_lap s"; fi

# a fixed line given by its plan positions (x_m,y_m, as GRTO writes lines): the x_m,y_m columns of the optimised
# line's channels, as a line of its own, run as its s_m,n_m form does (the 3D ribbon: within 1e-4 relative; the
# sweep used to refuse such a line)
awk -F, '!/^#/ { if (!h) { for (i = 1; i <= NF; ++i) { if ($i == "x_m") x = i; if ($i == "y_m") y = i }; h = 1;
  print "x_m,y_m"; next } print $x "," $y }' lines/case_0_channels.csv > xyline.csv
for form in lines/case_0.csv xyline.csv; do
  sed -e "s|^    ribbon: road.csv|    ribbon: road.csv\n    path: $PWD/$form|" -e 's/^lines: \[optimised\]/lines: [fixed]/' \
    -e '/^optimise:/d' opt.yaml > fixed_form.yaml
  "$rbl" sweep fixed_form.yaml -o "fixed_$(basename "$form")" --quiet > /dev/null || bad "sweep on the fixed line $form"
done
T_sn=$(awk -F, 'NR == 3 { print $8 }' fixed_case_0.csv); T_xy=$(awk -F, 'NR == 3 { print $8 }' fixed_xyline.csv)
if awk -v a="$T_sn" -v b="$T_xy" 'BEGIN { d = (a - b) / a; exit !(d < 1e-4 && d > -1e-4 && a > 100) }'; then ok; else
  bad "x_m,y_m line in a sweep: $T_xy s against its s_m,n_m form $T_sn s"; fi

# bad specs: exit 2, one line naming the spec and the value, no table or journal left
expect_fail() {
  local name=$1 pat=$2 yaml=$3
  printf '%s\n' "$yaml" > "$name.yaml"
  rm -f "$name.csv" "$name.csv.partial"
  "$rbl" sweep "$name.yaml" -o "$name.csv" > /dev/null 2> err.txt
  local code=$?
  if [ $code -eq 2 ] && [ "$(wc -l < err.txt)" -eq 1 ] && grep -q "^ribbonlap: .*$name.yaml" err.txt && grep -qF -- "$pat" err.txt \
     && [ ! -e "$name.csv" ] && [ ! -e "$name.csv.partial" ]; then ok; else bad "$name: exit $code: $(head -2 err.txt)"; fi
}
head="circuits:
  - name: mugello
    ribbon: road.csv
vehicles:
  - file: $veh"
expect_fail bad_key "unknown vehicle key 'tyres.mu_z'" "$head
axes:
  - key: tyres.mu_z
    values: [1]"
expect_fail bad_value "tyres.mu_y = 7, expected 0.1 <= tyres.mu_y <= 3" "$head
axes:
  - key: tyres.mu_y
    values: [1.1, 7]"
expect_fail bad_level "levels[0] = 'fast', expected Levels 0, 1, 2" "$head
levels: [fast]"
expect_fail bad_type "step" "$head
step: [1, 2]"
expect_fail bad_yaml "expected a sweep spec" "circuits: [unclosed"
expect_fail no_circuit "circuits has 0 entries" "vehicles:
  - file: $veh"
cat > other.yaml <<EOF
$head
axes:
  - key: chassis.mass
    values: [250]
EOF
"$rbl" sweep other.yaml -o t1.csv > /dev/null 2> err.txt
if [ $? -eq 2 ] && grep -q "written by another spec" err.txt && [ "$(wc -l < t1.csv)" -eq 20 ]; then ok; else
  bad "another spec's table: $(cat err.txt)"; fi
"$rbl" sweep spec.yaml -o x.csv --shard 2/2 > /dev/null 2> err.txt
if [ $? -eq 2 ] && grep -q "shard" err.txt; then ok; else bad "--shard 2/2"; fi

# sensitivity against a central difference by hand: edited vehicle files, 'lap', (T+ - T-) / 2
"$rbl" sensitivity --road road.csv --vehicle "$veh" --jerk long --step 2 --keys chassis.mass,tyres.mu_y \
  -o sens.csv --plot tornado.png --quiet > sens.txt || bad "sensitivity"
lap_T() {
  "$rbl" lap --road road.csv --vehicle "$1" --jerk long --integrator grid --step 2 --summary lt.json > /dev/null
  sed -n 's/.*"lap_time_s": \([0-9.]*\).*/\1/p' lt.json
}
sed 's/^  mass: 255 /  mass: 260 /' "$veh" > heavy.yaml; sed 's/^  mass: 255 /  mass: 250 /' "$veh" > light.yaml
sed 's/^  mu_y: 1.13 /  mu_y: 1.18 /' "$veh" > grip.yaml; sed 's/^  mu_y: 1.13 /  mu_y: 1.08 /' "$veh" > slip.yaml
dm=$(awk -v p="$(lap_T heavy.yaml)" -v m="$(lap_T light.yaml)" 'BEGIN { printf "%.9f", (p - m) / 2 }')
dg=$(awk -v p="$(lap_T grip.yaml)" -v m="$(lap_T slip.yaml)" 'BEGIN { printf "%.9f", (p - m) / 2 }')
tm=$(awk -F, '$2 == "chassis.mass" { print $11 }' sens.csv); tg=$(awk -F, '$2 == "tyres.mu_y" { print $11 }' sens.csv)
if awk -v a="$tm" -v b="$dm" -v c="$tg" -v d="$dg" \
   'BEGIN { x = a - b; y = c - d; exit !(x < 1e-6 && x > -1e-6 && y < 1e-6 && y > -1e-6 && b > 0.05 && d < -0.5) }'; then ok; else
  bad "sensitivity: mass $tm s (by hand $dm s), mu_y $tg s (by hand $dg s)"; fi
# sorted by size: mu_y first; the plot is a PNG
if [ "$(awk -F, 'NR == 3 { print $2 }' sens.csv)" = tyres.mu_y ] && [ "$(od -An -tx1 -N4 tornado.png | tr -d ' \n')" = 89504e47 ]; then ok; else
  bad "sensitivity order or plot"; fi
"$rbl" sensitivity --road road.csv --vehicle "$veh" --keys chassis.mas > /dev/null 2> err.txt
if [ $? -eq 2 ] && grep -q "unknown vehicle key 'chassis.mas'" err.txt; then ok; else bad "sensitivity bad key"; fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
