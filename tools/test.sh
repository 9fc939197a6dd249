#!/usr/bin/env bash
# Runs the test suite of the build in build/ (tools/setup.sh makes it). Extra arguments go to
# ctest, e.g. `tools/test.sh -R Jacobian` or `tools/test.sh -L slow` for the long runs that are
# excluded by default.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VAREN_BUILD_DIR:-$root/build}"
if [ ! -f "$build/CTestTestfile.cmake" ]; then
  echo "test: no build in $build; run tools/setup.sh first" >&2
  exit 1
fi
label_filter=(-LE 'slow|fuzz')
for argument in "$@"; do
  case "$argument" in -L|-LE|--label-regex|--label-exclude) label_filter=() ;; esac
done
cd "$build"
ctest --output-on-failure -j "$(nproc)" "${label_filter[@]}" "$@"
