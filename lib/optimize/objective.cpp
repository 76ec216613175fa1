#include "optimize/objective.hpp"

#include <algorithm>
#include <functional>
#include <numeric>

namespace rpbc::optimize {

double term_value(const Term& t, const sim::Experiment& e, const sim::RunResult& r,
                  const nlohmann::json* summary) {
  switch (t.kind) {
    case TermKind::PeakContactForce: {
      double peak = 0;
      for (const auto& c : r.contacts) peak = std::max(peak, c.peak_normal_force_N);
      return peak;
    }
    case TermKind::TrackingError: {
      double sum = 0;
      for (int j : t.joints) {
        const auto& jm = r.joints[j];
        sum += t.measure == ErrorMeasure::PeakSquare ? jm.peak_square_error
               : t.measure == ErrorMeasure::Rms      ? jm.rms_error
                                                     : jm.max_abs_error;
      }
      return sum;
    }
    case TermKind::EnergyConsumed: {
      double sum = 0;
      for (int j : t.joints) sum += r.joints[j].energy_consumed_J;
      return sum;
    }
    case TermKind::PeakPower:
      return r.peak_power_W;
    case TermKind::EnergyRegenerated: {
      double sum = 0;
      for (int j : t.joints) sum += r.joints[j].energy_regenerated_J;
      return sum;
    }
    case TermKind::PeakTorque: {
      double peak = 0;
      for (int j : t.joints) peak = std::max(peak, r.joints[j].max_abs_torque);
      return peak;
    }
    case TermKind::Metric: {
      if (!summary) return NAN;
      const nlohmann::json::json_pointer ptr(t.pointer);
      if (!summary->contains(ptr)) return NAN;
      const auto& v = (*summary)[ptr];
      return v.is_number() ? v.get<double>() : NAN;
    }
  }
  (void)e;
  return NAN;
}

bool needs_summary(const std::vector<Term>& terms) {
  return std::any_of(terms.begin(), terms.end(),
                     [](const Term& t) { return t.kind == TermKind::Metric; });
}

double member_objective(const std::vector<Term>& terms, const double* raw) {
  double J = 0;
  for (std::size_t k = 0; k < terms.size(); ++k) {
    const double normalised = terms[k].weight * raw[k] / terms[k].scale;
    J += terms[k].credit() ? -normalised : normalised;
  }
  return J;
}

double constraint_value(const Constraint& c, double raw) {
  return c.max != 0 ? (raw - c.max) / std::abs(c.max) : raw - c.max;
}

double aggregate(Aggregate how, double cvar_level, std::vector<double> values) {
  if (values.empty()) return NAN;
  switch (how) {
    case Aggregate::Mean:
      return std::accumulate(values.begin(), values.end(), 0.0) / values.size();
    case Aggregate::Worst:
      return *std::max_element(values.begin(), values.end());
    case Aggregate::Cvar: {
      const auto n = values.size();
      auto tail = static_cast<std::size_t>(std::ceil((1 - cvar_level) * n - 1e-9));
      tail = std::clamp<std::size_t>(tail, 1, n);
      std::sort(values.begin(), values.end(), std::greater<>());
      return std::accumulate(values.begin(), values.begin() + tail, 0.0) / tail;
    }
  }
  return NAN;
}

}  // namespace rpbc::optimize
