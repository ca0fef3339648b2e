#!/usr/bin/env bash
# telemetry compares only what lies on the track, in one frame, on real data:
#  - the mismatched inputs (a FastF1 log against a simulated lap on TUM's Budapest ribbon, with and
#    without --road) exit 2 with the distance found, and --register puts the FastF1 logs on that ribbon, close to
#    their logged lap times, with the 14 corners of the Hungaroring found and a one-page report;
#  - RTK GPS drives of Thunderhill West (lat/lon, GPX) lie on the ribbon built from its surveyed edges: a drive
#    with two crossings of the line gives its lap, one that starts mid-lap or in the pit lane is refused, and
#    the same drive on Mugello is refused thousands of kilometres away.
# The data is in ../shared (no licence to copy it): the test skips (77) when it is absent.
# usage: telemetry_check.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -u
rbl=$1; src=$2; work=$3
data=$(cd "$src/.." && pwd)/shared/data
hun=$data/f1-hungary-2024-quali-telemetry/2024_Hungarian_GP_Qualifying_telemetry
th=$data/thunderhill-west-rtk
if [ ! -d "$hun" ] || [ ! -d "$th" ] || [ ! -f "$data/tumftm-racetrack-database/tracks/Budapest.csv" ]; then
  echo "[  SKIPPED ] $data (../shared) absent"; exit 77
fi
rm -rf "$work"; mkdir -p "$work"; cd "$work"
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $1"; sed 's/^/    /' out.txt err.txt | head -8; }
# expect CODE NAME PATTERN -- command...: the exit code, and PATTERN in stdout or stderr
expect() {
  local code=$1 name=$2 pat=$3; shift 4
  "$@" > out.txt 2> err.txt
  local got=$?
  if [ "$got" -eq "$code" ] && cat out.txt err.txt | grep -q -- "$pat"; then ok; else bad "$name (exit $got)"; fi
}

# ---- the Hungaroring: FastF1 logs, TUM's ribbon, a simulated lap ----
"$rbl" road build "$data/tumftm-racetrack-database/tracks/Budapest.csv" -o bud.csv > /dev/null || { echo "setup: road build"; exit 1; }
"$rbl" lap --road bud.csv --vehicle "$src/examples/vehicles/grto_ggv.yaml" -o bud_sim.csv > /dev/null || { echo "setup: lap"; exit 1; }
expect 2 "FastF1 log against a simulated lap, no road" "bud_sim.csv: .* lie on the trace of PIA" -- \
  "$rbl" telemetry --log "$hun/PIA_telemetry.json" --against bud_sim.csv -o t1
[ ! -e t1/telemetry.csv ] && ok || bad "no output after a refusal"
expect 2 "FastF1 log on a ribbon in another frame" "add --register" -- \
  "$rbl" telemetry --road bud.csv --log "$hun/PIA_telemetry.json" -o t2
expect 2 "register without a road" "needs --road" -- "$rbl" telemetry --register --log "$hun/PIA_telemetry.json" -o t2
expect 0 "FastF1 logs registered onto the ribbon, with the simulated lap" "registered onto the road" -- \
  "$rbl" telemetry --road bud.csv --register --log "$hun/NOR_telemetry.json" --log "$hun/PIA_telemetry.json" \
  --against bud_sim.csv -o t3 --report t3/report.pdf
cp out.txt t3_out.txt
# the lap times close to the logged ones; 14 corners; gains of both signs for PIA; the report's one page
awk '$1 == "NOR" && NF == 4 { e = $4 < 0 ? -$4 : $4; exit !(e < 0.1) }' t3_out.txt && ok || bad "NOR's lap time"
awk '$1 == "PIA" && NF == 4 { e = $4 < 0 ? -$4 : $4; exit !(e < 0.1) }' t3_out.txt && ok || bad "PIA's lap time"
grep -q '"corners": 14' t3/summary.json && ok || bad "14 corners of the Hungaroring"
awk -F, '$1 == "PIA" { if ($7 > 0.001) p++; if ($7 < -0.001) m++ } END { exit !(p > 0 && m > 0) }' t3/telemetry_corners.csv \
  && ok || bad "gains of both signs"
[ "$(grep -c '^simulated,' t3/telemetry_corners.csv)" -eq 14 ] && ok || bad "the simulated lap by corner"
grep -c "/Type /Page[^s]" t3/report.pdf | grep -qx 1 && ok || bad "a one-page report"
for f in telemetry_speed telemetry_time_difference telemetry_gains telemetry_map; do
  [ -s "t3/$f.png" ] && ok || bad "t3/$f.png"
done
# custom sectors: their times, and no comparison with the logged ones
expect 0 "custom sectors" "given or thirds" -- "$rbl" telemetry --log "$hun/NOR_telemetry.json" --log "$hun/VER_telemetry.json" \
  --sectors 1000,3000 -o t4
grep -q "logged sector times" out.txt && bad "custom sectors compared with logged times" || ok

# ---- Thunderhill West: RTK GPS drives against the surveyed edges ----
# coordinates of a KML element (LineString or Placemark NAME) as lon,lat lines
coords() { tr ' \t' '\n\n' < "$1" | awk -v name="$2" 'index($0, "<name>" name "</name>") || name == "" { on = 1 }
  on && /<coordinates>/ { sub(/.*<coordinates>/, ""); inside = 1 } inside && /<\/coordinates>/ { sub(/<\/coordinates>.*/, ""); if ($0 != "") print; exit }
  inside && $0 != "" { print }'; }
kml() { printf '<?xml version="1.0"?><kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><LineString><coordinates>\n'; cat; printf '</coordinates></LineString></Placemark></kml>\n'; }
# a GPX track of the drive's points, timed at 20 m/s along them
gpx() { awk -F, 'BEGIN { print "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"t\" xmlns=\"http://www.topografix.com/GPX/1/1\"><trk><trkseg>" }
  { if (NR > 1) { dx = ($1 - x) * 111320 * cos($2 * 3.14159265 / 180); dy = ($2 - y) * 110540; d = sqrt(dx * dx + dy * dy) / 20; t += d > 0.01 ? d : 0.01 }
    x = $1; y = $2; printf "<trkpt lat=\"%.9f\" lon=\"%.9f\"><time>2016-05-28T10:%02d:%06.3fZ</time></trkpt>\n", $2, $1, int(t / 60), t - 60 * int(t / 60) }
  END { print "</trkseg></trk></gpx>" }'; }
coords "$th/myplaces.kml" InnerPerimeter | kml > th_left.kml
coords "$th/myplaces.kml" OuterPerimeter | kml > th_right.kml
"$rbl" road build th_left.kml th_right.kml -o th.csv > /dev/null 2>&1 || { echo "setup: Thunderhill road"; exit 1; }
coords "$th/inside_20160528-105735.log.json-fixed-rtk.kml" "" | gpx > inside.gpx
coords "$th/outside_20160528-111333.log.seg1.json-fixed-rtk.kml" "" | gpx > outside.gpx
coords "$th/center_20160528-111333.log.seg3.json-all-rtk.kml" "" | gpx > center.gpx
expect 0 "the inside drive's lap between two crossings" "its one complete lap" -- "$rbl" telemetry --road th.csv --log inside.gpx -o t5
expect 2 "the centre drive starts mid-lap" "crosses the line 1 time" -- "$rbl" telemetry --road th.csv --log center.gpx -o t6
expect 2 "the outside drive starts in the pit lane" "samples lie on th.csv" -- "$rbl" telemetry --road th.csv --log outside.gpx -o t7
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" -o mugello.csv --step 4 > /dev/null
expect 2 "Thunderhill on Mugello" "[0-9] km beyond the edges" -- "$rbl" telemetry --road mugello.csv --log inside.gpx -o t8
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
