#!/usr/bin/env bash
# Run every libFuzzer harness for SECONDS each, from a copy of its seed corpus and regressions, under ASan+UBSan
# (the RBL_FUZZ build). A crash ends that harness's run; its input is copied to tests/fuzz/regressions/<harness>/
# (keep it: CTest replays it in every build) and the script exits 1 after the other harnesses.
# usage: run.sh BIN_DIR SOURCE_DIR(tests/fuzz) SECONDS WORK_DIR
set -u
bin=$1; here=$2; seconds=$3; work=$4
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
mkdir -p "$work"
for h in csv ribbon edges vehicle npy xyline; do
  rm -rf "$work/$h"; mkdir -p "$work/$h/corpus" "$work/$h/artifacts" "$work/$h/tmp"
  cp "$here/corpus/$h/"* "$work/$h/corpus/" 2> /dev/null
  cp "$here/regressions/$h/"* "$work/$h/corpus/" 2> /dev/null
  TMPDIR="$work/$h/tmp" "$bin/fuzz_$h" -max_total_time="$seconds" -max_len=65536 -timeout=20 -rss_limit_mb=2048 \
    -artifact_prefix="$work/$h/artifacts/" "$work/$h/corpus" > "$work/$h/log.txt" 2>&1
  code=$?
  runs=$(grep -o 'Done [0-9]* runs' "$work/$h/log.txt" | awk '{print $2}')
  [ -z "$runs" ] && runs=$(grep -o '^#[0-9]*' "$work/$h/log.txt" | tail -1 | tr -d '#')
  crashes=$(ls "$work/$h/artifacts" | wc -l)
  echo "fuzz_$h: ${runs:-0} executions in ${seconds} s, exit $code, $crashes finding(s)"
  if [ "$code" -ne 0 ] || [ "$crashes" -gt 0 ]; then
    status=1
    for a in "$work/$h/artifacts/"*; do
      [ -e "$a" ] || continue
      cp "$a" "$here/regressions/$h/"
      echo "  kept $(basename "$a") in tests/fuzz/regressions/$h/"
    done
    grep -m5 "ERROR\|runtime error" "$work/$h/log.txt" | sed 's/^/  /'
  fi
done
exit $status
