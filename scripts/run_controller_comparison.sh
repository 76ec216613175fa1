#!/usr/bin/env bash
# The controller comparison (issue 6): every controller type on the paper's task (the
# low-impedance case) under the same Monte Carlo ensemble (experiments/campaign_low_impedance.json:
# the paper's 10 % perturbation, seed 2024), continuous (the paper's setting) and with the
# digital-controller realities (sampled law with zero-order hold, sensor noise, torque limits) at
# an embedded rate (1 kHz) and at 20 kHz, and the torque limits alone; plus the lowest sample rate at which each survives the
# spec's plant. The finite-state impedance controller runs with its phases tuned by rpbc optimize
# (experiments/optimize_finite_state.json). Writes results/controller_comparison/ and the table
# results/controller_comparison/comparison.md. Needs a Release build (scripts/build.sh).
# RPBC_COMPARISON_SAMPLES overrides the ensemble size (default 32), RPBC_COMPARISON_EVALS the
# finite-state tuning's budget and RPBC_COMPARISON_RATES the rate table's rates (for a quick look).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${RPBC_BUILD_DIR:-$root/build}"
results="${RPBC_RESULTS_DIR:-$root/results}"
out="$results/controller_comparison"
rpbc="$build/rpbc"
samples="${RPBC_COMPARISON_SAMPLES:-32}"
tuning_budget=()
[ -n "${RPBC_COMPARISON_EVALS:-}" ] && tuning_budget=(--max-evaluations "$RPBC_COMPARISON_EVALS")
mkdir -p "$out"
# Exit 3 (a failed sample or check) is a result to tabulate, not a broken study.
ok() { "$@" || [ $? -eq 3 ]; }

# The finite-state controller's phases, tuned for the balanced objective.
ok "$rpbc" optimize "$root/experiments/optimize_finite_state.json" "${tuning_budget[@]}" --quiet --force \
  --out "$results/optimize_finite_state"
fsi_schedule="$(/usr/bin/python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1]))["controller"]["schedule"]))' \
  "$results/optimize_finite_state/best.json")"
# (The type comes from each sweep's --vary, which may not be --set as well.)
fsi=(--set "/controller/schedule=$fsi_schedule")

# The digital realities: a sampled law on noisy sensors (a 17-bit encoder's resolution, a
# tachometer, a load cell) and actuator limits of a powered knee/ankle. The robust law's
# deadzone is widened to 3000: with the paper's ε = 100 its inner gain (ρ/ε)·YYᵀ makes the
# sampled loop diverge at any rate up to 50 kHz (see the rate table).
limits() {
  echo "--set"
  echo '/controller/torque_limits={"hip": 2000, "thigh": 400, "knee": 150, "ankle": 200}'
}
realities() {
  limits
  echo "--set"
  echo "/controller/digital={\"enabled\": true, \"sample_rate_hz\": $1, \"noise\": {\"seed\": 5, \"position_std\": 5e-5, \"velocity_std\": 0.005, \"force_std\": 2}}"
  echo "--set"
  echo "/controller/robust/epsilon=3000"
}
types=robust_passivity,passivity,computed_torque,pd_gravity
campaign="$root/experiments/campaign_low_impedance.json"
for scenario in continuous limits digital_1kHz digital_20kHz; do
  extra=()
  case "$scenario" in
    limits) mapfile -t extra < <(limits) ;;
    digital_1kHz) mapfile -t extra < <(realities 1000) ;;
    digital_20kHz) mapfile -t extra < <(realities 20000) ;;
  esac
  ok "$rpbc" sweep "$campaign" --samples "$samples" --quiet --force "${extra[@]}" \
    --vary "/controller/type=$types" --out "$out/$scenario"
  ok "$rpbc" sweep "$campaign" --samples "$samples" --quiet --force "${extra[@]}" "${fsi[@]}" \
    --vary "/controller/type=finite_state_impedance" --out "$out/${scenario}_fsi"
done

# The lowest rate at which each law, with the paper's gains, survives the spec's plant.
rates="${RPBC_COMPARISON_RATES:-1000,2000,5000,10000,20000,50000}"
ok "$rpbc" sweep "$root/experiments/paper_low_impedance.json" --quiet --force \
  --set /controller/digital/enabled=true --vary "/controller/type=$types" \
  --vary "/controller/digital/sample_rate_hz=$rates" --out "$out/rates"
ok "$rpbc" sweep "$root/experiments/paper_low_impedance.json" --quiet --force \
  --set /controller/digital/enabled=true "${fsi[@]}" \
  --vary "/controller/type=finite_state_impedance" \
  --vary "/controller/digital/sample_rate_hz=$rates" --out "$out/rates_fsi"

/usr/bin/python3 "$root/scripts/comparison_table.py" "$out" | tee "$out/comparison.md"
/usr/bin/python3 "$root/scripts/comparison_table.py" "$out" --compact >"$out/comparison_compact.md"
