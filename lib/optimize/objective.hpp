#pragma once
// The objective of rpbc optimize: J = Σ_t ±w_t·value_t/scale_t over terms computed from one
// closed-loop run (peak contact force, tracking error, actuator energy and power, …), and its
// aggregation over an ensemble of plants (mean, worst case, CVaR).
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/experiment.hpp"
#include "sim/run_result.hpp"

namespace rpbc::optimize {

enum class TermKind {
  PeakContactForce,   // max over contact points of the peak normal force [N]
  TrackingError,      // Σ over joints of the peak square error, RMS or max |q̃|
  EnergyConsumed,     // Σ over joints of ∫ max(0, u_j q̇_j) dt [J]
  PeakPower,          // max Σ u q̇ [W]
  EnergyRegenerated,  // Σ over joints of ∫ max(0, −u_j q̇_j) dt [J], a credit: it lowers J
  PeakTorque,         // max over joints of max |u| [N·m or N]
  Metric,             // any number of summary.json, by JSON pointer
};

enum class ErrorMeasure { PeakSquare, Rms, MaxAbs };

struct Term {
  TermKind kind = TermKind::PeakContactForce;
  std::string name;  // history.csv column: term/<name>
  ErrorMeasure measure = ErrorMeasure::PeakSquare;
  std::vector<int> joints;  // TrackingError (default IC joints); PeakTorque, energies (all)
  std::string pointer;      // Metric
  double weight = 1;
  double scale = NAN;  // NAN until resolved from the initial point

  bool credit() const { return kind == TermKind::EnergyRegenerated; }
};

struct Constraint {
  Term term;
  double max = 0;  // term value ≤ max
};

enum class Aggregate { Mean, Worst, Cvar };

// The raw value of a term (SI units) from a finished run; `summary` is needed by Metric terms
// only (the run's summary.json). NAN when the run has no such value.
double term_value(const Term& term, const sim::Experiment& experiment, const sim::RunResult& run,
                  const nlohmann::json* summary);

bool needs_summary(const std::vector<Term>& terms);

// J_i = Σ ±w·raw/scale (scales resolved).
double member_objective(const std::vector<Term>& terms, const double* raw);

// Normalised constraint value (raw − max)/|max| (raw − max when max = 0): feasible when ≤ 0.
double constraint_value(const Constraint& c, double raw);

// The aggregate of per-member values: mean, max, or CVaR_α (mean of the ⌈(1 − α)N⌉ largest).
double aggregate(Aggregate how, double cvar_level, std::vector<double> values);

}  // namespace rpbc::optimize
