#!/usr/bin/env bash
# Builds the tests and benchmarks of the build in build/ (tools/setup.sh makes it and builds only
# the CLI; this is a no-op when they are up to date), then runs the test suite: one ctest test per
# module's test binary. Extra arguments go to ctest, e.g. `tools/test.sh -R registration` for one
# binary or `tools/test.sh -L slow` for the long runs that are excluded by default (each of those
# is its own ctest test). `build/tests/varen_model_tests --gtest_filter='Jacobian*'` runs some tests
# of one binary.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VAREN_BUILD_DIR:-$root/build}"
if [ ! -f "$build/CMakeCache.txt" ]; then
  echo "test: no build in $build; run tools/setup.sh first" >&2
  exit 1
fi
if [ ! -f "$build/CTestTestfile.cmake" ]; then
  echo "test: $build is configured with VAREN_BUILD_TESTS=OFF; no tests to run" >&2
  exit 1
fi
cmake --build "$build" -j "$(nproc)"
label_filter=(-LE 'slow|fuzz')
for argument in "$@"; do
  case "$argument" in -L|-LE|--label-regex|--label-exclude) label_filter=() ;; esac
done
cd "$build"
ctest --output-on-failure -j "$(nproc)" "${label_filter[@]}" "$@"
