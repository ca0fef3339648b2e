#!/usr/bin/env bash
# Hostile inputs (issues 15 and 20): every case is one command line that must exit 2 with one line on stderr
# that starts "ribbonlap", names the file, key or option concerned (the case's expected substring), and that
# leaves no output file behind (the case's output path, and no temporary next to it). The inputs are made
# here from the bundled examples: corrupt numbers in every column of every reader, every vehicle key out of its
# documented range (docs/input-ranges.md), units in YAML, crafted .npy headers, telemetry that does not go
# anywhere, infeasible vehicles, stray arguments.
# usage: hostile_inputs.sh RIBBONLAP SOURCE_DIR WORK_DIR
# RBL_HOSTILE_QUICK=1 (the sanitizer build, where each run is 5-20 times slower) keeps one corrupt value per
# column and key instead of all of them; every named case of the issues runs in both modes.
set -u
quick=${RBL_HOSTILE_QUICK:-0}
rbl=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
pass=0; fail=0
veh=$src/examples/vehicles/supersport.yaml
kml=$src/examples/data/mugello
ggv=$src/examples/vehicles/grto_ggv.yaml

# a small valid ribbon (4 m step) and a path on it
"$rbl" road build "$kml/mugello_left_3d.kml" "$kml/mugello_right_3d.kml" -o road.csv --step 4 > /dev/null 2>&1 ||
  { echo "setup: road build failed"; exit 1; }

# expect NAME OUTPUT PATTERN -- command...: exit 2, one stderr line "ribbonlap..." containing PATTERN, OUTPUT absent
expect() {
  local name=$1 out=$2 pat=$3; shift 4
  rm -rf "$out" "$out".tmp.*
  timeout "${RBL_HOSTILE_TIMEOUT:-300}" "$@" > stdout.txt 2> stderr.txt
  local code=$?
  local lines; lines=$(wc -l < stderr.txt)
  if [ "$code" -eq 2 ] && [ "$lines" -eq 1 ] && grep -q "^ribbonlap" stderr.txt && grep -qF -- "$pat" stderr.txt \
     && [ ! -e "$out" ] && ! ls "$out".tmp.* > /dev/null 2>&1; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL $name: exit $code, $lines stderr line(s), output left: $( [ -e "$out" ] && echo yes || echo no ), expected '$pat'"
    sed 's/^/    /' stderr.txt | head -3
  fi
}

# ---- ribbons: every column corrupt (1e308, 1e300 in the last s_m, nan, text), banking of 1000 rad ----
data_row() { awk -v r="$1" -v c="$2" -v val="$3" -F, 'BEGIN{OFS=","} /^#/ || /^s_m/ {print; next} {n++; if (n == r) $c = val; print}' road.csv; }
# the ribbon's leading comment lines (georeference and provenance): the header follows them
ncomment=$(awk '!/^#/ {print NR - 1; exit}' road.csv)
# the columns a ribbon reader uses, by their index in the file (the derivative columns are recomputed, not read)
for name in s_m x_m y_m z_m theta_rad mu_rad phi_rad w_tr_right_m w_tr_left_m; do
  c=$(grep -v '^#' road.csv | head -1 | tr ',' '\n' | grep -nx "$name" | cut -d: -f1)
  vals="1e308 -1e308 nan abc"; [ "$quick" = 1 ] && vals=1e308
  for val in $vals; do
    [ "$name" = s_m ] && [ "$val" = "-1e308" ] && continue
    data_row 7 "$c" "$val" > bad_$c.csv
    line=$((ncomment + 1 + 7))  # the comment lines (georeference, provenance), the header, then the 7th data row
    expect "ribbon $name=$val (road info)" none "bad_$c.csv:$line" -- "$rbl" road info bad_$c.csv
    [ "$quick" = 1 ] && continue
    expect "ribbon $name=$val (lap)" ch.csv "bad_$c.csv:$line" -- "$rbl" lap --road bad_$c.csv --vehicle "$veh" -o ch.csv
  done
done
awk -F, 'BEGIN{OFS=","} {a[NR]=$0} END{for(i=1;i<NR;i++)print a[i]; $0=a[NR]; $1="1e300"; print}' road.csv > s1e300.csv
expect "ribbon last s_m 1e300 (lap)" ch.csv "s1e300.csv:" -- "$rbl" lap --road s1e300.csv --vehicle "$veh" -o ch.csv
expect "ribbon last s_m 1e300 (optimize)" opt.csv "s1e300.csv:" -- "$rbl" optimize --road s1e300.csv --vehicle "$veh" -o opt.csv
printf 's_m,n_m\n0,0\n1000,0\n2000,0\n3000,0\n' > centre_path.csv
expect "ribbon last s_m 1e300 (check)" none "s1e300.csv:" -- "$rbl" check --road s1e300.csv --vehicle "$veh" --path centre_path.csv
data_row 5 7 1000 > bank1000.csv
expect "ribbon banking 1000 rad" ch.csv "phi_rad = 1000" -- "$rbl" lap --road bank1000.csv --vehicle "$veh" -o ch.csv
expect "ribbon banking 1000 rad (road info)" none "bank1000.csv" -- "$rbl" road info bank1000.csv
# the row number counts comments and blank lines: the bad value is on the file's line 9
h=$((ncomment + 1))
{ echo "# a comment"; echo; sed -n "${h}p" road.csv; sed -n "$((h + 1)),$((h + 3))p" road.csv; echo; echo "# another";
  sed -n "$((h + 4))p" road.csv | awk -F, 'BEGIN{OFS=","}{$2="1e308"; print}'; sed -n "$((h + 5)),\$p" road.csv; } > lines.csv
expect "ribbon row number after comments" none "lines.csv:9:" -- "$rbl" road info lines.csv

# ---- edges: CSV centrelines, TUM bounds, lat/lon CSV, KML, GPX, GeoJSON ----
awk 'BEGIN{print "x_m,y_m,w_tr_right_m,w_tr_left_m"; R=200; for(i=0;i<100;i++){a=2*3.14159265*i/100; printf "%.3f,%.3f,5,5\n", R*cos(a), R*sin(a)}}' > centre.csv
centre_bad() { awk -v c="$1" -v val="$2" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 6) $c = val; print}' centre.csv; }
ccols=(x_m y_m w_tr_right_m w_tr_left_m)
for c in 1 2 3 4; do
  for val in 1e308 nan xyz; do
    centre_bad "$c" "$val" > cbad_$c.csv
    expect "centreline ${ccols[$((c - 1))]}=$val" built.csv "cbad_$c.csv:6:" -- "$rbl" road build cbad_$c.csv -o built.csv
  done
done
awk 'BEGIN{print "x_m,y_m,z_m,banking_rad,width_m"; R=200; for(i=0;i<100;i++){a=2*3.14159265*i/100; printf "%.3f,%.3f,0,0,10\n", R*cos(a), R*sin(a)}}' > centre3.csv
for c in 3 4 5; do
  for val in 1e308 -1e6 nan; do
    awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 9) $c = val; print}' centre3.csv > c3bad_$c.csv
    expect "centreline column $c=$val" built.csv "c3bad_$c.csv:9:" -- "$rbl" road build c3bad_$c.csv -o built.csv
  done
done
awk -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 9) $4 = 1000; print}' centre3.csv > c3bank.csv
expect "centreline banking 1000 rad" built.csv "banking_rad = 1000" -- "$rbl" road build c3bank.csv -o built.csv
awk 'BEGIN{print "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z"; for(i=0;i<100;i++){a=2*3.14159265*i/100; printf "%.3f,%.3f,0,%.3f,%.3f,0\n", 195*cos(a), 195*sin(a), 205*cos(a), 205*sin(a)}}' > bounds.csv
for c in 1 2 3 4 5 6; do
  for val in 1e308 nan; do
    awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 11) $c = val; print}' bounds.csv > bbad_$c.csv
    expect "bounds column $c=$val" built.csv "bbad_$c.csv:11:" -- "$rbl" road build bbad_$c.csv -o built.csv
  done
done
awk -F, 'BEGIN{OFS=","} NR == 1 {print; next} {$4 = $1; $5 = $2; print}' bounds.csv > zero_width.csv
expect "bounds of zero width" built.csv "zero_width.csv" -- "$rbl" road build zero_width.csv -o built.csv
printf 'lat,lon,elev\n' > header_only.csv
expect "edge CSV with a header only" built.csv "header_only.csv" -- "$rbl" road build header_only.csv "$kml/mugello_right_3d.kml" -o built.csv
: > empty_edge.csv
expect "empty edge CSV" built.csv "empty_edge.csv" -- "$rbl" road build empty_edge.csv "$kml/mugello_right_3d.kml" -o built.csv
awk 'BEGIN{print "lat,lon,elev"; for(i=0;i<60;i++){a=2*3.14159265*i/60; printf "%.7f,%.7f,250\n", 43.99+0.002*cos(a), 11.37+0.003*sin(a)}}' > ll.csv
for spec in "1:95" "1:nan" "2:200" "2:1e308" "3:1e308" "3:-1e5" "3:abc"; do
  c=${spec%%:*}; val=${spec#*:}
  awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 8) $c = val; print}' ll.csv > llbad.csv
  expect "lat/lon edge column $c=$val" built.csv "llbad.csv:8:" -- "$rbl" road build llbad.csv "$kml/mugello_right_3d.kml" -o built.csv
done
# KML coordinates
kml_bad() { awk -v val="$1" 'BEGIN{done=0} /<coordinates>/ && !done {sub(/<coordinates>[ \t\n]*/, "&" val " "); done=1} {print}' "$kml/mugello_left_3d.kml"; }
for val in "1e308,43.99,250" "11.37,95,250" "11.37,43.99,1e308" "11.37,43.99,-99999" "nan,43.99,250"; do
  kml_bad "$val" > badleft.kml
  expect "KML coordinate $val" built.csv "badleft.kml" -- "$rbl" road build badleft.kml "$kml/mugello_right_3d.kml" -o built.csv
done
# GPX edges: a non-numeric <ele>, lat/lon out of range or text
gpx() {  # gpx FILE LAT_OVERRIDE LON_OVERRIDE ELE_OVERRIDE (at point 5)
  awk -v la="$2" -v lo="$3" -v el="$4" 'BEGIN{print "<?xml version=\"1.0\"?>"; print "<gpx version=\"1.1\" creator=\"t\" xmlns=\"http://www.topografix.com/GPX/1/1\"><trk><name>left</name><trkseg>";
    for(i=0;i<60;i++){a=2*3.14159265*i/60; lat=sprintf("%.7f", 43.99+0.002*cos(a)); lon=sprintf("%.7f", 11.37+0.003*sin(a)); ele="250";
      if(i==5){ if(la!="") lat=la; if(lo!="") lon=lo; if(el!="") ele=el }
      printf "<trkpt lat=\"%s\" lon=\"%s\">\n<ele>%s</ele>\n</trkpt>\n", lat, lon, ele}
    print "</trkseg></trk></gpx>"}' > "$1"
}
gpx good.gpx "" "" ""
for spec in "::abc" "::1e308" "::-1e4" "95::" "abc::" ":200:" ":x:"; do
  IFS=: read -r la lo el <<< "$spec"
  gpx bad.gpx "$la" "$lo" "$el"
  expect "GPX edge '$spec'" built.csv "bad.gpx:" -- "$rbl" road build bad.gpx "$kml/mugello_right_3d.kml" -o built.csv
done
# GeoJSON edges
geojson() {
  awk -v bad="$2" 'BEGIN{printf "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\",\"properties\":{\"name\":\"left\"},\"geometry\":{\"type\":\"LineString\",\"coordinates\":[";
    for(i=0;i<60;i++){a=2*3.14159265*i/60; pt=sprintf("[%.7f,%.7f,250]", 11.37+0.003*sin(a), 43.99+0.002*cos(a)); if(i==5 && bad!="") pt=bad; printf "%s%s", (i?",":""), pt}
    print "]}}]}"}' > "$1"
}
for bad in "[1e308,43.99,250]" "[11.37,95,250]" "[11.37,43.99,1e308]" "[11.37,43.99,-99999]"; do
  geojson bad.geojson "$bad"
  expect "GeoJSON edge $bad" built.csv "bad.geojson" -- "$rbl" road build bad.geojson "$kml/mugello_right_3d.kml" -o built.csv
done

# ---- paths ----
printf 's_m,n_m\n0,0\n1000,1e308\n2000,0\n3000,0\n' > path_big.csv
expect "path n_m = 1e308" ch.csv "path_big.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path path_big.csv -o ch.csv
printf 's_m,n_m\n0,0\n1000,nan\n2000,0\n3000,0\n' > path_nan.csv
expect "path n_m = nan" ch.csv "path_nan.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path path_nan.csv -o ch.csv
printf 's_m,n_m\n0,0\n1e308,0\n2000,0\n3000,0\n' > path_s.csv
expect "path s_m = 1e308" ch.csv "path_s.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path path_s.csv -o ch.csv
printf 's_m,n_m\n0,0\n10,50\n20,0\n30,0\n' > far_path.csv
expect "path off the road" ch.csv "far_path.csv" -- "$rbl" lap --road road.csv --vehicle "$veh" --path far_path.csv -o ch.csv

# the path's line numbers count comments and blank lines: the off-road point is on line 7
printf '# a path\ns_m,n_m\n0,0\n\n1000,0\n# off the road next\n2000,50\n3000,0\n' > path_lines.csv
expect "path row number after comments" ch.csv "path_lines.csv:7:" -- "$rbl" lap --road road.csv --vehicle "$veh" --path path_lines.csv -o ch.csv
printf 's_m,n_m,dn_ds,ddn_ds2\n0,0,0,0\n1000,0,1e308,0\n2000,0,0,0\n3000,0,0,0\n' > path_dn.csv
expect "path dn_ds = 1e308" ch.csv "path_dn.csv:3:" -- "$rbl" lap --road road.csv --vehicle "$veh" --path path_dn.csv -o ch.csv
# a racing line as a road (--no-fit): corrupt coordinates
for spec in "1:1e308" "2:nan" "3:1e308"; do
  c=${spec%%:*}; val=${spec#*:}
  awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 6) $c = val; print}' centre.csv > nofit_bad.csv
  expect "--no-fit line column $c = $val" built.csv "nofit_bad.csv:6:" -- "$rbl" road build nofit_bad.csv --no-fit -o built.csv
done
# crosscheck: an OCP result with absurd values
"$rbl" lap --road road.csv --vehicle "$veh" -o sim_ch.csv > /dev/null 2>&1
for spec in "s:1e308" "v:1e308" "v:-3" "t:1e308"; do
  k=${spec%%:*}; val=${spec#*:}
  awk -F, 'BEGIN{print "s,n,v,t"} /^#/ {next} !h {for (i = 1; i <= NF; ++i) c[$i] = i; h = 1; next} ++r % 20 == 1 {print $c["s_m"] "," $c["n_m"] "," $c["v_mps"] "," $c["t_s"]}' sim_ch.csv |
    awk -v k="$k" -v val="$val" -F, 'BEGIN{OFS=","; col["s"]=1; col["n"]=2; col["v"]=3; col["t"]=4} NR == 5 {$col[k] = val} {print}' > ocp_bad.csv
  expect "crosscheck OCP $k = $val" cc/crosscheck.csv "ocp_bad.csv:5:" -- "$rbl" crosscheck --road road.csv --vehicle "$veh" --ocp ocp_bad.csv --plot-dir cc
done
# sweeps: an axis value outside its key's range
for spec in "chassis.mass:1e308" "engine.torque_scale:1e-6" "tyres.mu_y:100" "transmission.gear_ratios[2]:0"; do
  k=${spec%%:*}; val=${spec#*:}
  printf 'circuits:\n  - name: c\n    ribbon: road.csv\nvehicles:\n  - file: %s\naxes:\n  - key: %s\n    values: [%s]\n' "$veh" "$k" "$val" > spec_bad.yaml
  expect "sweep axis $k = $val" results.csv "$k" -- "$rbl" sweep spec_bad.yaml -o results.csv --quiet
done

# ---- vehicles: every key below and above its documented range, NaN, and with a unit ----
set_key() {  # set_key SECTION KEY VALUE FILE: replace "  KEY: ..." (in SECTION; "" for top level) by VALUE
  awk -v sec="$1" -v key="$2" -v val="$3" '
    /^[a-z_]+:/ { cur = $1; sub(":", "", cur) }
    { line = $0
      if ((sec == "" && $1 == key ":") || (sec != "" && cur == sec && $1 == key ":")) {
        ind = match(line, /[^ ]/) - 1; pre = substr(line, 1, ind); line = pre key ": " val }
      print line }' "$4"
}
while read -r sec key lo hi unit; do
  [ "$sec" = "-" ] && sec=""
  full=${sec:+$sec.}$key
  vals=("$lo" "$hi" nan); [ "$quick" = 1 ] && vals=("$hi")
  for val in "${vals[@]}"; do
    set_key "$sec" "$key" "$val" "$veh" > v.yaml
    expect "vehicle $full = $val (envelope)" table.csv "$full" -- "$rbl" envelope --vehicle v.yaml -o table.csv
  done
  set_key "$sec" "$key" "$lo" "$veh" > v.yaml
  [ "$quick" = 1 ] || expect "vehicle $full = $lo (lap)" ch.csv "v.yaml:" -- "$rbl" lap --road road.csv --vehicle v.yaml -o ch.csv
  if [ "$unit" != "-" ]; then
    orig=$(awk -v sec="$sec" -v key="$key" '/^[a-z_]+:/ {cur=$1; sub(":","",cur)} (sec=="" || cur==sec) && $1==key":" {print $2; exit}' "$veh")
    set_key "$sec" "$key" "$orig $unit" "$veh" > v.yaml
    expect "vehicle $full with a unit" table.csv "in $unit" -- "$rbl" envelope --vehicle v.yaml -o table.csv
  fi
done <<'EOF'
chassis mass 1 1e308 kg
chassis wheelbase 0.01 1e6 m
chassis cog_rear -1 1e308 m
chassis cog_height 0 100 m
chassis cop_height -1 1e9 m
aero drag_area -1 1e308 m^2
aero air_density -1 1000 kg/m^3
tyres mu_x 0 100 -
tyres mu_y 0.001 1e6 -
tyres rolling_coeff -0.1 5 -
engine torque_scale 1e-6 1e9 -
engine efficiency 0 2 -
transmission primary_ratio 0 1e308 -
transmission final_ratio 0.001 1e308 -
transmission wheel_radius 0 100 m
transmission first_gear -5 2147483647 -
jerk v_min 0 1e308 m/s
jerk floor 0 1e308 -
jerk beta0_xa -1e308 1e308 -
jerk beta1_xa -1e308 1e308 -
envelope brake_exponent 0 1e308 -
envelope contact_min_g 0 5 -
body length -1 1e308 m
body width -1 1e308 m
body height -1 1e308 m
body safety_margin -1 1e308 m
- gravity 0 1e308 m/s^2
EOF
set_key transmission first_gear 1.5 "$veh" > v.yaml
expect "vehicle first_gear 1.5" table.csv "transmission.first_gear = 1.5" -- "$rbl" envelope --vehicle v.yaml -o table.csv
sed 's/  mass: 255 /  mass: 255 kg /' "$veh" > mass_kg.yaml
expect "vehicle mass: 255 kg" table.csv "mass_kg.yaml:7: chassis.mass = '255 kg', expected a plain number in kg" -- "$rbl" envelope --vehicle mass_kg.yaml -o table.csv
sed 's/\[30, 42, 45/[30, 42 Nm, 45/' "$veh" > torque_unit.yaml
expect "vehicle torque entry with a unit" table.csv "engine.torque_nm[1] = '42 Nm'" -- "$rbl" envelope --vehicle torque_unit.yaml -o table.csv
for i in 0 5 11; do
  for val in 0 -12 1e308; do
    awk -v i="$i" -v val="$val" '/torque_nm:/ { n = split($0, a, /[\[\],]/); s = "  torque_nm:  ["; k = 0;
      for (j = 2; j < n; ++j) { if (a[j] ~ /[0-9]/) { s = s (k ? ", " : "") (k == i ? val : a[j] + 0); ++k } } print s "]"; next } {print}' "$veh" > v.yaml
    expect "vehicle engine.torque_nm[$i] = $val" table.csv "engine.torque_nm[$i]" -- "$rbl" envelope --vehicle v.yaml -o table.csv
  done
done
for val in 0 1e308; do
  sed "s/gear_ratios: \[2.00,/gear_ratios: [$val,/" "$veh" > v.yaml
  expect "vehicle gear_ratios[0] = $val" table.csv "transmission.gear_ratios[0]" -- "$rbl" envelope --vehicle v.yaml -o table.csv
  sed "s/torque_rpm: \[4000,/torque_rpm: [$val,/" "$veh" > v.yaml
  expect "vehicle torque_rpm[0] = $val" table.csv "engine.torque_rpm[0]" -- "$rbl" envelope --vehicle v.yaml -o table.csv
done
# ggv vehicles
for spec in "mass:1" "mass:1e308" "drag_coeff:-1" "drag_coeff:1e308" "exponent:0" "exponent:1e308"; do
  k=${spec%%:*}; val=${spec#*:}
  set_key ggv "$k" "$val" "$ggv" > g.yaml
  expect "ggv $k = $val" table.csv "ggv.$k" -- "$rbl" envelope --vehicle g.yaml -o table.csv
done
sed 's/  ax_max: \[12,/  ax_max: [1e308,/' "$ggv" > g.yaml
expect "ggv ax_max[0] = 1e308" table.csv "ggv.ax_max[0]" -- "$rbl" envelope --vehicle g.yaml -o table.csv
sed 's/  v_max: 70.0 /  v_max: 1e308 /; s/^v_max: 70.0/v_max: 1e308/' "$ggv" > g.yaml
expect "ggv v_max = 1e308" table.csv "v_max" -- "$rbl" envelope --vehicle g.yaml -o table.csv
# infeasible vehicles within the ranges: exit 2 naming the key, never a lap time
sed 's/mass: 255 /mass: 5000 /; s/torque_scale: 1.0/torque_scale: 0.05/; s/drag_area: 0.28/drag_area: 3/' "$veh" > slow.yaml
expect "infeasible: heavy, weak, draggy" ch.csv "most likely engine.torque_scale" -- "$rbl" lap --road road.csv --vehicle slow.yaml -o ch.csv
sed 's/primary_ratio: 2.07/primary_ratio: 10/; s/final_ratio: 2.88/final_ratio: 20/' "$veh" > gear.yaml
expect "infeasible: gearing tops out under 5 m/s" ch.csv "most likely transmission." -- "$rbl" lap --road road.csv --vehicle gear.yaml -o ch.csv
expect "infeasible: gearing (check)" none "gear.yaml" -- "$rbl" check --road road.csv --vehicle gear.yaml --path centre_path.csv
expect "infeasible: gearing (optimize)" opt.csv "gear.yaml" -- "$rbl" optimize --road road.csv --vehicle gear.yaml -o opt.csv
expect "lap --set mass=1e308" ch.csv "chassis.mass" -- "$rbl" lap --road road.csv --vehicle "$veh" --set chassis.mass=1e308 -o ch.csv
expect "lap --set torque_scale=1e-6" ch.csv "engine.torque_scale" -- "$rbl" lap --road road.csv --vehicle "$veh" --set engine.torque_scale=1e-6 -o ch.csv
for kv in "transmission.gear_ratios[0]=1e308" "tyres.mu_x=0" "aero.drag_area=1e308" "chassis.cog_rear=1.5" "envelope.contact_min_g=1e308"; do
  expect "lap --set $kv" ch.csv "${kv%%=*}" -- "$rbl" lap --road road.csv --vehicle "$veh" --set "$kv" -o ch.csv
done
set_key engine torque_scale 1e-6 "$veh" > ts_tiny.yaml
expect "sensitivity, torque_scale 1e-6" sens.csv "engine.torque_scale" -- "$rbl" sensitivity --road road.csv --vehicle ts_tiny.yaml -o sens.csv
expect "study, torque_scale 1e-6" study/study.csv "engine.torque_scale" -- "$rbl" study --road road.csv --road road.csv --vehicle ts_tiny.yaml -o study
expect "serve, torque_scale 1e-6" none "engine.torque_scale" -- "$rbl" serve --road road.csv --vehicle ts_tiny.yaml --port 0

# ---- g-g-g tables: crafted .npy headers and values ----
npy() {  # npy FILE SHAPE COUNT VALUE
  python3 - "$@" <<'PY'
import struct, sys
path, shape, count, value = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
h = "{'descr': '<f8', 'fortran_order': False, 'shape': %s, }" % shape
h = h + ' ' * ((64 - (10 + len(h) + 1) % 64) % 64) + '\n'
open(path, 'wb').write(b'\x93NUMPY\x01\x00' + struct.pack('<H', len(h)) + h.encode() + struct.pack('<d', value) * count)
PY
}
mktable() {  # mktable DIR: a valid 3 x 2 diamond table
  mkdir -p "$1"
  npy "$1/v_list.npy" "(3,)" 0 0; python3 - "$1" <<'PY'
import struct, sys
d = sys.argv[1]
def w(n, shape, vals):
    h = "{'descr': '<f8', 'fortran_order': False, 'shape': %s, }" % shape
    h = h + ' ' * ((64 - (10 + len(h) + 1) % 64) % 64) + '\n'
    open('%s/%s.npy' % (d, n), 'wb').write(b'\x93NUMPY\x01\x00' + struct.pack('<H', len(h)) + h.encode() + b''.join(struct.pack('<d', v) for v in vals))
w('v_list', '(3,)', [10, 40, 80]); w('g_list', '(2,)', [5, 15])
w('ax_max', '(3, 2)', [5] * 6); w('ax_min', '(3, 2)', [-10] * 6); w('ay_max', '(3, 2)', [10] * 6); w('gg_exponent', '(3, 2)', [1.5] * 6)
PY
  printf 'name: t\nkind: gg_table\ntable:\n  path: %s\n' "$1" > "$1.yaml"
}
mktable tab_ok
if "$rbl" envelope --vehicle tab_ok.yaml --query 20,9.81,0 > /dev/null 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL the valid crafted table"; fi
for spec in "v_list:(2305843009213693953,):4" "v_list:():1" "v_list:():0" "g_list:(1, 2):2" "v_list:(99999999999999999999,):1" "ax_max:(4611686018427387904, 4):4"; do
  IFS=: read -r f shape count <<< "$spec"
  rm -rf tab_bad; cp -r tab_ok tab_bad; printf 'name: t\nkind: gg_table\ntable:\n  path: tab_bad\n' > tab_bad.yaml
  npy "tab_bad/$f.npy" "$shape" "$count" 1.0
  expect "npy $f shape $shape" table.csv "tab_bad/$f.npy" -- "$rbl" envelope --vehicle tab_bad.yaml -o table.csv
done
for spec in "ax_max:-5" "ax_max:1e308" "ax_min:3" "ay_max:-1" "gg_exponent:0" "ay_max:nan"; do
  f=${spec%%:*}; val=${spec#*:}
  rm -rf tab_bad; cp -r tab_ok tab_bad; printf 'name: t\nkind: gg_table\ntable:\n  path: tab_bad\n' > tab_bad.yaml
  npy "tab_bad/$f.npy" "(3, 2)" 6 "$val"
  expect "npy table $f = $val" table.csv "tab_bad" -- "$rbl" envelope --vehicle tab_bad.yaml -o table.csv
done
printf 'v_mps,g_tilde_mps2,ax_max_mps2,ax_min_mps2,ay_max_mps2,gg_exponent\n10,5,5,-10,10,1.5\n10,15,-5,-10,10,1.5\n40,5,5,-10,10,1.5\n40,15,5,-10,10,1.5\n' > tab_neg.csv
printf 'name: t\nkind: gg_table\ntable:\n  path: tab_neg.csv\n' > tab_neg.yaml
expect "CSV table with a negative ax_max" table.csv "tab_neg.csv" -- "$rbl" envelope --vehicle tab_neg.yaml -o table.csv

# ---- envelope queries ----
for q in "1e308,9.81,0" "-1,9.81,0" "20,1e308,0" "20,9.81,1e308" "nan,9.81,0" "20,9.81" "a,b,c"; do
  expect "envelope --query $q" none "--query" -- "$rbl" envelope --vehicle "$veh" --query "$q"
done

# ---- telemetry: a lap that goes nowhere, FastF1 exports that are broken ----
awk 'BEGIN{print "time_s,speed_kph,x_m,y_m"; for(i=0;i<200;i++) printf "%g,100,6.7,-2.8\n", i*0.25}' > onepos.csv
awk 'BEGIN{print "time_s,speed_kph,x_m,y_m"; for(i=0;i<200;i++){a=2*3.14159265*i/20; printf "%g,1,%g,%g\n", i*0.25, 6.7+0.0955*cos(a), -2.8+0.0955*sin(a)}}' > loop06.csv
for f in onepos loop06; do
  expect "telemetry $f on a road" tele/telemetry.csv "$f.csv" -- "$rbl" telemetry --road road.csv --log $f.csv -o tele
  expect "telemetry $f without a road" tele/telemetry.csv "$f.csv" -- "$rbl" telemetry --log $f.csv --log $f.csv -o tele
done
awk 'BEGIN{print "time_s,speed_kph,x_m,y_m"; R=400; for(i=0;i<250;i++){a=i*0.25*50/R; printf "%g,180,%.3f,%.3f\n", i*0.25, R*cos(a), R*sin(a)}}' > circle_log.csv
for spec in "1:1e308" "1:nan" "2:-5" "2:1e308" "3:1e308" "4:nan" "3:abc"; do
  c=${spec%%:*}; val=${spec#*:}
  awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 12) $c = val; print}' circle_log.csv > log_bad.csv
  expect "telemetry CSV column $c = $val" tele/telemetry.csv "log_bad.csv:12:" -- "$rbl" telemetry --log log_bad.csv --log circle_log.csv -o tele
done
awk -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 12) $1 = 0.1; print}' circle_log.csv > log_back.csv
expect "telemetry CSV time running backwards" tele/telemetry.csv "log_back.csv:12:" -- "$rbl" telemetry --log log_back.csv --log circle_log.csv -o tele
fastf1() {  # fastf1 MODE FILE: a 400 m circle at 50 m/s, 4 Hz, broken as MODE says
  python3 - "$@" <<'PY'
import json, math, sys
mode, out = sys.argv[1], sys.argv[2]
R, v = 400.0, 50.0; T = 2 * math.pi * R / v; n = int(T * 4) + 1
t = [i * 0.25 for i in range(n)]; tv = list(t)
X = [10 * R * math.cos(v * ti / R) for ti in t]; Y = [10 * R * math.sin(v * ti / R) for ti in t]; sp = [v * 3.6] * n
if mode == 'zero': X = [0.0] * n; Y = [0.0] * n
if mode == 'nullspeed': sp[5] = None
if mode == 'negspeed': sp[5] = -100.0
if mode == 'hugespeed': sp[5] = 1e308
if mode == 'backtime': t[7], t[8] = t[8], t[7]
if mode == 'backspeedtime': tv[7], tv[8] = tv[8], tv[7]
if mode == 'hugex': X[9] = 1e308
if mode == 'nullx': X[9] = None
fmt = lambda a: ["0 days 00:%02d:%09.6f" % (x // 60, x % 60) for x in a]
json.dump({"driver": "TST", "lap_time_seconds": T, "telemetry": {"Time": fmt(tv), "Speed": sp},
           "position_data": {"Time": fmt(t), "X": X, "Y": Y}}, open(out, 'w'))
PY
}
fastf1 ok ff_ok.json
if "$rbl" telemetry --log ff_ok.json -o tele_ok > /dev/null 2>&1; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL the valid FastF1 log"; fi
for m in zero nullspeed negspeed hugespeed backtime backspeedtime hugex nullx; do
  fastf1 $m ff_$m.json
  expect "FastF1 $m" tele/telemetry.csv "ff_$m.json" -- "$rbl" telemetry --log ff_$m.json -o tele
done
# lat/lon CSV logs: a latitude beyond the pole, a negative speed, a time of 1e308, a clock running backwards
awk 'BEGIN{print "time,lat,lon,speed_kph"; for(i=0;i<80;i++){a=2*3.14159265*i/80; printf "%g,%.7f,%.7f,100\n", i*0.5, 43.99+0.002*cos(a), 11.37+0.003*sin(a)}}' > ll_log.csv
for spec in "2:95" "4:-5" "1:1e308" "1:0.1"; do
  c=${spec%%:*}; val=${spec#*:}
  awk -v c="$c" -v val="$val" -F, 'BEGIN{OFS=","} NR == 1 {print; next} {if (NR == 10) $c = val; print}' ll_log.csv > ll_bad.csv
  expect "telemetry lat/lon log column $c = $val" tele/telemetry.csv "ll_bad.csv" -- "$rbl" telemetry --log ll_bad.csv --log ll_log.csv -o tele
done
# GPX logs: a non-numeric <ele> or <speed>
for el in abc 1e308; do
  gpx log_bad.gpx "" "" "$el"
  expect "telemetry GPX <ele>$el" tele/telemetry.csv "log_bad.gpx:" -- "$rbl" telemetry --road road.csv --log log_bad.gpx -o tele
done

# ---- stray positional arguments and bad options ----
expect "lap stray argument" ch.csv "unexpected argument 'stray'" -- "$rbl" lap --road road.csv --vehicle "$veh" stray -o ch.csv
expect "optimize stray argument" opt.csv "unexpected argument" -- "$rbl" optimize --road road.csv --vehicle "$veh" -o opt.csv road.csv
expect "check stray argument" none "unexpected argument" -- "$rbl" check --road road.csv --vehicle "$veh" extra
expect "envelope stray argument" table.csv "unexpected argument" -- "$rbl" envelope --vehicle "$veh" -o table.csv 20,9.81,0
expect "telemetry stray argument" tele/telemetry.csv "unexpected argument" -- "$rbl" telemetry --log circle_log.csv -o tele circle_log.csv
expect "study stray argument" study/study.csv "unexpected argument" -- "$rbl" study --vehicle "$veh" --road road.csv -o study x
expect "crosscheck stray argument" none "unexpected argument" -- "$rbl" crosscheck --road road.csv --vehicle "$veh" --ocp road.csv x
expect "sensitivity stray argument" sens.csv "unexpected argument" -- "$rbl" sensitivity --road road.csv --vehicle "$veh" -o sens.csv x
expect "road info two files" none "one ribbon file" -- "$rbl" road info road.csv road.csv
for opt in "--step 1e308" "--step nan" "--step -1" "--v-start 1e308" "--v-start -3" "--margin 1e308"; do
  # shellcheck disable=SC2086
  expect "lap $opt" ch.csv "${opt%% *}" -- "$rbl" lap --road road.csv --vehicle "$veh" $opt -o ch.csv
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
