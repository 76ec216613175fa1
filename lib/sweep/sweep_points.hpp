#pragma once
// The points of a sweep, loaded and validated before any of them runs: each point is the spec
// file with the `--set` overrides, then the point's `--vary` values, then (for a campaign)
// --samples/--seed applied in that order, i.e. the document `rpbc simulate --set …` or
// `rpbc montecarlo --set … --samples N --seed S` would load, checked the same way (schema,
// semantic checks, check metrics). A bad point is a UserError naming the file, the JSON
// pointer and the --vary value that caused it.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "optimize/objective.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/experiment_loader.hpp"
#include "sweep/sweep_grid.hpp"

namespace rpbc::sweep {

struct SweepRequest {
  std::filesystem::path spec_file;
  std::vector<std::string> sets;  // --set, applied first
  std::vector<SweepAxis> axes;
  long samples = 0;  // > 0: a Monte Carlo campaign of this many samples at every point
  std::string seed;  // with samples: the master seed (empty: the spec's /campaign/seed)

  bool campaign() const { return samples > 0; }
};

struct SweepPoint {
  long index = 0;
  std::vector<std::string> assignments;  // the point's --vary values, pointer=value
  spec::LoadedSpec spec;
  std::optional<spec::LoadedCampaign> campaign;  // when the request is a campaign
  std::vector<optimize::Term> objective;         // a spec with /optimize: simulate reports J
  bool has_objective = false;                    // the spec has an /optimize block
  // The spec file and every input file the point's document names (io::spec_input_files).
  std::vector<std::filesystem::path> inputs;
};

// What a validation keeps of a point: what the grid listing names it by.
struct PointInfo {
  long index = 0;
  std::vector<std::string> assignments;  // as SweepPoint's
  std::string name;                      // the experiment's (a --vary of /name changes it)
};

// Every override of point `assignments`, in the order applied (as a --set list).
std::vector<std::string> point_overrides(const SweepRequest& request,
                                         const std::vector<std::string>& assignments);

// Loads and validates every point; throws UserError for the first bad one.
std::vector<SweepPoint> load_points(const SweepRequest& request);

// The same checks, keeping only a PointInfo of each point (a few hundred bytes; a loaded point
// is about 50 KB, its experiment's buffers): what `sweep --dry-run` needs.
std::vector<PointInfo> validate_points(const SweepRequest& request);

// The spec with the --set overrides only, schema defaults filled when it is valid as it is.
nlohmann::json resolved_base_spec(const SweepRequest& request);

}  // namespace rpbc::sweep
