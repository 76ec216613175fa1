#!/usr/bin/env bash
# A Monte Carlo campaign split into shards run side by side on one machine (or, with GNU
# parallel's --sshlogin, on several), then merged into the single run's exact result.
#
#   scripts/parallel_montecarlo.sh SPEC OUT SHARDS [JOBS] [-- rpbc montecarlo arguments…]
#   scripts/parallel_montecarlo.sh experiments/campaign_low_impedance.json results/mc_low 8 2 \
#     -- --samples 2000
#
# Shards go to OUT/shard_K, the merged campaign to OUT/merged. Uses GNU parallel when it is
# installed, otherwise xargs -P. Re-running continues unfinished shards (--resume).
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,10p' "$0" >&2
  exit 2
fi
spec="$1" out="$2" shards="$3"
shift 3
jobs=1
if [ $# -gt 0 ] && [ "$1" != "--" ]; then jobs="$1"; shift; fi
[ $# -gt 0 ] && [ "$1" == "--" ] && shift
rpbc="${RPBC:-rpbc}"
mkdir -p "$out"
run_shard() {  # K
  "$rpbc" montecarlo "$spec" --shard "$1/$shards" --threads 1 --out "$out/shard_$1" \
    --resume --progress none --quiet "${extra[@]}"
}
extra=("$@")
export -f run_shard
export rpbc spec shards out
status=0
if command -v parallel >/dev/null; then
  # parallel cannot export arrays: pass the extra arguments through a quoted string.
  extra_q="$(printf '%q ' "$@")"
  export extra_q
  seq 1 "$shards" | parallel -j "$jobs" 'eval "extra=($extra_q)"; run_shard {}' || status=$?
else
  extra_q="$(printf '%q ' "$@")"
  export extra_q
  seq 1 "$shards" | xargs -P "$jobs" -I{} bash -c 'eval "extra=($extra_q)"; run_shard {}' ||
    status=$?
fi
# Exit code 3 (a failed sample or check) still leaves a complete shard; anything else does not.
shard_dirs=()
for k in $(seq 1 "$shards"); do shard_dirs+=("$out/shard_$k"); done
"$rpbc" merge "$out/merged" "${shard_dirs[@]}" --force
