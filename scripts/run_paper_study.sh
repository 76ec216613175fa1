#!/usr/bin/env bash
# The paper's study end to end (Mohammadi & Richter, Section IV): builds rpbc, simulates the
# low- and high-impedance cases, writes their reports into results/<case>/ and renders the
# paper's figures as PNG next to them.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bash "$root/scripts/build.sh"
build="${RPBC_BUILD_DIR:-$root/build}"
out="${RPBC_RESULTS_DIR:-$root/results}"
for case in paper_low_impedance paper_high_impedance; do
  "$build/rpbc" simulate "$root/experiments/$case.json" --out "$out/$case" --force \
    --junit "$out/$case/junit.xml"
  /usr/bin/python3 "$root/scripts/plot_paper_figures.py" "$out/$case"
done
/usr/bin/python3 "$root/scripts/compare_with_paper.py" "$out/paper_low_impedance" "$out/paper_high_impedance" \
  | tee "$out/comparison.md"
