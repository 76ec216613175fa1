#!/bin/bash
# A Monte Carlo campaign as a Slurm job array: task K of N runs shard K/N of the campaign.
#
#   SPEC=experiments/campaign_low_impedance.json OUT=/scratch/$USER/mc_low \
#     sbatch --array=1-16 --cpus-per-task=4 scripts/slurm_montecarlo.sbatch
#   # when every task has finished:
#   rpbc merge /scratch/$USER/mc_low/merged /scratch/$USER/mc_low/shard_*
#
# Each task writes OUT/shard_K. A task that is requeued or re-submitted continues where it
# stopped (--resume), and a finished shard is not recomputed. Extra rpbc arguments (e.g.
# --samples 10000 --seed 7 --set …) go in RPBC_ARGS and must be the same for every task:
# `rpbc merge` refuses shards of different specs or seeds.
#SBATCH --job-name=rpbc-montecarlo
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=rpbc-montecarlo-%A_%a.log
set -euo pipefail
: "${SPEC:?set SPEC to the campaign spec}"
: "${OUT:?set OUT to the output directory}"
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N}"
RPBC="${RPBC:-rpbc}"
# Slurm ≥ 20.02 sets SLURM_ARRAY_TASK_COUNT; SHARDS overrides it (e.g. for --array=1-16%4).
N="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set SHARDS to the number of array tasks}}"
K="$SLURM_ARRAY_TASK_ID"
mkdir -p "$OUT"
# shellcheck disable=SC2086  # RPBC_ARGS is a list of arguments
exec "$RPBC" montecarlo "$SPEC" --shard "$K/$N" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard_$K" --resume --progress none ${RPBC_ARGS:-}
