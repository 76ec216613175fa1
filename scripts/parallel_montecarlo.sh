#!/usr/bin/env bash
# A Monte Carlo campaign split into shards run side by side on one machine (or, with GNU
# parallel's --sshlogin, on several), then merged into the single run's exact result.
#
#   scripts/parallel_montecarlo.sh SPEC OUT SHARDS [JOBS] [-- rpbc montecarlo arguments…]
#   scripts/parallel_montecarlo.sh experiments/campaign_low_impedance.json results/mc_low 8 2 \
#     -- --samples 2000
#
# Shards go to OUT/shard_K, the merged campaign to OUT/merged. Uses GNU parallel when it is
# installed, otherwise xargs -P. Re-running continues unfinished shards (--resume). The exit
# code is the merge's (0, or 3 when a sample or check failed), 1 when a shard did not finish.
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,11p' "$0" >&2
  exit 2
fi
spec="$1" out="$2" shards="$3"
shift 3
jobs=1
if [ $# -gt 0 ] && [ "$1" != "--" ]; then jobs="$1"; shift; fi
[ $# -gt 0 ] && [ "$1" == "--" ] && shift
rpbc="${RPBC:-rpbc}"
mkdir -p "$out"
run_shard() {  # K; exit 3 (a failed sample or check) still leaves a complete shard
  local rc=0
  "$rpbc" montecarlo "$spec" --shard "$1/$shards" --threads 1 --out "$out/shard_$1" \
    --resume --progress none --quiet "${extra[@]}" || rc=$?
  if [ "$rc" -eq 3 ]; then rc=0; fi
  return "$rc"
}
extra=("$@")
export -f run_shard
export rpbc spec shards out
# parallel and xargs cannot export arrays: the extra arguments go through a quoted string
# (empty when there are none: printf '%q ' with no argument would make one empty argument).
extra_q=""
if [ $# -gt 0 ]; then extra_q="$(printf '%q ' "$@")"; fi
export extra_q
status=0
if command -v parallel >/dev/null; then
  seq 1 "$shards" | parallel -j "$jobs" 'eval "extra=($extra_q)"; run_shard {}' || status=$?
else
  seq 1 "$shards" | xargs -P "$jobs" -I{} bash -c 'eval "extra=($extra_q)"; run_shard {}' ||
    status=$?
fi
# A shard that failed (an interruption, a refused command line) is not merged, even when an
# older run left its results there: the merge would combine another campaign's shards.
if [ "$status" -ne 0 ]; then
  echo "parallel_montecarlo.sh: a shard failed (its message is above); nothing merged." \
    "An interrupted shard continues when this command is run again." >&2
  exit 1
fi
shard_dirs=()
for k in $(seq 1 "$shards"); do shard_dirs+=("$out/shard_$k"); done
exec "$rpbc" merge "$out/merged" "${shard_dirs[@]}" --force
