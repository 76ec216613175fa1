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
  comparison_table.py; do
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
exit "$failed"
