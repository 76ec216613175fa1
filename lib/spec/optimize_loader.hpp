#pragma once
// The /optimize block of an experiment spec → an immutable optimize::OptimizationPlan, with
// the checks the schema cannot make: variables name IC joints and phases of the schedule,
// bounds are ordered (positive for log scale) and hold the spec's own values, term names are
// distinct, the NLopt algorithm exists and is derivative-free.
#include "optimize/optimization_plan.hpp"
#include "spec/experiment_loader.hpp"

namespace rpbc::spec {

// One objective term (schema-valid) of `e`'s robot.
optimize::Term parse_term(const nlohmann::json& doc, const sim::Experiment& e,
                          const std::string& file, const std::string& pointer);

// The objective terms of /optimize/objective/terms (for `rpbc simulate` to report J).
std::vector<optimize::Term> parse_objective_terms(const LoadedSpec& spec);

optimize::OptimizationPlan build_optimization(const LoadedSpec& spec);

// What the run about to start needs beyond build_optimization's checks, once it is known
// whether it sweeps a Pareto front (plan.pareto) or optimises J: the sweep's ε levels are
// constraints the algorithm must take; J needs a term of positive weight. Throws UserError.
void validate_for_run(const optimize::OptimizationPlan& plan, const std::string& file);

}  // namespace rpbc::spec
