#!/usr/bin/env bash
# The paper's open questions (Section V) on the deadzone law, on its low-impedance case:
#  - the ε study: the ultimate bound of the tracking error and of r against the deadzone width
#    ε, next to the chattering (total variation of u) and the solver's cost;
#  - attained against target impedance across ε and the robust bound ρ.
# One rpbc sweep over ε × ρ (ρ = 10 % of ‖Θ₀‖ is the paper's), plus the switching law (ε → 0)
# for reference. Writes results/deadzone_study/ with figures and deadzone_study.md.
# Needs a Release build (scripts/build.sh). The switching law chatters: its runs take 10–16
# million steps (96 s for the three on 2 cores); RPBC_SWITCHING_DURATION_S
# shortens them (for a quick look).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${RPBC_BUILD_DIR:-$root/build}"
results="${RPBC_RESULTS_DIR:-$root/results}"
out="$results/deadzone_study"
rpbc="$build/rpbc"
spec="$root/experiments/paper_low_impedance.json"
mkdir -p "$out"
ok() { "$@" || [ $? -eq 3 ]; }
# Chattering is measured on u sampled at 5 kHz.
common=(--set /output/rate_hz=5000 --set /output/timeseries=false --quiet --force)
ok "$rpbc" sweep "$spec" "${common[@]}" \
  --vary /controller/robust/rho_relative=0,0.05,0.1,0.2 \
  --vary /controller/robust/epsilon=1,3,10,30,100,300,1000,3000,10000 \
  --out "$out/grid"
switching=(--set '/controller/robust/law="switching"')
[ -n "${RPBC_SWITCHING_DURATION_S:-}" ] && switching+=(--set "/duration_s=$RPBC_SWITCHING_DURATION_S")
ok "$rpbc" sweep "$spec" "${common[@]}" "${switching[@]}" \
  --vary /controller/robust/rho_relative=0.05,0.1,0.2 --out "$out/switching"
/usr/bin/python3 "$root/scripts/plot_deadzone_study.py" "$out" | tee "$out/deadzone_study.md"
