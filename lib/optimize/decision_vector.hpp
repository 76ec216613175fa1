#pragma once
// The decision vector of rpbc optimize: chosen (phase, joint, field) entries of an impedance
// schedule, each with bounds and a linear or log scale. NLopt works on the unit box: u = 0 at
// the lower bound, 1 at the upper, in log(value) for log-scaled variables, so every variable
// has the same reach whatever its unit.
#include <string>
#include <vector>

#include "control/impedance_schedule.hpp"

namespace rpbc::optimize {

// The target's I, b, k, and its rest point q₀ and bias force f (the finite-state law's θ₀).
enum class Field { Inertia = 0, Damping = 1, Stiffness = 2, Equilibrium = 3, Force = 4 };

struct Variable {
  int phase = 0, slot = 0;  // schedule phase and IC slot
  Field field = Field::Stiffness;
  double lower = 0, upper = 1;
  bool log_scale = false;
  std::string name;  // "<joint>/<phase>/<I|b|k|q0|f>"
};

struct DecisionVector {
  std::vector<Variable> variables;

  int size() const { return static_cast<int>(variables.size()); }
  double to_unit(int i, double value) const;
  double from_unit(int i, double u) const;
  std::vector<double> values_from_unit(const std::vector<double>& u) const;
  // The values the schedule holds now, per variable.
  std::vector<double> values_of(const control::ImpedanceSchedule& schedule) const;
  // Writes the values into the schedule.
  void apply(const std::vector<double>& values, control::ImpedanceSchedule& schedule) const;
};

double& field_of(control::TargetImpedance& t, Field f);

// The spec's name of a field ("I", "b", "k", "q0", "f").
inline const char* field_name(Field f) {
  static constexpr const char* names[] = {"I", "b", "k", "q0", "f"};
  return names[static_cast<int>(f)];
}

}  // namespace rpbc::optimize
