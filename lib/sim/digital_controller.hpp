#pragma once
// The control law as an embedded processor runs it (issue 6): evaluated at a sample rate with
// zero-order hold between samples, on measurements with seeded noise, optionally with the
// velocity estimated from the sampled positions; the compensator of Eq. 3 discretised exactly
// for the held input. The continuous law (the paper's) remains the default.
#include <cstdint>

#include "campaign/random.hpp"
#include "model/types.hpp"

namespace rpbc::sim {

struct Experiment;
struct ClosedLoopWorkspace;

enum class VelocitySource { Measured, BackwardDifference };

struct DigitalControllerConfig {
  bool enabled = false;
  double sample_rate_hz = 1000;
  VelocitySource velocity = VelocitySource::Measured;
  // First-order low-pass on the backward-difference estimate [Hz]; 0: none.
  double velocity_filter_hz = 0;
  // Standard deviations of white Gaussian measurement noise, per sample: q [rad or m],
  // q̇ [rad/s or m/s] (measured velocity only), T_e [N·m or N] (the sensed interaction torque).
  double position_noise_std = 0, velocity_noise_std = 0, force_noise_std = 0;
  std::uint64_t noise_seed = 1;  // a campaign mixes in the sample index

  double period_s() const { return 1.0 / sample_rate_hz; }
};

// Per-run state of the sampled controller.
struct DigitalControllerState {
  explicit DigitalControllerState(std::uint64_t seed) : noise(seed) {}
  campaign::RandomStream noise;
  long samples = 0;                // control steps taken
  VectorN held_u, held_u_command;  // u_k (after saturation) and before it
  VectorN compensator_input;       // w_k = ż_k − A z_k, held with u_k
  // The robust term as the sampled law computed it (for the outputs and metrics).
  ParamVector held_delta_theta;
  double held_Ytr_norm = 0;
  bool held_in_deadzone = false;
  VectorN q_measured, qd_estimate;  // the last sample's measurements
  VectorN q_meas, qd_meas, T_meas;  // scratch
  double law_time_ns = 0;           // wall time inside the control law, summed over samples
};

// One control step at t_k on the true state x = (q, q̇, z): advances the compensator to
// z_k = e^{AT} z_{k−1} + (e^{AT} − 1)/A · w_{k−1} (exact for the held input; written into x),
// measures, evaluates the law and holds u_k until the next sample.
void digital_control_step(const Experiment& experiment, ClosedLoopWorkspace& ws, double t,
                          double* x);

}  // namespace rpbc::sim
