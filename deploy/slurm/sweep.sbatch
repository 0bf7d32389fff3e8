#!/usr/bin/env bash
# One shard of a patwin sweep per array task. submit.sh submits it with SWEEP (the sweep file),
# OUT (the output directory) and PATWIN (the binary) in the environment, as absolute paths.
# patwin picks the shard itself from SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT and
# SLURM_ARRAY_TASK_MIN and writes OUT/shard-I-of-N/results.{csv,jsonl}.
#SBATCH --job-name=patwin-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=patwin-sweep-%A_%a.out
set -euo pipefail
: "${SWEEP:?SWEEP (the sweep file) is not set}"
: "${OUT:?OUT (the output directory) is not set}"
echo "patwin sweep: array task ${SLURM_ARRAY_TASK_ID:-none} (ids ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}, ${SLURM_ARRAY_TASK_COUNT:-?} tasks) of job ${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-?}} on $(hostname -s)" >&2
# One worker per CPU that Slurm gave the task.
exec "${PATWIN:-patwin}" sweep "$SWEEP" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet
