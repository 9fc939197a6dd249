#!/usr/bin/env bash
# Generates the example dataset the README's main job runs on: 2 simulated horses, each with a
# prototype scan and one 8-frame sequence of about 60k raw points per frame, into
# <build-dir>/examples/horses (ground truth under .../horses/ground-truth). Deterministic: the
# same model, motions and binary give the same bytes. Skipped when the stamp of those inputs
# (build/examples/.horses.stamp) is unchanged. Usage: tools/scripts/make-example-data.sh <build-dir>
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:?usage: tools/scripts/make-example-data.sh <build-dir>}" && pwd)"
varen="$build/varen"
model="${VAREN_MODEL:-$build/share/models/horse-default/model.npz}"
motions="$root/share/configs/motions.json"
out="$build/examples/horses"
args=(--horses 2 --frames 8 --sequences-per-horse 1 --motions walk-in-place lift-front
  --points-per-frame 60000 --seed 2026 --units mm)

for input in "$varen" "$model" "$motions"; do
  if [ ! -f "$input" ]; then
    echo "make-example-data: missing $input (build the CLI and the default model first: tools/setup.sh)" >&2
    exit 1
  fi
done
stamp="$( (sha256sum "$varen" "$model" "$motions" | cut -d' ' -f1; echo "${args[*]}") | sha256sum | cut -d' ' -f1)"
stamp_file="$build/examples/.horses.stamp"
if [ -d "$out" ] && [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ]; then
  echo "make-example-data: $out is up to date"
  exit 0
fi
# Built next to the target and renamed, so an interrupted run never leaves a partial dataset.
staging="$out.tmp-$$"
trap 'rm -rf "$staging"' EXIT
rm -rf "$staging"
"$varen" synth dataset --out "$staging" --model "$model" --motions-file "$motions" "${args[@]}"
rm -rf "$out"
mkdir -p "$(dirname "$out")"
mv "$staging" "$out"
trap - EXIT
echo "$stamp" > "$stamp_file"
echo "make-example-data: wrote $out"
