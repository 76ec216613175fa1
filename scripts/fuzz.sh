#!/usr/bin/env bash
# Fuzzes the spec, model and gait-CSV loaders with libFuzzer (clang, ASan + UBSan).
#
#   scripts/fuzz.sh TARGET SECONDS     TARGET: spec, model, gait_csv, or all (SECONDS each)
#   scripts/fuzz.sh TARGET replay      builds the target and the rpbc CLI, then runs each seed
#                                      and past finding once; exit 1 on any finding
#                                      (scripts/test.sh: the one pass that builds with clang)
#
# Builds build-fuzz/ (clang, -DRPBC_FUZZ=ON), seeds build-fuzz/corpus/TARGET from
# experiments/ and tests/fuzz/regressions/TARGET, and runs with a 120 s per-input timeout and
# a 2 GiB memory limit. (An input takes milliseconds to a quarter second in this instrumented
# build; a 10 s limit reported a busy machine as hangs.) Crashes, hangs and sanitizer reports are saved in
# build-fuzz/artifacts/TARGET/; copy each into tests/fuzz/regressions/TARGET/ once fixed (the
# normal test suite replays that folder). Ends with the run's executions and findings.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
target="${1:?usage: fuzz.sh spec|model|gait_csv|all SECONDS|replay}"
seconds="${2:?usage: fuzz.sh TARGET SECONDS|replay}"
[[ "$seconds" == replay || "$seconds" =~ ^[1-9][0-9]*$ ]] ||
  { echo "fuzz.sh: SECONDS must be a positive integer, or replay" >&2; exit 2; }
build="${RPBC_FUZZ_BUILD_DIR:-$root/build-fuzz}"
if [ "$target" = all ]; then
  for t in spec model gait_csv; do "$0" "$t" "$seconds"; done
  exit 0
fi
case "$target" in
  spec) seeds=("$root"/experiments/*.json) ;;
  model) seeds=("$root"/experiments/models/*.json) ;;
  gait_csv) seeds=("$root"/experiments/data/*.csv) ;;
  *) echo "fuzz.sh: unknown target $target" >&2; exit 2 ;;
esac
regressions="$root/tests/fuzz/regressions/$target"
[ -d "$regressions" ] || { echo "fuzz.sh: $regressions is missing" >&2; exit 2; }
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DRPBC_FUZZ=ON -DRPBC_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" --target "fuzz_$target" -j"$(nproc)" >/dev/null
if [ "$seconds" = replay ]; then
  # rpbc's library, CLI and fuzz targets compile and link with clang, and every seed and past
  # finding runs clean under the sanitizers: files given as arguments are executed once each,
  # not fuzzed, with fuzzing's per-input time and memory limits.
  cmake --build "$build" --target rpbc -j"$(nproc)" >/dev/null
  inputs=("${seeds[@]}")
  while IFS= read -r -d '' f; do inputs+=("$f"); done < <(
    find "$regressions" -type f ! -name .keep -print0 | sort -z)
  if ! "$build/fuzz_$target" -timeout=120 -rss_limit_mb=2048 "${inputs[@]}" \
    >"$build/replay_$target.log" 2>&1; then
    tail -n 40 "$build/replay_$target.log" >&2
    echo "fuzz_$target: a replayed input failed (log $build/replay_$target.log)" >&2
    exit 1
  fi
  echo "fuzz_$target: replayed ${#inputs[@]} input(s), all clean"
  exit 0
fi
corpus="$build/corpus/$target" artifacts="$build/artifacts/$target"
mkdir -p "$corpus" "$artifacts"
cp -n "${seeds[@]}" "$corpus/" 2>/dev/null || true
find "$regressions" -type f ! -name .keep -exec cp -n {} "$corpus/" \;
log="$build/fuzz_$target.log"
set +e
start=$(date +%s)
"$build/fuzz_$target" "$corpus" -max_total_time="$seconds" -timeout=120 -rss_limit_mb=2048 \
  -max_len=65536 -artifact_prefix="$artifacts/" -print_final_stats=1 >"$log" 2>&1
status=$?
elapsed=$(($(date +%s) - start))
set -e
execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
findings=$(find "$artifacts" -type f | wc -l)
# libFuzzer stops at the first finding: the time is what actually ran.
echo "fuzz_$target: ${elapsed} s of ${seconds} s, ${execs} executions, corpus $(ls "$corpus" | wc -l) inputs," \
  "${findings} finding(s) in $artifacts (exit $status; log $log)"
