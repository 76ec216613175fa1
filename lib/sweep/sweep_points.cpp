#include "sweep/sweep_points.hpp"

#include <utility>

#include "campaign/aggregate.hpp"
#include "io/run_report.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/json_pointer_util.hpp"
#include "spec/optimize_loader.hpp"
#include "spec/overrides.hpp"
#include "spec/schema.hpp"

namespace rpbc::sweep {
namespace {

std::string join(const std::vector<std::string>& parts, const char* sep) {
  std::string out;
  for (const auto& s : parts) out += (out.empty() ? "" : sep) + s;
  return out;
}

// The error of one point, with a hint that names the --vary value (or --set) behind it.
[[noreturn]] void rethrow_for_point(const UserError& e, const SweepRequest& request,
                                    const std::vector<std::string>& assignments, long index,
                                    long count) {
  const std::string where = "sweep point " + std::to_string(index) + " of " + std::to_string(count);
  std::string cause;
  // The --vary value wrote the value (or the block) at fault, or created the key in it.
  for (const auto& a : assignments) {
    const std::string pointer = a.substr(0, a.find('='));
    if (!e.pointer().empty() && spec::pointers_overlap(e.pointer(), pointer)) {
      cause = "the value comes from --vary " + a + " (" + where + ")";
      break;
    }
  }
  if (cause.empty())
    for (auto it = request.sets.rbegin(); it != request.sets.rend(); ++it) {
      // (As for --vary: `--set /a/kne/b=1` also creates the block /a/kne.)
      const std::string pointer = it->substr(0, it->find('='));
      if (!e.pointer().empty() && spec::pointers_overlap(e.pointer(), pointer)) {
        cause = "the value comes from --set " + *it + " (" + where + ")";
        break;
      }
    }
  if (cause.empty())
    cause = "at " + where + (assignments.empty() ? "" : ": --vary " + join(assignments, ", "));
  // An override that could not be applied names the spec it was applied to.
  const std::string file =
      e.file() == "--vary" || e.file() == "--set" ? request.spec_file.string() : e.file();
  throw UserError(file, e.pointer(), e.message(),
                  e.hint().empty() ? cause : e.hint() + "; " + cause);
}

// What --samples and --seed set, as montecarlo applies them: after every --set.
std::vector<std::string> campaign_overrides(const SweepRequest& request) {
  std::vector<std::string> out;
  if (!request.campaign()) return out;
  out.push_back("/campaign/samples=" + std::to_string(request.samples));
  if (!request.seed.empty()) out.push_back("/campaign/seed=" + request.seed);
  return out;
}

void check_axes(const SweepRequest& request) {
  if (!request.campaign()) return;
  for (const auto& a : request.axes) {
    if (spec::pointer_within("/campaign/samples", a.pointer))
      throw UserError("--vary", a.pointer, "conflicts with --samples, which sets /campaign/samples",
                      "vary the sample count in separate sweeps");
    if (!request.seed.empty() && spec::pointer_within("/campaign/seed", a.pointer))
      throw UserError("--vary", a.pointer, "conflicts with --seed, which sets /campaign/seed",
                      "drop --seed to vary the seed");
  }
}

// As spec::load_experiment, with the override labels a sweep's messages need.
SweepPoint build_point(const nlohmann::json& file_doc, const SweepRequest& request, long index) {
  SweepPoint p;
  p.index = index;
  p.assignments = point_assignments(request.axes, index);
  nlohmann::json doc = file_doc;
  spec::apply_overrides(doc, request.sets, "--set");
  spec::apply_overrides(doc, p.assignments, "--vary");
  spec::apply_overrides(doc, campaign_overrides(request), "--set");
  const std::string label = request.spec_file.string();
  p.spec = spec::build_checked_experiment(doc, request.spec_file);  // as simulate checks it
  p.spec.path = request.spec_file;
  if (request.campaign()) {
    p.campaign = spec::build_campaign(p.spec);
    campaign::validate_campaign_checks(p.campaign->plan.layout, p.spec.checks,
                                       p.campaign->campaign_checks, label);
  } else {
    io::validate_check_metrics(p.spec);
    p.has_objective = p.spec.resolved.contains("optimize");
    if (p.has_objective) p.objective = spec::parse_objective_terms(p.spec);
  }
  p.inputs = io::spec_input_files(p.spec);
  // A single run reads nothing more of its document (a campaign writes it into its manifest):
  // every point is held until the sweep ends, and the tree is about 17 KB of each.
  if (!request.campaign()) p.spec.resolved = nlohmann::json();
  return p;
}

}  // namespace

std::vector<std::string> point_overrides(const SweepRequest& request,
                                         const std::vector<std::string>& assignments) {
  std::vector<std::string> out = request.sets;
  out.insert(out.end(), assignments.begin(), assignments.end());
  const auto campaign = campaign_overrides(request);
  out.insert(out.end(), campaign.begin(), campaign.end());
  return out;
}

// Loads and validates every point in order, handing each to `take`; throws UserError for the
// first bad one.
template <typename Take>
void for_each_point(const SweepRequest& request, Take take) {
  check_axes(request);
  const long count = grid_size(request.axes);
  const nlohmann::json file_doc = spec::load_json_file(request.spec_file);
  for (long i = 0; i < count; ++i) {
    try {
      take(build_point(file_doc, request, i));  // (take throws no UserError)
    } catch (const UserError& e) {
      rethrow_for_point(e, request, point_assignments(request.axes, i), i, count);
    }
  }
}

std::vector<SweepPoint> load_points(const SweepRequest& request) {
  std::vector<SweepPoint> points;
  points.reserve(static_cast<std::size_t>(grid_size(request.axes)));
  for_each_point(request, [&](SweepPoint&& p) { points.push_back(std::move(p)); });
  return points;
}

std::vector<PointInfo> validate_points(const SweepRequest& request) {
  std::vector<PointInfo> points;
  points.reserve(static_cast<std::size_t>(grid_size(request.axes)));
  for_each_point(request, [&](SweepPoint&& p) {
    points.push_back({p.index, std::move(p.assignments), p.spec.experiment.name});
  });
  return points;
}

nlohmann::json resolved_base_spec(const SweepRequest& request) {
  nlohmann::json doc = spec::load_json_file(request.spec_file);
  spec::apply_overrides(doc, request.sets, "--set");
  try {
    spec::validate_against_schema(doc, "spec", request.spec_file.string());
    return spec::build_experiment(doc, request.spec_file.string(), request.spec_file.parent_path())
        .resolved;
  } catch (const UserError&) {
    return doc;  // valid only with the --vary values: the document as given
  }
}

}  // namespace rpbc::sweep
