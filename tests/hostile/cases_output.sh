# Hostile cases: output paths (issue 15 "Lost input", "Half-done outputs"; issue 20 temporary files). Sourced by
# tests/hostile.sh, which defines hcase and runs each case in a fresh copy of the fixtures.
#
# For every command, each output option is tried against each input (the same name, another spelling, a hard
# link, a symlink to it), a missing folder, a folder where a file is asked, a file where a folder is asked, the
# same file for two outputs, and "-" for a folder. Every case keeps an earlier valid output on the command line,
# so that "nothing created" also checks that no earlier output is left behind.

# out_file_cases CMD_NAME "BASE ARGS" "OUTPUT OPTIONS (file)" "INPUT OPTION=PATH ..." EXT [EXTRA_VALID_OUTPUT]
# BASE ARGS name the inputs; EXTRA_VALID_OUTPUT ("-o good.csv") is added to every case (a required output or an
# earlier one that must not be left behind).
out_file_cases() {
  local cmd=$1 base=$2 outs=$3 ins=$4 ext=$5 extra=${6:-}
  local out in opt path first_path="" first_opt=""
  for out in $outs; do
    local e=$ext
    [ "$out" = "--report" ] && e=html
    [ "$out" = "--plot" ] && e=png
    local keep=$extra
    [ "${extra%% *}" = "$out" ] && keep=""
    for in in $ins; do
      opt=${in%%=*}; path=${in#*=}
      [ -z "$first_path" ] && first_path=$path && first_opt=$opt
      # shellcheck disable=SC2086
      hcase "${cmd}${out}=${opt}" 2 "$out names the input of $opt" -- $base $keep $out "$path"
    done
    # the first input by other names: ./x, the absolute path, a hard link, a symlink
    # shellcheck disable=SC2086
    hcase "${cmd}${out}=dot_${first_opt}" 2 "names the input of $first_opt" -- $base $keep $out "./$first_path"
    # shellcheck disable=SC2086
    hcase "${cmd}${out}=abs_${first_opt}" 2 "names the input of $first_opt" -- $base $keep $out "$work/cases/${cmd}${out}=abs_${first_opt}/$first_path"
    # shellcheck disable=SC2086
    hcase "${cmd}${out}=hardlink_${first_opt}" 2 "names the input of $first_opt" --setup "ln $first_path hard.$e" -- $base $keep $out "hard.$e"
    # shellcheck disable=SC2086
    hcase "${cmd}${out}=symlink_${first_opt}" 2 "names the input of $first_opt" --setup "ln -s $first_path soft.$e" -- $base $keep $out "soft.$e"
    # a missing folder (up front: nothing computed, no earlier output left), a folder, a file as its folder
    # shellcheck disable=SC2086
    hcase "${cmd}${out}_missing_folder" 2 "$out: folder nowhere does not exist" -- $base $keep $out "nowhere/x.$e"
    # shellcheck disable=SC2086
    hcase "${cmd}${out}_folder" 2 "$out names a folder" --setup "mkdir adir" -- $base $keep $out adir
    # shellcheck disable=SC2086
    hcase "${cmd}${out}_under_file" 2 "$out: plain.txt is not a folder" -- $base $keep $out "plain.txt/x.$e"
  done
}

# out_dir_cases CMD_NAME "BASE ARGS" DIR_OPTION "INPUT OPTION=PATH ..." [EXTRA_VALID_OUTPUT]
out_dir_cases() {
  local cmd=$1 base=$2 out=$3 ins=$4 extra=${5:-}
  local in opt path
  for in in $ins; do
    opt=${in%%=*}; path=${in#*=}
    # shellcheck disable=SC2086
    hcase "${cmd}${out}=${opt}" 2 "$out names a file" -- $base $extra $out "$path"
  done
  # shellcheck disable=SC2086
  hcase "${cmd}${out}_plain_file" 2 "$out names a file" -- $base $extra $out plain.txt
  # shellcheck disable=SC2086
  hcase "${cmd}${out}_symlink_to_file" 2 "$out names a file" --setup "ln -s plain.txt linked.txt" -- $base $extra $out linked.txt
  # shellcheck disable=SC2086
  hcase "${cmd}${out}_stdout" 2 "$out: standard output cannot hold a folder" -- $base $extra $out -
  # shellcheck disable=SC2086
  hcase "${cmd}${out}_under_file" 2 "$out: plain.txt is not a folder" -- $base $extra $out plain.txt/sub
  # shellcheck disable=SC2086
  hcase "${cmd}${out}_under_file_deep" 2 "$out: plain.txt is not a folder" -- $base $extra $out plain.txt/sub/deeper
}

# two outputs on one file: the second is refused, neither written
# same_out_case CMD_NAME "BASE ARGS" OPT1 OPT2 FILE
same_out_case() {
  # shellcheck disable=SC2086
  hcase "${1}${3}=${4}" 2 "$4 names the output of $3" -- $2 $3 "$5" $4 "$5"
}

R="road.csv"; V="veh.yaml"
# ---- lap (issue 15: -o = --road, --summary = --vehicle) ----
out_file_cases lap "lap --road $R --vehicle $V --path path.csv" "-o --summary --report" \
  "--road=$R --vehicle=$V --path=path.csv" csv "--plot-dir plots"
out_dir_cases lap "lap --road $R --vehicle $V --path path.csv" --plot-dir "--road=$R --vehicle=$V --path=path.csv" "-o good.csv"
same_out_case lap "lap --road $R --vehicle $V" -o --summary same.json
same_out_case lap "lap --road $R --vehicle $V" --summary --report same.html
# ---- optimize (issue 15: -o = --init) ----
out_file_cases optimize "optimize --road $R --vehicle $V --init path.csv --max-iter 1 --quiet" "-o --summary --report" \
  "--road=$R --vehicle=$V --init=path.csv" csv "-o good.csv"
out_dir_cases optimize "optimize --road $R --vehicle $V --max-iter 1 --quiet" --plot-dir "--road=$R --vehicle=$V" "-o good.csv"
same_out_case optimize "optimize --road $R --vehicle $V --max-iter 1 --quiet" -o --summary same.csv
# ---- check (issue 15: --summary = --path) ----
out_file_cases check "check --road $R --vehicle $V --path path.csv" "--summary" "--path=path.csv --road=$R --vehicle=$V" json
# ---- crosscheck ----
out_file_cases crosscheck "crosscheck --road $R --vehicle $V --ocp channels.csv" "-o --summary" \
  "--ocp=channels.csv --road=$R --vehicle=$V" csv
out_dir_cases crosscheck "crosscheck --road $R --vehicle $V --ocp channels.csv" --plot-dir "--ocp=channels.csv" "-o good.csv"
same_out_case crosscheck "crosscheck --road $R --vehicle $V --ocp channels.csv" -o --summary same.csv
# ---- envelope ----
out_file_cases envelope "envelope --vehicle $V --v-step 10 --g-step 0.5 --alpha-count 8" "-o --plot" "--vehicle=$V" csv
same_out_case envelope "envelope --vehicle $V --v-step 10 --g-step 0.5 --alpha-count 8" -o --plot same.png
# ---- road build (issue 15: --report = the left KML) ----
out_file_cases road_build "road build left.kml right.kml --step 8" "-o --report" \
  "argument=left.kml" csv "-o good.csv"
hcase "road_build-o=right.kml" 2 "-o names the input of argument 2" -- road build left.kml right.kml --step 8 -o right.kml
hcase "road_build--report=right.kml" 2 "--report names the input of argument 2" -- road build left.kml right.kml --step 8 -o good.csv --report right.kml
same_out_case road_build "road build left.kml right.kml --step 8" -o --report same.json
# ---- road compare ----
out_dir_cases road_compare "road compare $R road2d.csv --vehicle $V" -o "--first=$R --second=road2d.csv --vehicle=$V"
# ---- study ----
study="study --vehicle $V --road $R --label 3D --road road2d.csv --label 2D --step 4"
out_dir_cases study "$study" -o "--road=$R --road2=road2d.csv --vehicle=$V"
out_file_cases study "$study" "--report" "--road=$R --vehicle=$V" html "-o sdir"
# ---- sweep and sweep merge ----
out_file_cases sweep "sweep spec.yaml --jobs 1 --quiet" "-o" "argument=spec.yaml" csv
hcase "sweep-o=spec_after_options" 2 "-o names the input of argument 1" -- sweep --jobs 1 --quiet -o spec.yaml spec.yaml
out_dir_cases sweep "sweep spec.yaml --jobs 1 --quiet" --lines "--spec=spec.yaml" "-o good.csv"
out_file_cases sweep_merge "sweep merge part.csv" "-o" "argument=part.csv" csv
# ---- sensitivity ----
out_file_cases sensitivity "sensitivity --road $R --vehicle $V --path path.csv --keys chassis.mass --step 4 --quiet" \
  "-o --plot" "--road=$R --vehicle=$V --path=path.csv" csv
same_out_case sensitivity "sensitivity --road $R --vehicle $V --keys chassis.mass --step 4 --quiet" -o --plot same.png
# ---- telemetry ----
tele="telemetry --road $R --log logged.csv --against channels.csv"
out_dir_cases telemetry "$tele" -o "--road=$R --log=logged.csv --against=channels.csv"
out_file_cases telemetry "$tele" "--report" "--log=logged.csv --road=$R --against=channels.csv" html "-o tdir"
# ---- a few more: report names, a symlink to a folder where a file is asked, a dangling link into nowhere ----
hcase "lap--report_stdout" 2 "--report -: expected a file name ending in .pdf or .html" -- lap --road $R --vehicle $V -o good.csv --report -
hcase "optimize--report_txt" 2 "--report notes.txt: expected a file name ending in .pdf or .html" -- \
  optimize --road $R --vehicle $V --max-iter 1 --quiet -o good.csv --report notes.txt
hcase "lap--summary_symlink_to_folder" 2 "--summary names a folder" --setup "mkdir d && ln -s d dirlink" -- \
  lap --road $R --vehicle $V -o good.csv --summary dirlink
hcase "lap--summary_dangling_link_nowhere" 2 "--summary: folder nowhere does not exist" --setup "ln -s nowhere/x.json dangling.json" -- \
  lap --road $R --vehicle $V -o good.csv --summary dangling.json
hcase "study--report_in_missing_folder" 2 "--report: folder nowhere does not exist" -- $study -o sdir --report nowhere/r.html
