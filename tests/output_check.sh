#!/usr/bin/env bash
# Output transactions end to end (issue 15 "Lost input", "Half-done outputs"; issue 20 CWE-59), the cases
# that succeed or need more than the hostile battery's checks:
#  - a symlink at an output is followed: its target gets the output, the link stays a link;
#  - symlinks planted at the old predictable temporary names (<out>.tmp.<pid>) are never written through, and
#    no temporary file is left beside the outputs;
#  - "-" is standard output (no file named "-"), /dev/stdout and a FIFO are written in place and stay what
#    they are, /dev/null takes an output;
#  - a missing folder is found before any work (nothing printed, nothing written);
#  - a later output that fails (a full device) leaves no earlier output behind;
#  - an output folder given twice, the report inside the output folder it creates (telemetry), and a folder
#    created with the folders above it.
# usage: output_check.sh RIBBONLAP SOURCE_DIR WORK_DIR
set -u
rbl=$(readlink -f "$1"); src=$(readlink -f "$2"); work=$(readlink -m "$3")
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -f err.txt ] && sed 's/^/    /' err.txt | head -3; }
veh=$src/examples/vehicles/supersport.yaml
"$rbl" road build "$src/examples/data/mugello/mugello_left_3d.kml" "$src/examples/data/mugello/mugello_right_3d.kml" \
  -o road.csv --step 4 > /dev/null 2>&1 || { echo "setup: road build failed"; exit 1; }
lap() { "$rbl" lap --road road.csv --vehicle "$veh" --step 4 "$@"; }
# nothing but the expected names in the folder (no temporary left: .rbl-*, *.tmp.*)
no_temporaries() { ! find . -name '.rbl-*' -o -name '*.tmp.*' | grep -q .; }

# a symlink at the output is followed: the link stays, its target (in another folder) gets the summary
mkdir -p sub
ln -s sub/real.json link.json
if lap --summary link.json > out.txt 2> err.txt && [ -L link.json ] && grep -q '"lap_time_s"' sub/real.json; then ok
else bad "symlink at the output followed"; fi
# a chain of links, to a target that does not exist yet
ln -s link2.json chain.json; ln -s sub/chained.json link2.json
if lap --summary chain.json > out.txt 2> err.txt && [ -L chain.json ] && [ -L link2.json ] && grep -q '"lap_time_s"' sub/chained.json
then ok; else bad "a chain of symlinks followed"; fi

# symlinks planted at the old temporary names <out>.tmp.<pid> for the next pids: the victim is unchanged
echo "secret" > victim; chmod 600 victim
# (one process plants them all, so that the lap's pid falls in the window: pids are handed out in order)
next=$(sh -c 'echo $$')
python3 -c 'import os, sys
for p in range(int(sys.argv[1]), int(sys.argv[1]) + 400):
    for n in ("planted.json", "planted.csv"): os.symlink(sys.argv[2], "%s.tmp.%d" % (n, p))' "$((next + 2))" "$work/victim"
if lap --summary planted.json -o planted.csv > out.txt 2> err.txt && [ "$(cat victim)" = "secret" ] && \
   [ "$(stat -c %a victim)" = 600 ] && grep -q '"lap_time_s"' planted.json && head -1 planted.csv | grep -q '^s_m'
then ok; else bad "symlinks planted at temporary names not followed"; fi
rm -f planted.*.tmp.*
if no_temporaries; then ok; else bad "temporary files left: $(find . -name '.rbl-*' -o -name '*.tmp.*' | head -3)"; fi

# "-" is standard output: the summary after the lap's text, no file named "-"
if lap --summary - > out.txt 2> err.txt && grep -q '"lap_time_s"' out.txt && grep -q '^lap time' out.txt && [ ! -e ./- ]
then ok; else bad "--summary - to standard output"; fi
if lap -o - > out.txt 2> err.txt && grep -q '^s_m,' out.txt && [ ! -e ./- ]; then ok; else bad "-o - to standard output"; fi
# /dev/stdout through a pipe and to a file: written in place, /dev/stdout stays a link
if lap --summary /dev/stdout 2> err.txt | grep -q '"lap_time_s"' && [ -L /dev/stdout ]; then ok
else bad "--summary /dev/stdout through a pipe"; fi
if lap --summary /dev/stdout > redirected.txt 2> err.txt && grep -q '"lap_time_s"' redirected.txt && [ -L /dev/stdout ]
then ok; else bad "--summary /dev/stdout into a file"; fi
# a FIFO is written in place and stays a FIFO
mkfifo fifo
timeout 60 cat fifo > from_fifo.txt &
reader=$!
if lap --summary fifo > out.txt 2> err.txt; wait "$reader"; [ -p fifo ] && grep -q '"lap_time_s"' from_fifo.txt
then ok; else bad "--summary FIFO"; fi
# /dev/null takes outputs and stays a character device
if lap -o /dev/null --summary /dev/null > out.txt 2> err.txt && [ -c /dev/null ]; then ok; else bad "-o /dev/null"; fi

# a missing folder is found before any work: exit 2, one line, the lap not even run, nothing written
rm -f early.csv
lap -o early.csv --summary nodir/s.json > out.txt 2> err.txt; code=$?
if [ "$code" -eq 2 ] && [ "$(wc -l < err.txt)" -eq 1 ] && grep -q 'nodir/s.json: --summary: folder nodir does not exist' err.txt \
   && [ ! -s out.txt ] && [ ! -e early.csv ] && no_temporaries
then ok; else bad "missing folder up front (exit $code)"; fi

# a later output that fails when it is written (a full device) leaves no earlier output
if [ -c /dev/full ]; then
  rm -rf late.csv late_plots
  lap -o late.csv --plot-dir late_plots --summary /dev/full > out.txt 2> err.txt; code=$?
  if [ "$code" -eq 2 ] && [ "$(wc -l < err.txt)" -eq 1 ] && grep -q '/dev/full: --summary: cannot write' err.txt && \
     [ ! -e late.csv ] && [ ! -e late_plots ] && no_temporaries
  then ok; else bad "a failing later output leaves nothing (exit $code)"; fi
fi
# a failing run (bad vehicle key after the outputs were staged) leaves nothing
lap -o fail.csv --summary fail.json --plot-dir fail_plots --set chassis.nosuchkey=1 > out.txt 2> err.txt; code=$?
if [ "$code" -eq 2 ] && [ ! -e fail.csv ] && [ ! -e fail.json ] && [ ! -e fail_plots ] && no_temporaries
then ok; else bad "a failing run leaves nothing (exit $code)"; fi

# folders: created with the folders above them, into an existing folder (merged), the report inside the
# output folder that the command creates
if lap --plot-dir deep/er/plots > out.txt 2> err.txt && [ -s deep/er/plots/lap_speed.png ] && no_temporaries
then ok; else bad "--plot-dir with missing folders above it"; fi
mkdir -p existing; echo keep > existing/keep.txt
if lap --plot-dir existing > out.txt 2> err.txt && [ -s existing/lap_speed.png ] && [ "$(cat existing/keep.txt)" = keep ] \
   && no_temporaries
then ok; else bad "--plot-dir into an existing folder"; fi
"$rbl" lap --road road.csv --vehicle "$veh" -o sim.csv > /dev/null 2>&1
awk -F, 'BEGIN { OFS = ","; print "time_s,speed_kph,x_m,y_m"; next_t = 0.1 }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { t = $col["t_s"]; if (t >= next_t) { print t, $col["v_mps"] * 3.6, $col["x_m"], $col["y_m"]; next_t += 0.25 } }' sim.csv > logged.csv
if "$rbl" telemetry --road road.csv --log logged.csv --against sim.csv -o tele --report tele/report.html > out.txt 2> err.txt \
   && [ -s tele/report.html ] && no_temporaries
then ok; else bad "telemetry --report inside the -o folder it creates"; fi

# check exits 3 on a contact and still writes its summary
printf 's_m,n_m\n0,4.6\n1300,4.6\n2600,4.6\n3900,4.6\n' > wall.csv
"$rbl" check --road road.csv --vehicle "$veh" --path wall.csv --summary contact.json > out.txt 2> err.txt; code=$?
if [ "$code" -eq 3 ] && [ -s contact.json ] && no_temporaries; then ok; else bad "check exit 3 writes its summary (exit $code)"; fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
