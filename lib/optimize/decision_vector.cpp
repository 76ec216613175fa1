#include "optimize/decision_vector.hpp"

#include <algorithm>
#include <cmath>

namespace rpbc::optimize {

double& field_of(control::TargetImpedance& t, Field f) {
  switch (f) {
    case Field::Inertia:
      return t.inertia;
    case Field::Damping:
      return t.damping;
    case Field::Stiffness:
      return t.stiffness;
    case Field::Equilibrium:
      return t.equilibrium;
    default:
      return t.force;
  }
}

double DecisionVector::to_unit(int i, double value) const {
  const Variable& v = variables[i];
  if (v.log_scale)
    return (std::log(value) - std::log(v.lower)) / (std::log(v.upper) - std::log(v.lower));
  return (value - v.lower) / (v.upper - v.lower);
}

double DecisionVector::from_unit(int i, double u) const {
  const Variable& v = variables[i];
  u = std::clamp(u, 0.0, 1.0);
  // The ends map to the bounds exactly, so an active bound reads as the bound.
  if (u == 0) return v.lower;
  if (u == 1) return v.upper;
  if (v.log_scale) return std::exp(std::log(v.lower) + u * (std::log(v.upper) - std::log(v.lower)));
  return v.lower + u * (v.upper - v.lower);
}

std::vector<double> DecisionVector::values_from_unit(const std::vector<double>& u) const {
  std::vector<double> out(u.size());
  for (int i = 0; i < size(); ++i) out[i] = from_unit(i, u[i]);
  return out;
}

std::vector<double> DecisionVector::values_of(const control::ImpedanceSchedule& schedule) const {
  std::vector<double> out;
  for (const Variable& v : variables) {
    control::TargetImpedance t = schedule.targets[v.phase][v.slot];
    out.push_back(field_of(t, v.field));
  }
  return out;
}

void DecisionVector::apply(const std::vector<double>& values,
                           control::ImpedanceSchedule& schedule) const {
  for (int i = 0; i < size(); ++i) {
    const Variable& v = variables[i];
    field_of(schedule.targets[v.phase][v.slot], v.field) = values[i];
  }
}

}  // namespace rpbc::optimize
