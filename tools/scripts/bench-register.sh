#!/usr/bin/env bash
# End-to-end benchmark of `varen register` on the example dataset (tools/scripts/make-example-data.sh):
# registers it into a temporary folder and prints the process's wall and CPU time, the wall and
# CPU seconds of each phase (prototype fit; per frame: clean, track, refine, postclean) from
# summary.json's timings, and frames per minute.
#   tools/scripts/bench-register.sh [BUILD_DIR] [more `varen register` flags, e.g. --threads 2]
# BUILD_DIR defaults to $VAREN_BUILD_DIR or build/; $VAREN_CLI, $VAREN_MODEL and $VAREN_DATASET
# override the binary, the model and the dataset (default: the build's). Per-phase CPU is the
# process's CPU during the phase, exact with one job (the default) and an upper bound with
# --jobs N > 1. Needs jq to read summary.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then build="$1"; shift; elif [ -n "${VAREN_BUILD_DIR:-}" ]; then build="$VAREN_BUILD_DIR"; fi
cli="${VAREN_CLI:-$build/varen}"
model="${VAREN_MODEL:-$build/share/models/horse-default/model.npz}"
dataset="${VAREN_DATASET:-$build/examples/horses}"
command -v jq > /dev/null || { echo "error: bench-register.sh needs jq (apt-get install jq)" >&2; exit 1; }
[ -x "$cli" ] || { echo "error: $cli: no varen binary (build it, or set VAREN_CLI)" >&2; exit 1; }
[ -f "$model" ] || { echo "error: $model: no model (tools/scripts/build-default-model.sh $build, or set VAREN_MODEL)" >&2; exit 1; }
[ -d "$dataset" ] || { echo "error: $dataset: no dataset (tools/scripts/make-example-data.sh $build, or set VAREN_DATASET)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
TIMEFORMAT='%R %U %S'
{ time "$cli" register "$dataset" --out "$work/out" --model "$model" --quiet "$@" 2> "$work/log.txt"; } 2> "$work/time.txt" ||
  { cat "$work/log.txt" >&2; exit 1; }
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"
read -r wall user sys < "$work/time.txt"

echo "date:     $(date -u '+%Y-%m-%d %H:%M UTC'); $(nproc) cores; load average before $load_before, after $load_after"
echo "command:  $cli register $dataset --out TMP --model $model --quiet $*"
awk -v w="$wall" -v u="$user" -v s="$sys" \
  'BEGIN { printf "process:  %.1f s wall, %.1f s CPU (%.1f user + %.1f system), CPU / wall %.2f\n", w, u + s, u, s, (u + s) / w }'
jq -r '
  def f: . * 100 | round / 100 | tostring;
  def phase($p; $name): "\($name) \(.seconds_per_item[$p] // 0 | f) s wall / \(.cpu_seconds_per_item[$p] // 0 | f) s CPU";
  "run:      \(.counts.frames) frames (\(.counts.frames_ok) ok, \(.counts.frames_exported) exported), \(.threads) threads, \(.jobs) jobs",
  "phases:   prototypes \(.timings.prototypes_seconds | f) s wall; sequences \(.timings.sequences_seconds | f) s wall; total \(.timings.total_seconds | f) s\(if .timings.peak_memory_mb then "; peak memory \(.timings.peak_memory_mb | f) MiB" else "" end)",
  (.timings.prototype_phases | "prototype (mean of \(.items)): " +
     ([phase("clean"; "clean"), phase("fit"; "fit"), phase("postclean"; "postclean"), phase("total"; "total")] | join(", "))),
  (.timings.frame_phases | "frame (mean of \(.items)): " +
     ([phase("clean"; "clean"), phase("fit"; "track"), phase("refine"; "refine"), phase("postclean"; "postclean"),
       phase("total"; "total")] | join(", "))),
  "rate:     \(.timings.frames_per_minute | f) frames per minute (sequences phase)"
' "$work/out/summary.json"
