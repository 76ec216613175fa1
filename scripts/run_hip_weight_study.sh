#!/usr/bin/env bash
# The paper's hip extension (Section V): the test robot's vertical hip joint under impedance
# control with a body-weight emulation target (experiments/hip_weight_emulation.json: an
# emulated 60 kg body carried by the leg while the foot is on the belt), against the paper's
# position-controlled hip (experiments/paper_low_impedance.json). Writes
# results/hip_weight_study/ with hip_weight.png and hip_weight.md. Needs a Release build.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${RPBC_BUILD_DIR:-$root/build}"
results="${RPBC_RESULTS_DIR:-$root/results}"
out="$results/hip_weight_study"
mkdir -p "$out"
for case in paper_low_impedance hip_weight_emulation; do
  "$build/rpbc" simulate "$root/experiments/$case.json" --quiet --force \
    --set /output/timeseries=true --out "$out/$case" || [ $? -eq 3 ]
done
/usr/bin/python3 "$root/scripts/plot_hip_weight.py" "$out" | tee "$out/hip_weight.md"
