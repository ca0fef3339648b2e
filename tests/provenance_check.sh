#!/usr/bin/env bash
# Provenance: the summary JSON and the CSV header comments of the CLI's outputs carry the version, the command
# line and each input file with its size and SHA-256 (compared with coreutils' sha256sum and stat); study.csv
# names its columns by the --label values.
# usage: provenance_check.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -uo pipefail
cli=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
passed=0; failed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }
bad() { echo "FAILED: $*"; failed=$((failed + 1)); }
data=$src/examples/data/mugello
veh=$src/examples/vehicles/supersport.yaml
version=$("$cli" --version | awk '{print $2}')

"$cli" road build "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" --2d -o road2d.csv --report build.json > /dev/null 2>&1
"$cli" lap --road road2d.csv --vehicle "$veh" --integrator grid -o ch.csv --summary lap.json > /dev/null 2>&1
# the input lines: file, size and hash as coreutils gives them
expect_input() { # FILE OUTPUT
  local size hash; size=$(stat -c %s "$1"); hash=$(sha256sum "$1" | cut -d' ' -f1)
  grep -qF "# input: $1, $size bytes, sha256 $hash" "$2"
}
expect_json() { # FILE JSON
  local size hash; size=$(stat -c %s "$1"); hash=$(sha256sum "$1" | cut -d' ' -f1)
  grep -qF "{\"file\": \"$1\", \"size_bytes\": $size, \"sha256\": \"$hash\"}" "$2"
}
head -n 1 ch.csv | grep -qF "# ribbonlap $version: $cli lap --road road2d.csv --vehicle $veh --integrator grid -o ch.csv --summary lap.json" \
  && expect_input road2d.csv ch.csv && expect_input "$veh" ch.csv && [ "$(grep -c '^# input:' ch.csv)" -eq 2 ] \
  && ok "channel CSV: version, command line, 2 inputs with size and sha256" || bad "channel CSV header: $(grep '^#' ch.csv)"
grep -qF "\"provenance\": {\"ribbonlap_version\": \"$version\", \"command_line\": \"$cli lap --road road2d.csv" lap.json \
  && expect_json road2d.csv lap.json && expect_json "$veh" lap.json && grep -q '"lap_time_s"' lap.json \
  && ok "summary JSON: provenance with both inputs, the summary after it" || bad "summary JSON: $(head -c 600 lap.json)"
expect_input "$data/mugello_left_3d.kml" road2d.csv && expect_input "$data/mugello_right_3d.kml" road2d.csv \
  && expect_json "$data/mugello_left_3d.kml" build.json \
  && ok "ribbon CSV and build report: both KML edges" || bad "ribbon provenance: $(grep '^#' road2d.csv)"
# the ribbon with its provenance lines reads back (the lap above ran on it), and the channel CSV as a path
"$cli" lap --road road2d.csv --vehicle "$veh" --integrator grid --path ch.csv > /dev/null 2>&1 \
  && ok "outputs with provenance comments read back as inputs" || bad "reading ch.csv back as a path"

# study.csv: columns by label
"$cli" lap --road road2d.csv --vehicle "$veh" --integrator grid > /dev/null 2>&1
cp road2d.csv other.csv
"$cli" study --vehicle "$veh" --road road2d.csv --label 2D --road other.csv --label "flat copy" -o study > /dev/null 2>&1
header=$(grep -v '^#' study/study.csv | head -n 1)
case "$header" in
  distance_m,v_mps_2D,*dt_s_2D,*v_mps_flat_copy,*dt_s_flat_copy) ok "study.csv columns by label: $(echo "$header" | cut -c1-80)..." ;;
  *) bad "study.csv header: $header" ;;
esac
grep -q "^# input: other.csv" study/study.csv && ok "study.csv provenance" || bad "study.csv provenance"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
