#include "control/impedance_schedule.hpp"

#include <algorithm>

namespace rpbc::control {

namespace {

bool same(const TargetImpedance& a, const TargetImpedance& b) {
  return a.inertia == b.inertia && a.damping == b.damping && a.stiffness == b.stiffness &&
         a.equilibrium == b.equilibrium && a.force == b.force;
}

// The transition from `from` (moving at `from_rate`) to `to` begun tau seconds ago:
// T = F + σ(to − F), Ṫ = σ'(to − F) + (1 − σ)Ḟ. With F between the targets T is a convex
// combination of them, so it never overshoots (I stays positive). T = from + σ(to − from) keeps
// T bitwise equal to `to` once σ = 1 only if from == to, so past the blend `to` is used as is.
void blend(const TargetImpedance& from, const TargetImpedance& from_rate, const TargetImpedance& to,
           double tau, double blend_s, TargetImpedance& target, TargetImpedance& rate) {
  const double x = tau / blend_s;
  const double sigma = x * x * (3 - 2 * x);
  const double sigma_rate = 6 * x * (1 - x) / blend_s;
  const double keep = 1 - sigma;
  auto one = [&](double f, double f_rate, double t_to, double& out, double& out_rate) {
    out = f + sigma * (t_to - f);
    out_rate = sigma_rate * (t_to - f) + keep * f_rate;
  };
  TargetImpedance T, R;
  one(from.inertia, from_rate.inertia, to.inertia, T.inertia, R.inertia);
  one(from.damping, from_rate.damping, to.damping, T.damping, R.damping);
  one(from.stiffness, from_rate.stiffness, to.stiffness, T.stiffness, R.stiffness);
  one(from.equilibrium, from_rate.equilibrium, to.equilibrium, T.equilibrium, R.equilibrium);
  one(from.force, from_rate.force, to.force, T.force, R.force);
  target = T, rate = R;
}

// Strictly later than t, beyond rounding: a breakpoint just reached is not the next one.
bool after(double candidate, double t) {
  return candidate > t + 1e-12 * std::max(1.0, t);
}

}  // namespace

bool ImpedanceSchedule::same_targets(int p, int q) const {
  for (std::size_t c = 0; c < targets[p].size(); ++c)
    if (!same(targets[p][c], targets[q][c])) return false;
  return true;
}

ScheduleState initial_schedule_state(const ImpedanceSchedule& schedule, int phase) {
  ScheduleState s;
  s.phase = phase;
  s.switch_time_s = -INFINITY;
  s.from = schedule.targets[phase];
  return s;
}

void gait_fraction_phase(const PhaseModel& phases, double t, int& phase, double& start_s) {
  const double T = phases.period_s;
  // A point computed as (c + b)·T may land a rounding error short of boundary b; it belongs to
  // the phase starting there, as next_schedule_breakpoint means it (1e-12 of a stride).
  double cycles = std::floor(t / T);
  double fraction = t / T - cycles + 1e-12;
  if (fraction >= 1) fraction -= 1, cycles += 1;
  const auto& b = phases.boundaries;
  const int P = static_cast<int>(b.size());
  // The last boundary not after the fraction; before the first one the stride's last phase
  // is still running.
  const auto it = std::upper_bound(b.begin(), b.end(), fraction);
  if (it == b.begin()) {
    phase = P - 1;
    start_s = (cycles - 1 + b[P - 1]) * T;
  } else {
    phase = static_cast<int>(it - b.begin()) - 1;
    start_s = (cycles + b[phase]) * T;
  }
}

int active_phase(const ImpedanceSchedule& schedule, const ScheduleState& state, double t,
                 bool* in_transition) {
  int phase = state.phase;
  double start = state.switch_time_s;
  bool moving = !state.interrupted.empty();
  for (std::size_t c = 0; c < state.from.size(); ++c)
    moving = moving || !same(state.from[c], schedule.targets[phase][c]);
  if (schedule.phases.source == PhaseSource::GaitFraction) {
    gait_fraction_phase(schedule.phases, t, phase, start);
    const int P = schedule.phases.size();
    moving = start > 0 && !schedule.same_targets(phase, (phase + P - 1) % P);
  }
  if (in_transition) *in_transition = moving && t - start < schedule.blend_s;
  return phase;
}

void switch_phase(const ImpedanceSchedule& schedule, ScheduleState& state, int phase, double t) {
  if (phase == state.phase) return;
  bool moving = false;
  active_phase(schedule, state, t, &moving);
  if (moving && schedule.blend_s > 0) {
    // The transition in progress keeps running under the new one; those already finished by
    // t leave their target as the start of the rest.
    state.interrupted.push_back({state.phase, state.switch_time_s});
    std::size_t done = 0;
    for (std::size_t k = 0; k < state.interrupted.size(); ++k)
      if (t - state.interrupted[k].start_s >= schedule.blend_s) done = k + 1;
    if (done > 0) {
      state.from = schedule.targets[static_cast<std::size_t>(state.interrupted[done - 1].phase)];
      state.interrupted.erase(state.interrupted.begin(),
                              state.interrupted.begin() + static_cast<std::ptrdiff_t>(done));
    }
  } else {
    std::vector<TargetImpedance> now(state.from.size()), rate(state.from.size());
    scheduled_target(schedule, state, t, now.data(), rate.data());
    state.from = now;
    state.interrupted.clear();
  }
  state.phase = phase;
  state.switch_time_s = t;
}

void scheduled_target(const ImpedanceSchedule& schedule, const ScheduleState& state, double t,
                      TargetImpedance* target, TargetImpedance* rate) {
  const int m = static_cast<int>(schedule.targets.front().size());
  int phase = 0;
  double start = 0;
  const TargetImpedance* from = nullptr;
  if (schedule.phases.source == PhaseSource::ContactEvents) {
    phase = state.phase;
    start = state.switch_time_s;
    from = state.from.data();
  } else {
    gait_fraction_phase(schedule.phases, t, phase, start);
    // A run that starts inside a phase has no transition into it.
    if (start > 0) {
      const int previous = (phase + schedule.phases.size() - 1) % schedule.phases.size();
      from = schedule.targets[previous].data();
    }
  }
  const auto& to = schedule.targets[phase];
  const double tau = t - start;
  const bool blending = from && schedule.blend_s > 0 && tau < schedule.blend_s;
  constexpr TargetImpedance kStill{0, 0, 0, 0, 0};
  for (int c = 0; c < m; ++c) {
    if (!blending) {
      target[c] = to[c], rate[c] = kStill;
      continue;
    }
    // The interrupted transitions, oldest first (contact events only), then the one into
    // `phase`: each blends from the one before it, the first from `from`.
    TargetImpedance T = from[c], R = kStill;
    auto stage = [&](int p, double start_s) {
      const TargetImpedance& stage_to = schedule.targets[static_cast<std::size_t>(p)][c];
      const double stage_tau = t - start_s;
      if (stage_tau >= schedule.blend_s) {
        T = stage_to, R = kStill;
      } else {
        blend(T, R, stage_to, std::max(0.0, stage_tau), schedule.blend_s, T, R);
      }
    };
    for (const auto& s : state.interrupted) stage(s.phase, s.start_s);
    stage(phase, start);
    target[c] = T, rate[c] = R;
  }
}

double next_schedule_breakpoint(const ImpedanceSchedule& schedule, const ScheduleState& state,
                                double t) {
  const double blend = schedule.blend_s;
  if (schedule.phases.source == PhaseSource::ContactEvents) {
    bool moving = !state.interrupted.empty();
    for (std::size_t c = 0; c < state.from.size(); ++c)
      moving = moving || !same(state.from[c], schedule.targets[state.phase][c]);
    if (!(blend > 0 && moving)) return INFINITY;
    // Each running transition's end is a kink (σ is C¹ only), the interrupted ones' too.
    double next = after(state.switch_time_s + blend, t) ? state.switch_time_s + blend : INFINITY;
    for (const auto& s : state.interrupted)
      if (after(s.start_s + blend, t)) next = std::min(next, s.start_s + blend);
    return next;
  }
  const PhaseModel& ph = schedule.phases;
  const int P = ph.size();
  int phase = 0;
  double start = 0;
  gait_fraction_phase(ph, t, phase, start);
  double best = INFINITY;
  auto consider = [&](double candidate) {
    if (after(candidate, t)) best = std::min(best, candidate);
  };
  // The transition in progress, then the next boundaries (one stride ahead covers them all).
  const double stride_start = start - ph.boundaries[phase] * ph.period_s;
  for (int k = 0; k <= P; ++k) {
    const int p = (phase + k) % P;
    const int wraps = (phase + k) / P;
    const double boundary = stride_start + (wraps + ph.boundaries[p]) * ph.period_s;
    if (schedule.same_targets(p, (p + P - 1) % P)) continue;
    if (boundary > 0 || k > 0) consider(boundary);
    if (blend > 0 && boundary > 0) consider(boundary + blend);
  }
  return best;
}

}  // namespace rpbc::control
