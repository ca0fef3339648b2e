#!/usr/bin/env bash
# The Python package as a new user installs it: the C library installed into a prefix, a venv with the
# system's site packages (Debian's numpy, pandas, matplotlib, pytest, setuptools), and one pip command that
# builds the extension from python/ with no package index; then the package's pytest suite against the
# installed CLI, including the example script.
# usage: python_check.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
py=/usr/bin/python3
for m in venv numpy pandas matplotlib pytest setuptools wheel; do
  "$py" -c "import $m" 2> /dev/null || { echo "python_check: skipped: Debian's python3 lacks '$m' (.ci/setup-deps installs it)"; exit 77; }
done
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
pcdir=$(dirname "$(find "$work/prefix" -name ribbonlap.pc | head -n 1)")
"$py" -m venv --system-site-packages "$work/venv"
# (a copy of python/, so that the build leaves nothing in the source tree)
cp -r "$src/python" "$work/python"
PKG_CONFIG_PATH=$pcdir "$work/venv/bin/pip" install --no-build-isolation --no-index "$work/python" > "$work/pip.log" 2>&1 \
  || { cat "$work/pip.log"; exit 1; }
echo "installed: $(grep -o 'Successfully installed.*' "$work/pip.log")"
# the package from the venv, not from the copy: run outside it
cd "$work"
RBL_SOURCE_DIR=$src RBL_CLI=$work/prefix/bin/ribbonlap PYTHONDONTWRITEBYTECODE=1 \
  "$work/venv/bin/python" -m pytest -q -p no:cacheprovider "$src/python/tests"
