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
# --samples 10000 --seed 7 --set '/controller/robust/law="switching"') go in RPBC_ARGS, quoted
# as on a shell command line, and must be the same for every task: `rpbc merge` refuses shards
# of different specs or seeds. Task ids must be 1…N, one per shard (--array=1-N, optionally
# with a %limit); a 0-based or stepped array would leave shards out, and is refused.
#SBATCH --job-name=rpbc-montecarlo
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=rpbc-montecarlo-%A_%a.log
set -euo pipefail
: "${SPEC:?set SPEC to the campaign spec}"
: "${OUT:?set OUT to the output directory}"
: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N}"
RPBC="${RPBC:-rpbc}"
# Slurm ≥ 20.02 sets SLURM_ARRAY_TASK_COUNT; SHARDS overrides it (needed when only some tasks
# are re-submitted, e.g. --array=3,7, where the count is not the number of shards).
N="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set SHARDS to the number of array tasks}}"
K="$SLURM_ARRAY_TASK_ID"
if ! [ "$K" -ge 1 ] 2>/dev/null || ! [ "$K" -le "$N" ]; then
  echo "slurm_montecarlo.sbatch: task id $K is not one of 1…$N: submit with --array=1-$N" >&2
  exit 2
fi
mkdir -p "$OUT"
# RPBC_ARGS is read as a shell command line, so quoted values (with spaces) pass intact.
eval "extra=(${RPBC_ARGS:-})"
exec "$RPBC" montecarlo "$SPEC" --shard "$K/$N" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard_$K" --resume --progress none "${extra[@]}"
