#!/usr/bin/env bash
# The job after the array of a sharded `varen register` run (submit.sh submits it): merges the
# shard summaries into OUT/summary.json and writes OUT/report.html. It runs after every task
# ended, failed or not, and fails naming the shards without a summary.
# Arguments: VAREN OUT N [extra `varen report` flags...]
set -euo pipefail
varen="$1" out="$2" count="$3"
shift 3
echo "merge of ${count} shards: job ${SLURM_JOB_ID} on $(hostname), $(date -u +%FT%TZ)"
"$varen" merge-shards "$out" --shards "$count"
"$varen" report "$out" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
