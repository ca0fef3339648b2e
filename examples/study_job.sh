#!/usr/bin/env bash
# Example 2: a 2D-versus-3D study of Mugello: the flat and the 3D ribbon from the same KML edges, the
# Supersport bike on both, aligned by distance; report, CSV and plots in OUT.
# usage: examples/study_job.sh RIBBONLAP OUT
set -euo pipefail
rbl=${1:?path to the ribbonlap program}
out=${2:?output folder}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
"$rbl" road build "$here/data/mugello/mugello_left_3d.kml" "$here/data/mugello/mugello_right_3d.kml" -o "$out/mugello_3d.csv" > /dev/null
"$rbl" road build "$here/data/mugello/mugello_left_3d.kml" "$here/data/mugello/mugello_right_3d.kml" --2d -o "$out/mugello_2d.csv" > /dev/null
"$rbl" study --vehicle "$here/vehicles/supersport.yaml" --road "$out/mugello_2d.csv" --label 2D \
  --road "$out/mugello_3d.csv" --label 3D -o "$out/study" --report "$out/study/study_report.pdf"
