#pragma once
// Helpers of the closed-loop tests: the paper's specs, and the closed loop under a bare
// OdeIntegrator for tests that integrate it without the driver (sim::simulate): no contact
// roots, no restarts, no outputs.
#include <string>
#include <vector>

#include "sim/closed_loop.hpp"
#include "sim/ode_integrator.hpp"
#include "spec/experiment_loader.hpp"
#include "test_support.hpp"

namespace rpbc::test {

// experiments/paper_<which>_impedance.json without its time series, with `sets` applied.
inline spec::LoadedSpec paper(const std::string& which, std::vector<std::string> sets = {}) {
  sets.push_back("/output/timeseries=false");
  return spec::load_experiment(source_path("experiments/paper_" + which + "_impedance.json"), sets);
}

struct BareClosedLoop {
  explicit BareClosedLoop(const sim::Experiment& e)
      : ws(e), ctx{&e, &ws}, integrator(system_of(e, ctx), e.ode) {}
  // Starts at t = 0 from x0 (the paper's initial state when empty).
  void start(std::vector<double> x0 = {}) {
    if (x0.empty()) {
      x0.resize(ctx.experiment->n_states());
      sim::initial_state(*ctx.experiment, x0.data());
    }
    integrator.reset(0.0, x0.data());
  }

  sim::ClosedLoopWorkspace ws;
  sim::ClosedLoopContext ctx;
  sim::OdeIntegrator integrator;

 private:
  static sim::OdeSystem system_of(const sim::Experiment& e, sim::ClosedLoopContext& ctx) {
    sim::OdeSystem system;
    system.n_states = e.n_states();
    system.context = &ctx;
    system.rhs = sim::closed_loop_rhs;
    return system;
  }
};

}  // namespace rpbc::test
