#!/usr/bin/env bash
# Submits a sharded `varen register` run to Slurm: one job array of N shards (shard.sbatch), each
# fitting the prototypes it needs or waiting for the shard that fits them (the output folder's
# prototype locks), then one job that runs after every task ended (merge.sbatch) and merges the
# shard summaries into OUT/summary.json and writes OUT/report.html.
#
#   tools/slurm/submit.sh DATASET --out OUT --tasks N [--cpus C] [--partition P] [--time T]
#                         [--varen PATH] [--model M] [-- extra varen register flags]
#
# The shards run with --resume, so submitting the same command again (or `scontrol requeue` of a
# task) recomputes only what is missing or invalid. Logs: OUT/slurm/shard-<i>.log, OUT/slurm/merge.log.
# Prints "array_job=<id> merge_job=<id>".
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }

dataset="" out="" tasks="" cpus=1 partition="" time_limit="" varen="$here/../../build/varen" model=""
register_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --tasks) tasks="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --partition) partition="$2"; shift 2 ;;
    --time) time_limit="$2"; shift 2 ;;
    --varen) varen="$2"; shift 2 ;;
    --model) model="$2"; shift 2 ;;
    --) shift; register_flags=("$@"); break ;;
    -h|--help) usage ;;
    -*) echo "submit.sh: unknown flag $1" >&2; usage ;;
    *) [ -z "$dataset" ] || { echo "submit.sh: a second dataset $1" >&2; usage; }; dataset="$1"; shift ;;
  esac
done
[ -n "$dataset" ] && [ -n "$out" ] && [ -n "$tasks" ] || usage
[[ "$tasks" =~ ^[0-9]+$ ]] && [ "$tasks" -ge 2 ] || { echo "submit.sh: --tasks: expected a count >= 2, got $tasks" >&2; exit 2; }
[[ "$cpus" =~ ^[0-9]+$ ]] && [ "$cpus" -ge 1 ] || { echo "submit.sh: --cpus: expected a count >= 1, got $cpus" >&2; exit 2; }
[ -d "$dataset" ] || { echo "submit.sh: $dataset: no such dataset folder" >&2; exit 1; }
[ -x "$varen" ] || { echo "submit.sh: $varen: no varen executable (build it, or give --varen)" >&2; exit 1; }
command -v sbatch >/dev/null || { echo "submit.sh: sbatch not found (no Slurm client on this machine)" >&2; exit 1; }

# The tasks may start on other machines and in other folders: every path absolute.
dataset="$(cd "$dataset" && pwd)"
mkdir -p "$out/slurm"
out="$(cd "$out" && pwd)"
varen="$(cd "$(dirname "$varen")" && pwd)/$(basename "$varen")"
report_flags=()
if [ -n "$model" ]; then
  model="$(cd "$(dirname "$model")" && pwd)/$(basename "$model")"
  register_flags=(--model "$model" "${register_flags[@]}")
  report_flags=(--model "$model")
fi

common=(--parsable --cpus-per-task="$cpus" --open-mode=append)
[ -z "$partition" ] || common+=(--partition="$partition")
[ -z "$time_limit" ] || common+=(--time="$time_limit")

array_job="$(sbatch "${common[@]}" --job-name=varen-register --array=0-$((tasks - 1)) --requeue \
  --output="$out/slurm/shard-%a.log" "$here/shard.sbatch" "$varen" "$dataset" "$out" "$tasks" "${register_flags[@]}")"
array_job="${array_job%%;*}"
merge_job="$(sbatch "${common[@]}" --job-name=varen-merge --dependency=afterany:"$array_job" \
  --output="$out/slurm/merge.log" "$here/merge.sbatch" "$varen" "$out" "$tasks" "${report_flags[@]}")"
merge_job="${merge_job%%;*}"
echo "array_job=$array_job merge_job=$merge_job"
