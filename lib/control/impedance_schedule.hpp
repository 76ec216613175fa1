#pragma once
// Target impedance scheduled per gait phase, with bumpless transitions.
//
// Each impedance-controlled joint has a target (I, b, k) per phase. At a phase switch at t_s
// the target moves from its value at t_s to the new phase's over blend_s seconds along the C¹
// smoothstep σ(τ) = 3τ² − 2τ³, τ = (t − t_s)/blend_s:  T(t) = T_from + σ(τ)(T_to − T_from).
// The compensator state z is not reset: it stays continuous, and because F_r, K_p, K_d follow
// T(t) continuously, v, r and the torque u of Eq. 4 stay continuous (bumpless). The reference
// acceleration keeps a = v̇ exactly (the property Eqs. 10–11 rest on) by including the −Ḟ_r z
// term that a time-varying F_r = I⁻¹ adds to the derivative of Eq. 8, and the gains take out
// the İ terms that a moving I adds to Eq. 12 (control::update_scheduled_gains), so the target
// of each instant holds. blend_s = 0 switches hard: the torque then jumps at the switch. A
// contact event mid-transition blends from the transition in progress, which keeps running
// underneath: T = T_old(t) + σ(τ)(T_to − T_old(t)), so T and Ṫ stay continuous (u too) and T
// stays between the targets (I > 0).
#include <cmath>
#include <vector>

#include "control/gait_phase.hpp"
#include "control/impedance.hpp"

namespace rpbc::control {

struct ImpedanceSchedule {
  PhaseModel phases;
  std::vector<std::vector<TargetImpedance>> targets;  // [phase][IC slot]
  double blend_s = 0;                                 // transition time [s]

  // True when the targets of phases p and q are identical for every joint.
  bool same_targets(int p, int q) const;
};

// The run-time state of a contact-event schedule (mutable, per run): the phase and the blend
// in progress. A gait-fraction schedule is a function of t alone and leaves it untouched.
struct ScheduleState {
  int phase = 0;
  double switch_time_s = -INFINITY;   // start of the transition into `phase`
  std::vector<TargetImpedance> from;  // targets where the transitions in force began, per IC slot
  // Transitions that a contact event interrupted, oldest first, still running: each blends
  // from the one before it (from `from` for the first), and the transition into `phase` from
  // the last, so the target and its rate stay continuous and within the targets' range.
  struct Stage {
    int phase = 0;
    double start_s = 0;
  };
  std::vector<Stage> interrupted;
};

// The state at the start of a run: phase `phase`, no transition in progress.
ScheduleState initial_schedule_state(const ImpedanceSchedule& schedule, int phase);

// Switches a contact-event schedule to `phase` at time t: the transition starts from the
// target in force at t, so an interrupted transition stays continuous too.
void switch_phase(const ImpedanceSchedule& schedule, ScheduleState& state, int phase, double t);

// The phase in force at t (for outputs and metrics); in_transition, if given, says whether the
// target is still moving into it.
int active_phase(const ImpedanceSchedule& schedule, const ScheduleState& state, double t,
                 bool* in_transition = nullptr);

// Target impedance per IC slot at time t and its time derivative (into arrays of the IC size).
void scheduled_target(const ImpedanceSchedule& schedule, const ScheduleState& state, double t,
                      TargetImpedance* target, TargetImpedance* rate);

// The next time after t where the schedule's targets stop being smooth (a gait-fraction phase
// boundary whose targets differ, or the end of a transition), or INFINITY. The integrator
// restarts there instead of stepping across the kink.
double next_schedule_breakpoint(const ImpedanceSchedule& schedule, const ScheduleState& state,
                                double t);

// The gait-fraction phase at t and the time its current occurrence began (≤ t).
void gait_fraction_phase(const PhaseModel& phases, double t, int& phase, double& start_s);

}  // namespace rpbc::control
