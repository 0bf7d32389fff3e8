#!/usr/bin/env bash
# The step after a sweep's array job (submit.sh makes it depend on afterok of the array):
# merges OUT/shard-*/results.jsonl into OUT/results.csv and OUT/results.jsonl, and fails when
# a case is missing.
#SBATCH --job-name=patwin-collect
#SBATCH --cpus-per-task=1
#SBATCH --output=patwin-collect-%j.out
set -euo pipefail
: "${OUT:?OUT (the output directory) is not set}"
exec "${PATWIN:-patwin}" sweep collect "$OUT"
