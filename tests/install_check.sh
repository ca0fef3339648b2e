#!/usr/bin/env bash
# The installed library as a downstream project sees it. cmake --install into a temporary prefix, then:
#  1. the one installed header, <ribbonlap/ribbonlap.h>, compiles on its own in C11 and in C++17, and no
#     module header is installed;
#  2. the shared library exports the facade and nothing else (cmake/ribbonlap.map), and every function it
#     exports has C linkage in C++ (a C++ program takes the address of each one through
#     <ribbonlap/ribbonlap.h> and links: a declaration without extern "C" fails here);
#  3. tests/consumer's C and C++ programs build with CMake (find_package) and with pkg-config, and run: each
#     builds the Mugello ribbon from the bundled edges and runs a Level-1 lap on its centreline; all four
#     must print the same lap, and it must equal the installed CLI's lap on the ribbon the CLI builds.
# usage: install_check.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
prefix=$work/prefix
passed=0; failed=0
ok() { echo "ok: $*"; passed=$((passed + 1)); }
bad() { echo "FAILED: $*"; failed=$((failed + 1)); }
cflags=(-Wall -Wextra -Wpedantic -Werror)

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
inc=$prefix/include
libdir=$(dirname "$(find "$prefix" -name 'libribbonlap.so' | head -n 1)")
pcdir=$(dirname "$(find "$prefix" -name 'ribbonlap.pc' | head -n 1)")
[ -f "$inc/ribbonlap/ribbonlap.h" ] && [ -d "$pcdir" ] && [ -f "$libdir/cmake/ribbonlap/ribbonlapConfig.cmake" ] \
  && ok "installed: $(ls "$inc/ribbonlap" | wc -l) headers, $(basename "$libdir")/libribbonlap.so, cmake package, pkgconfig/ribbonlap.pc" \
  || bad "installed tree incomplete: $(cd "$prefix" && find . -type f | sort | tr '\n' ' ')"

# 1. each header alone, as <ribbonlap/...>, in C and C++
header_failures=0
for h in "$inc"/ribbonlap/*.h; do
  name=$(basename "$h")
  printf '#include <ribbonlap/%s>\nint rbl_header_check;\n' "$name" > "$work/one.c"
  cc -std=c11 "${cflags[@]}" -I"$inc" -fsyntax-only "$work/one.c" 2> "$work/one.log" \
    || { header_failures=$((header_failures + 1)); echo "  C: $name"; cat "$work/one.log"; }
  c++ -std=c++17 "${cflags[@]}" -I"$inc" -fsyntax-only -x c++ "$work/one.c" 2> "$work/one.log" \
    || { header_failures=$((header_failures + 1)); echo "  C++: $name"; cat "$work/one.log"; }
done
[ "$header_failures" -eq 0 ] && ok "each of $(ls "$inc"/ribbonlap/*.h | wc -l) headers compiles alone in C11 and C++17" \
  || bad "$header_failures header compilations failed"
[ "$(ls "$inc"/ribbonlap)" = "ribbonlap.h" ] && ok "the one public header is installed: include/ribbonlap/ribbonlap.h" \
  || bad "headers installed beside the facade: $(ls "$inc"/ribbonlap | tr '\n' ' ')"

# 2. C linkage of every exported function
nm -D --defined-only "$libdir/libribbonlap.so" | awk '$2 != "A" {sub(/@.*/, "", $3); print $3}' | sort > "$work/symbols.txt"
grep -E '^(ribbonlap_|rbl_version)' "$work/symbols.txt" > "$work/exports.txt" || true
others=$(grep -vE '^(ribbonlap_|rbl_version$|rbl_version_number$)' "$work/symbols.txt" | head -n 5 | tr '\n' ' ' || true)
[ -z "$others" ] && [ -s "$work/exports.txt" ] && ok "libribbonlap.so exports the facade only: $(wc -l < "$work/exports.txt") symbols" \
  || bad "libribbonlap.so exports more than the facade: $others"
{
  echo '#include <ribbonlap/ribbonlap.h>'
  echo 'using any_function = void (*)();'
  echo 'any_function volatile sink;'
  echo 'int main() {'
  sed 's/.*/    sink = reinterpret_cast<any_function>(\&&);/' "$work/exports.txt"
  echo '    return 0;'
  echo '}'
} > "$work/linkage.cpp"
if c++ -std=c++17 -I"$inc" "$work/linkage.cpp" -o "$work/linkage" -L"$libdir" -lribbonlap 2> "$work/linkage.log"; then
  ok "all $(wc -l < "$work/exports.txt") exported functions have C linkage in C++"
else
  bad "C++ linkage: $(grep -o "undefined reference to [^ ]*" "$work/linkage.log" | sort -u | head -n 5 | tr '\n' ' ' || true)"
  head -n 20 "$work/linkage.log"
fi

# 3a. the consumers with CMake
if cmake -S "$src/tests/consumer" -B "$work/cmake" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
     > "$work/configure.log" 2>&1 && cmake --build "$work/cmake" > "$work/build.log" 2>&1; then
  ok "CMake: find_package(ribbonlap) $(grep -o 'ribbonlap [0-9.]* from' "$work/configure.log" | cut -d' ' -f2), lap_c and lap_cpp built"
else
  bad "CMake consumer build"; tail -n 20 "$work/configure.log" "$work/build.log"
fi
# 3b. the consumers with pkg-config
export PKG_CONFIG_PATH=$pcdir
pc_cflags=$(pkg-config --cflags ribbonlap); pc_libs=$(pkg-config --libs ribbonlap)
mkdir -p "$work/pkgconfig"
# shellcheck disable=SC2086
if cc -std=c11 "${cflags[@]}" $pc_cflags "$src/tests/consumer/lap.c" -o "$work/pkgconfig/lap_c" $pc_libs \
     2> "$work/pkgconfig/build.log" \
   && c++ -std=c++17 "${cflags[@]}" $pc_cflags "$src/tests/consumer/lap.cpp" -o "$work/pkgconfig/lap_cpp" $pc_libs \
     2>> "$work/pkgconfig/build.log"; then
  ok "pkg-config: ribbonlap $(pkg-config --modversion ribbonlap), cflags '$pc_cflags', libs '$pc_libs'"
else
  bad "pkg-config consumer build"; cat "$work/pkgconfig/build.log"
fi

# 3c. run the four programs and the CLI on the bundled Mugello example
data=$src/examples/data/mugello
vehicle=$src/examples/vehicles/supersport.yaml
laps=()
for prog in cmake/lap_c cmake/lap_cpp pkgconfig/lap_c pkgconfig/lap_cpp; do
  if out=$(LD_LIBRARY_PATH="$libdir" "$work/$prog" "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" "$vehicle" 2>&1); then
    echo "--- $prog"; echo "$out"
    laps+=("$(echo "$out" | grep '^lap:')")
  else
    bad "$prog failed: $out"
  fi
done
"$prefix/bin/ribbonlap" road build "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" -o "$work/road.csv" > "$work/cli.log"
"$prefix/bin/ribbonlap" lap --road "$work/road.csv" --vehicle "$vehicle" --jerk long --summary "$work/lap.json" >> "$work/cli.log"
cli_time=$(sed -n 's/.*"lap_time_s": *\([0-9.eE+-]*\).*/\1/p' "$work/lap.json")
echo "--- installed CLI: lap_time_s $cli_time"
if [ ${#laps[@]} -eq 4 ] && [ "$(printf '%s\n' "${laps[@]}" | sort -u | wc -l)" -eq 1 ]; then
  ok "the four consumers print the same lap: ${laps[0]}"
  t=$(echo "${laps[0]}" | sed -n 's/.*m, \([0-9.]*\) s,.*/\1/p')
  if awk -v a="$t" -v b="$cli_time" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(b > 100 && d <= 3e-5) }'; then
    ok "their lap time $t s equals the CLI's $cli_time s (within 3e-5 s, 2e-7 relative: the CLI reads its ribbon back from CSV, whose last digits move CVODE's steps, and CVODE runs at rtol 1e-7)"
  else
    bad "lap time $t s against the CLI's $cli_time s"
  fi
  case "${laps[0]}" in *"stations"*) ;; *) bad "unexpected lap line" ;; esac
else
  bad "the consumers disagree or failed: $(printf '[%s] ' "${laps[@]}")"
fi
grep -q -- "-1.1026 g (stoppie)" <<< "$(LD_LIBRARY_PATH="$libdir" "$work/cmake/lap_c" "$data/mugello_left_3d.kml" "$data/mugello_right_3d.kml" "$vehicle")" \
  && ok "envelope through the installed library: -1.1026 g (stoppie) at 20 m/s" || bad "envelope value"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
