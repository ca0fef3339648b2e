#!/usr/bin/env bash
# cmake --install into a temporary prefix, then configure, build and run a downstream project that uses
# find_package(ribbonlap) and the C API.
# usage: install_check.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src/tests/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
out=$(LD_LIBRARY_PATH="$work/prefix/lib" "$work/consumer/consumer")
echo "$out"
case "$out" in *"-1.1026 g (stoppie)"*) echo "1 passed, 0 failed" ;; *) echo "0 passed, 1 failed"; exit 1 ;; esac
