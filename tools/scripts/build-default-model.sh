#!/usr/bin/env bash
# Builds the default horse model into <build>/share/models/horse-default/model.npz, where the
# default-model lookup finds it. tools/setup.sh calls this with its build directory. Skips the
# work when the model is newer than both the recipe and the CLI binary; concurrent calls (parallel
# test processes) build once.
#   tools/scripts/build-default-model.sh [BUILD_DIR]      (default: $VAREN_BUILD_DIR or build/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-${VAREN_BUILD_DIR:-$root/build}}"
recipe="$root/share/models/horse-default/recipe.json"
cli="$build/varen"
out="$build/share/models/horse-default/model.npz"

if [ ! -x "$cli" ]; then
  echo "build-default-model: $cli not found; build the toolkit first (tools/setup.sh)" >&2
  exit 1
fi
up_to_date() { [ -f "$out" ] && [ "$out" -nt "$recipe" ] && [ "$out" -nt "$cli" ]; }
if up_to_date; then
  echo "build-default-model: $out is up to date"
  exit 0
fi
mkdir -p "$(dirname "$out")"
# Test processes run in parallel and each asks for the model: one builds, the others wait for it.
exec 9> "$out.lock"
flock 9
if up_to_date; then
  echo "build-default-model: $out is up to date"
  exit 0
fi
start=$(date +%s%N)
"$cli" model build --recipe "$recipe" --out "$out" --quiet
echo "build-default-model: wrote $out in $(( ($(date +%s%N) - start) / 1000000 )) ms"
