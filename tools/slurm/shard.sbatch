#!/usr/bin/env bash
# One array task of a sharded `varen register` run (submit.sh submits it): shard
# $SLURM_ARRAY_TASK_ID of N, resuming what an earlier (killed or requeued) run of it left.
# Arguments: VAREN DATASET OUT N [extra `varen register` flags...]
set -euo pipefail
varen="$1" dataset="$2" out="$3" count="$4"
shift 4
threads="${SLURM_CPUS_PER_TASK:-1}"
echo "shard ${SLURM_ARRAY_TASK_ID}/${count}: job ${SLURM_JOB_ID} on $(hostname), restart ${SLURM_RESTART_COUNT:-0}, $(date -u +%FT%TZ)"
exec "$varen" register "$dataset" --out "$out" --shard "${SLURM_ARRAY_TASK_ID}/${count}" --threads "$threads" \
  --resume --log-json "$@"
