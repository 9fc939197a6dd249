#!/usr/bin/env bash
# The foreign-horse benchmark: generates a set of share/configs/foreign_benchmark.json with
# `varen synth dataset --foreign`, registers it with `varen register`, runs `varen eval`, and
# prints the model fit's surface distance to the true (foreign-topology) surface, both ways, per
# horse prototype, then the registration's (personal shapes, tracked and refined frames, drift).
#   tools/scripts/foreign-benchmark.sh BUILD_DIR OUT_DIR [--set dev|heldout] [--frames N] [--prototypes-only]
#                                      [--dataset DIR] [--config register.json]
# --dataset registers an existing set instead of generating one into OUT_DIR/dataset (two configs
# compared on one set); --config is `varen register --config`.
# OUT_DIR/dataset holds the scans and OUT_DIR/dataset/ground-truth the truth, OUT_DIR/run the
# registration, OUT_DIR/surface-distance.csv the table. An existing dataset is kept (delete
# OUT_DIR to regenerate). Needs jq. The surface distance is measured by the foreign test binary
# (ForeignBenchmarkTable, over tools/evaluation/surface_distance.h), which also measures the prototypes
# that `varen register` failed, from their clean + fit steps.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
usage="usage: $0 BUILD_DIR OUT_DIR [--set dev|heldout] [--frames N] [--prototypes-only] [--dataset DIR] [--config FILE]"
[ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }
build="$(cd "$1" && pwd)"; out="$2"; shift 2
set_name=dev; frames=""; prototypes_only=0; dataset=""; register_config=()
while [ $# -gt 0 ]; do
  case "$1" in
    --set) set_name="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --prototypes-only) prototypes_only=1; shift ;;
    --dataset) dataset="$2"; shift 2 ;;
    --config) [ -f "$2" ] || { echo "error: --config: $2: no such file" >&2; exit 1; }
      register_config=(--config "$2"); shift 2 ;;
    *) echo "error: $1: unknown option (expected --set, --frames, --prototypes-only, --dataset or --config)" >&2; exit 2 ;;
  esac
done
config="$root/share/configs/foreign_benchmark.json"
command -v jq > /dev/null || { echo "error: foreign-benchmark.sh needs jq (apt-get install jq)" >&2; exit 1; }
jq -e --arg s "$set_name" '.sets[$s]' "$config" > /dev/null ||
  { echo "error: --set: unknown set '$set_name' (known: $(jq -r '.sets | keys | join(", ")' "$config"))" >&2; exit 1; }
cli="$build/varen"; tests="$build/tests/varen_foreign_tests"
[ -x "$cli" ] || { echo "error: $cli: no varen binary (make -C $build varen)" >&2; exit 1; }
[ -x "$tests" ] || { echo "error: $tests: no test binary (make -C $build varen_foreign_tests)" >&2; exit 1; }
model="$build/share/models/horse-default/model.npz"
[ -f "$model" ] || "$root/tools/scripts/build-default-model.sh" "$build"

get() { jq -r --arg s "$set_name" ".sets[\$s].$1" "$config"; }
frames="${frames:-$(get frames)}"
sequences="$(get sequences_per_horse)"
[ "$prototypes_only" = 1 ] && sequences=0
gait_flags=()
for gait in $(jq -r --arg s "$set_name" '.sets[$s].gaits[]' "$config"); do gait_flags+=(--gait "$gait"); done

if [ -n "$dataset" ]; then
  [ -f "$dataset/ground-truth/dataset.json" ] || { echo "error: --dataset: $dataset/ground-truth/dataset.json: no such file" >&2; exit 1; }
fi
mkdir -p "$out"
dataset="${dataset:-$out/dataset}"
if [ ! -f "$dataset/ground-truth/dataset.json" ]; then
  "$cli" synth dataset --foreign --model "$model" --out "$dataset" --horses "$(get horses)" --frames "$frames" \
    --sequences-per-horse "$sequences" --seed "$(get seed)" --points-per-frame "$(get points_per_frame)" \
    --vertices "$(get vertices)" "${gait_flags[@]}"
fi
"$cli" register "$dataset" --out "$out/run" --model "$model" "${register_config[@]}" --resume --quiet ||
  echo "note: varen register failed some items (listed in $out/run/summary.json)"
# Vertex errors need the model's topology; on foreign truth eval reports the scan distances only.
"$cli" eval "$out/run" > "$out/eval.log" 2>&1 || echo "note: varen eval: $(tail -n 1 "$out/eval.log")"
"$cli" eval "$out/run" --ground-truth "$dataset/ground-truth" > "$out/eval-ground-truth.log" 2>&1 ||
  echo "note: varen eval --ground-truth: $(tail -n 1 "$out/eval-ground-truth.log")"
# A prototype `register` failed (a diverged fit, an unreadable scan) has no model.ply; measure
# its prototype fit from the same two steps (`varen clean`, `varen fit`) instead.
for truth in "$dataset"/ground-truth/horse_*; do
  horse="$(basename "$truth")"; fit="$out/run/$horse/prototype/model.ply"
  [ -f "$fit" ] && continue
  steps="$out/prototype-fits/$horse"; mkdir -p "$steps" "$(dirname "$fit")"
  "$cli" clean "$dataset/$horse/prototype/scan.ply" --out "$steps/cleaned.ply" --units auto > "$steps/log.txt" 2>&1
  "$cli" fit "$steps/cleaned.ply" --landmarks "$dataset/$horse/prototype/scan.landmarks.json" --model "$model" \
    --out "$steps/fit" >> "$steps/log.txt" 2>&1
  ln -sf "$(cd "$steps" && pwd)/fit/cleaned.ply" "$fit"
  echo "note: $horse: register failed its prototype ($(jq -r --arg h "$horse" '[.failures[]? | select(tostring | contains($h)) | .reason][0] // "see summary.json"' "$out/run/summary.json")); measured the clean + fit steps"
done
VAREN_FOREIGN_RUN="$out/run" VAREN_FOREIGN_TRUTH="$dataset/ground-truth" VAREN_FOREIGN_TABLE="$out/surface-distance.csv" \
  "$tests" --gtest_filter='ForeignBenchmarkTable.*' 2>&1 | grep -v '^\[\|^Note\|^$' || true
# The registration as `register` made it, against the truth (eval.json): per prototype the model fit and
# the personal shape (refined.ply), per sequence the tracked frames' means over frames.
jq -r '
  def f: if . == null then "-" else (. * 10 | round / 10 | tostring) end;
  def avg: if length == 0 then null else add / length end;
  def median: if length == 0 then null else sort | .[(length - 1) / 2 | floor] end;
  "prototype  horse      model fit to/from truth  personal shape to/from truth  where the scan saw it (mm)",
  (.prototypes.frames[] | .surface_truth as $s |
    "           \(.horse)  \($s.model_fit_mm.to_truth.mean | f) / \($s.model_fit_mm.from_truth.mean | f)" +
    "              \($s.refined_mm.to_truth.mean | f) / \($s.refined_mm.from_truth.mean | f)" +
    "              \($s.refined_mm.to_truth_seen.mean | f) / \($s.refined_mm.from_truth_seen.mean | f)"),
  "sequence   horse      gait    frames ok  model fit to truth mean/worst frame  from truth  refined to/from truth  where seen  drift median/p95 (mm)",
  (.sequences[] | [.frames[] | select(.status == "ok" and .surface_truth != null)] as $ok |
    [$ok[] | .surface_truth.model_fit_mm.to_truth.mean] as $m |
    "           \(.horse)  \(.sequence)  \(.frames | length) \($ok | length)   " +
    "\($m | avg | f) / \($m | max | f)   \([$ok[] | .surface_truth.model_fit_mm.from_truth.mean] | avg | f)   " +
    "\([$ok[] | .surface_truth.refined_mm.to_truth.mean] | avg | f) / \([$ok[] | .surface_truth.refined_mm.from_truth.mean] | avg | f)   " +
    "\([$ok[] | .surface_truth.refined_mm.to_truth_seen.mean // empty] | avg | f) / \([$ok[] | .surface_truth.refined_mm.from_truth_seen.mean // empty] | avg | f)   " +
    "\([$ok[] | .drift.refined_mm.median // empty] | median | f) / \([$ok[] | .drift.refined_mm.p95 // empty] | median | f)")
' "$out/run/eval.json" | tee "$out/registration-table.txt"
echo "set $set_name: $(jq -r '.horses | length' "$dataset/ground-truth/dataset.json") horses; tables $out/surface-distance.csv, $out/registration-table.txt"
