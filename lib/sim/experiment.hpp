#pragma once
// An experiment, fully resolved and immutable: the robot, the plant's true parameters, the
// controller with its nominal estimate, the reference, the environment and the integrator.
// Built from a spec file by spec/experiment_loader.hpp; shared read-only by every thread.
#include <string>
#include <vector>

#include "contact/belt.hpp"
#include "control/controller.hpp"
#include "model/chain.hpp"
#include "model/parameters.hpp"
#include "reference/trajectory.hpp"
#include "sim/digital_controller.hpp"
#include "sim/ode_integrator.hpp"

namespace rpbc::sim {

struct Plant {
  ParamVector theta;  // base parameters Θ of the simulated robot
  ParamVector pi;     // a standard parameter vector with the same dynamics (Y·π = Y_b·Θ)
};

// Guards that end a run with a failed status instead of integrating nonsense.
struct StateBounds {
  double max_abs_position = 100.0;      // rad or m
  double max_abs_velocity = 1.0e4;      // rad/s or m/s
  double max_kinetic_energy_J = 1.0e6;  // ½ q̇ᵀ M q̇ of the plant at an output sample
};

struct Experiment {
  std::string name;
  model::Model model;
  model::Parameterization params;
  Plant plant;
  control::Controller controller;
  reference::Reference reference;
  contact::Environment environment;
  DigitalControllerConfig digital;  // disabled: the continuous law of the paper
  OdeOptions ode;
  StateBounds bounds;
  double duration_s = 5.0;
  double output_rate_hz = 1000.0;
  double impedance_fit_start_s = 1.0;  // the attained-impedance fit skips the start transient

  int dof() const { return model.dof(); }
  int n_impedance() const { return static_cast<int>(controller.config.impedance_joints.size()); }
  int n_states() const { return 2 * dof() + n_impedance(); }  // x = (q, q̇, z)
};

}  // namespace rpbc::sim
