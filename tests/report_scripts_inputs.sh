#!/usr/bin/env bash
# The report scripts on inputs they cannot use (no directory, an empty one, another command's
# output, no arguments): one line naming the problem and exit 2, never a Python traceback.
# Usage: tests/report_scripts_inputs.sh SCRATCH_DIR
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp="$1"
rm -rf "$tmp" && mkdir -p "$tmp/empty" "$tmp/foreign"
echo '{"rpbc_optimize_summary": "1"}' >"$tmp/foreign/summary.json"
mkdir -p "$tmp/not_an_object"
echo '[]' >"$tmp/not_an_object/summary.json"
failed=0
expect_refusal() {  # SCRIPT ARGS...
  local out rc
  out="$(/usr/bin/python3 "$root/scripts/$1" "${@:2}" 2>&1)"
  rc=$?
  if [ "$rc" -ne 2 ] || grep -q Traceback <<<"$out"; then
    echo "scripts/$1 ${*:2}: exit $rc, expected 2 without a traceback:" >&2
    echo "$out" | tail -5 >&2
    failed=1
  fi
}
for script in plot_paper_figures.py plot_campaign.py plot_optimize.py optimize_tables.py \
  comparison_table.py solver_trace_summary.py; do
  expect_refusal "$script"
  expect_refusal "$script" "$tmp/missing"
  expect_refusal "$script" "$tmp/empty"
done
expect_refusal compare_with_paper.py
expect_refusal compare_with_paper.py "$tmp/missing" "$tmp/missing"
expect_refusal compare_with_paper.py "$tmp/foreign" "$tmp/foreign"
expect_refusal compare_with_paper.py "$tmp/not_an_object" "$tmp/not_an_object"
expect_refusal plot_paper_figures.py "$tmp/foreign"
expect_refusal plot_campaign.py "$tmp/foreign"
mkdir -p "$tmp/foreign_trace" "$tmp/empty_trace" "$tmp/garbled_trace"
echo 'a,b' >"$tmp/foreign_trace/solver_trace.csv"
: >"$tmp/empty_trace/solver_trace.csv"
mkdir -p "$tmp/huge_trace" "$tmp/unordered_trace"
head='t_s,step_s,order,limiting_state,limiting_weighted_error,error_test_failures,nonlinear_convergence_failures,root,stop'
printf '%s\nx,1,1,q,1,0,0,0,0\n' "$head" >"$tmp/garbled_trace/solver_trace.csv"
printf '%s\n1.7e308,1,1,q,1,0,0,0,0\n' "$head" >"$tmp/huge_trace/solver_trace.csv"
printf '%s\n0.2,0.1,1,q,1,0,0,0,0\n0.1,0.1,1,q,1,0,0,0,0\n' "$head" >"$tmp/unordered_trace/solver_trace.csv"
for d in foreign_trace empty_trace garbled_trace huge_trace unordered_trace; do
  expect_refusal solver_trace_summary.py "$tmp/$d"
done
mkdir -p "$tmp/ok_trace"
printf '%s\n0.1,0.1,1,q,1,0,0,0,0\n0.2,0.1,1,q,1,0,0,0,1\n' "$head" >"$tmp/ok_trace/solver_trace.csv"
if ! /usr/bin/python3 "$root/scripts/solver_trace_summary.py" "$tmp/ok_trace" --json >/dev/null; then
  echo "scripts/solver_trace_summary.py: refused a well-formed trace" >&2
  failed=1
fi
for w in '' -1 inf nan 1e-320; do
  expect_refusal solver_trace_summary.py "$tmp/ok_trace" --window $w
done
expect_refusal solver_trace_summary.py "$tmp/empty_trace" --after-root -1
expect_refusal solver_trace_summary.py "$tmp/empty_trace" --after-root inf
exit "$failed"
