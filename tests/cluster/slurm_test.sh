#!/usr/bin/env bash
# A sharded `varen register` under a real Slurm (tools/slurm/local-cluster.sh: munged, slurmctld
# and slurmd on localhost, 2 CPUs), submitted with tools/slurm/submit.sh:
#   1. 4 shards of a 2-horse, 6-sequence dataset give the same bytes (params, meshes, scans,
#      alignments) and the same summary counts as one process, each prototype fitted by one shard;
#   2. one array task cancelled mid-run: the merge refuses, naming the shard; the task requeued
#      resumes, and the result is again the same bytes, with no temporary or lock file left.
# Prints the wall times it measured. Exit 77 (skipped) when Slurm or munge is not installed.
#
#   slurm_test.sh VAREN SOURCE_DIR WORK_DIR
set -euo pipefail
varen="$1" source_dir="$2" work="$3"
for program in munged slurmctld slurmd sbatch scontrol jq; do
  if ! command -v "$program" >/dev/null; then
    echo "SKIPPED: $program is not installed (tools/setup.sh --test-tools installs Slurm, munge and jq)"
    exit 77
  fi
done
slurm="$source_dir/tools/slurm"
rm -rf "$work"
mkdir -p "$work"
cluster="$work/cluster"
trap '"$slurm/local-cluster.sh" stop "$cluster"; scancel --quiet --user "$(id -un)" 2>/dev/null || true' EXIT
eval "$("$slurm/local-cluster.sh" start "$cluster" --cpus 2)"

fail() { echo "FAILED: $*" >&2; exit 1; }
now() { date +%s.%N; }
seconds_since() { echo "$(now) $1" | awk '{printf "%.1f", $1 - $2}'; }
job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }
# Waits until no task of job $1 is pending or running (at most $2 seconds).
wait_for_job() {
  local deadline=$((SECONDS + $2))
  while squeue -h -j "$1" -t PENDING,RUNNING,CONFIGURING,COMPLETING 2>/dev/null | grep -q .; do
    [ $SECONDS -lt $deadline ] || fail "job $1 still runs after $2 s: $(squeue -h -j "$1")"
    sleep 0.5
  done
}
# The files a run's training outputs consist of, and that they are byte-identical to $1's.
same_outputs() {
  local reference="$1" run="$2" listing_a listing_b
  listing_a="$(cd "$reference" && find . -type f \( -name params.json -o -name '*.ply' -o -name '*.npz' -o -name '*.npy' \) | LC_ALL=C sort)"
  listing_b="$(cd "$run" && find . -type f \( -name params.json -o -name '*.ply' -o -name '*.npz' -o -name '*.npy' \) | LC_ALL=C sort)"
  [ "$listing_a" = "$listing_b" ] || fail "$run holds other files than $reference: $(diff <(echo "$listing_a") <(echo "$listing_b") | head -5)"
  local count=0
  while read -r file; do
    cmp -s "$reference/$file" "$run/$file" || fail "$run/$file differs from $reference/$file"
    count=$((count + 1))
  done <<< "$listing_a"
  local leftovers
  leftovers="$(find "$run" \( -name '*.tmp*' -o -name '*.lock' -o -name '*.lock.*' \) | head -5)"
  [ -z "$leftovers" ] || fail "$run has left-over files: $leftovers"
  local counts='.counts | del(.frames_resumed)'
  [ "$(jq -S "$counts" "$reference/summary.json")" = "$(jq -S "$counts" "$run/summary.json")" ] ||
    fail "$run/summary.json counts differ: $(jq -c .counts "$run/summary.json") vs $(jq -c .counts "$reference/summary.json")"
  [ "$(jq -S '[.failures[] | .item] | sort' "$reference/summary.json")" = "$(jq -S '[.failures[] | .item] | sort' "$run/summary.json")" ] ||
    fail "$run/summary.json failures differ"
  echo "  $count files byte-identical to $reference, summary counts equal"
}
# Each horse's prototype fitted by exactly one shard of the run in $1.
fitted_once() {
  local horses fitted
  horses="$(jq -r '.prototypes | keys[]' "$1/summary.json" | wc -l)"
  fitted="$(jq -r '.prototypes | to_entries[] | select(.value == "fitted") | .key' "$1"/summary-shard-*-of-4.json | LC_ALL=C sort | uniq -c | awk '$1 == 1' | wc -l)"
  [ "$horses" -gt 0 ] && [ "$fitted" = "$horses" ] || fail "$1: not every prototype was fitted exactly once: $(jq -c .prototypes "$1"/summary-shard-*.json | tr '\n' ' ')"
}

dataset="$work/dataset"
"$varen" synth dataset --out "$dataset" --horses 2 --sequences-per-horse 3 --frames 2 --units mm --seed 2026 >/dev/null

start="$(now)"
"$varen" register "$dataset" --out "$work/single" --threads 2 --jobs 2 --quiet
echo "one process (2 threads, 2 jobs): $(seconds_since "$start") s"

echo "1. four shards"
start="$(now)"
read -r array_job merge_job <<< "$("$slurm/submit.sh" "$dataset" --out "$work/sharded" --tasks 4 --cpus 1 --varen "$varen" |
  sed 's/array_job=\([0-9]*\) merge_job=\([0-9]*\)/\1 \2/')"
wait_for_job "$array_job" 600
wait_for_job "$merge_job" 120
echo "  submitted to merged and reported: $(seconds_since "$start") s"
[ "$(job_state "$merge_job")" = COMPLETED ] || fail "merge job $merge_job: $(job_state "$merge_job"); $(cat "$work/sharded/slurm/merge.log")"
[ -s "$work/sharded/report.html" ] || fail "no report.html"
same_outputs "$work/single" "$work/sharded"
fitted_once "$work/sharded"
for shard in 0 1 2 3; do
  echo "  shard $shard: $(jq -r '"\(.timings.total_seconds | . * 10 | round / 10) s in varen, \(.counts.frames) frames, prototypes \(.prototypes | tostring)"' "$work/sharded/summary-shard-$shard-of-4.json")"
done
# Scheduler latency, to the second: submission to the first task's start, last shard's end to the merge's start.
epoch() { date -u -d "$1" +%s; }
first_start="$(sed -n 's/^shard .*, \([0-9T:-]*Z\)$/\1/p' "$work/sharded"/slurm/shard-*.log | LC_ALL=C sort | head -1)"
last_end="$(jq -r .finished "$work/sharded"/summary-shard-*-of-4.json | LC_ALL=C sort | tail -1)"
merge_start="$(sed -n 's/^merge .*, \([0-9T:-]*Z\)$/\1/p' "$work/sharded/slurm/merge.log")"
echo "  first task started $(( $(epoch "$first_start") - ${start%.*} )) s after submission; merge started $(( $(epoch "$merge_start") - $(epoch "$last_end") )) s after the last shard ended"

echo "2. one task cancelled mid-run, then requeued"
out="$work/requeued"
read -r array_job merge_job <<< "$("$slurm/submit.sh" "$dataset" --out "$out" --tasks 4 --cpus 1 --varen "$varen" |
  sed 's/array_job=\([0-9]*\) merge_job=\([0-9]*\)/\1 \2/')"
scontrol hold "$merge_job"
# Shard 1's sequences: every 4th of the sorted "<horse>/<sequence>" list, from the second.
mapfile -t shard1 < <(cd "$dataset" && ls -d horse_*/sequences/* | sed 's|/sequences/|/|' | LC_ALL=C sort | awk 'NR % 4 == 2')
[ ${#shard1[@]} -gt 0 ] || fail "shard 1 has no sequence"
first_frame_done() {
  local key
  for key in "${shard1[@]}"; do
    compgen -G "$out/${key%%/*}/sequences/${key#*/}/frame_*/metrics.json" >/dev/null && return 0
  done
  return 1
}
deadline=$((SECONDS + 300))
until first_frame_done; do
  [ $SECONDS -lt $deadline ] || fail "shard 1 wrote no frame in 300 s"
  sleep 0.2
done
scancel "${array_job}_1"
deadline=$((SECONDS + 60))
while squeue -h -j "${array_job}_1" -t RUNNING,COMPLETING 2>/dev/null | grep -q .; do
  [ $SECONDS -lt $deadline ] || fail "task ${array_job}_1 still runs after scancel"
  sleep 0.2
done
wait_for_job "$array_job" 600
[ ! -f "$out/summary-shard-1-of-4.json" ] || fail "the cancelled shard wrote its summary: it finished before the cancel"
if "$varen" merge-shards "$out" --shards 4 > "$work/early-merge.txt" 2>&1; then fail "merge-shards accepted a run missing shard 1"; fi
grep -q "(shard 1)" "$work/early-merge.txt" || fail "merge-shards did not name shard 1: $(cat "$work/early-merge.txt")"
echo "  merge refused: $(cat "$work/early-merge.txt")"
scontrol requeue "${array_job}_1"
# Slurm holds a requeued job back for a while; start it now.
scontrol update JobId="${array_job}_1" StartTime=now
scontrol release "$merge_job"
wait_for_job "$array_job" 600
wait_for_job "$merge_job" 120
[ "$(job_state "$merge_job")" = COMPLETED ] || fail "merge job $merge_job: $(job_state "$merge_job"); $(cat "$out/slurm/merge.log")"
grep -q "restart 1" "$out/slurm/shard-1.log" || fail "shard 1 did not run a second time: $(cat "$out/slurm/shard-1.log")"
resumed="$(jq '.counts.frames_resumed' "$out/summary-shard-1-of-4.json")"
[ "$resumed" -ge 1 ] || fail "the requeued shard 1 resumed no frame"
echo "  requeued shard 1 resumed $resumed frames of its first run"
same_outputs "$work/single" "$out"
echo "PASSED"
