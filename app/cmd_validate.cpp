// `rpbc validate FILE...`: checks model files and experiment specs without running anything.
// Every file is checked and every error printed, so one run shows all broken files.
#include <iostream>
#include <memory>

#include "campaign/aggregate.hpp"
#include "commands.hpp"
#include "io/run_report.hpp"
#include "spec/campaign_loader.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/json_file.hpp"
#include "spec/overrides.hpp"
#include "spec/schema.hpp"

namespace rpbc::cli {
namespace {

struct ValidateOptions {
  std::vector<std::string> files;
  std::vector<std::string> sets;
};

int run_validate(const ValidateOptions& opt) {
  bool failed = false;
  for (const auto& file : opt.files) {
    try {
      nlohmann::json doc = spec::load_json_file(file);
      spec::apply_overrides(doc, opt.sets, "--set");
      const std::string kind = spec::detect_document_kind(doc, file);
      validate_document(doc, file, kind, opt.sets);
      // A spec is built as a run would build it: its model and gait files, its checks' metrics,
      // its campaign block, so that what validate passes, simulate and montecarlo accept.
      if (kind == "spec") {
        const spec::LoadedSpec spec = spec::load_experiment(file, opt.sets);
        io::validate_check_metrics(spec);
        if (doc.contains("campaign")) {  // as written: the defaults add one to every spec
          const spec::LoadedCampaign loaded = spec::build_campaign(spec);
          // The spec's own /checks were held to a run's summary above, as simulate does.
          campaign::validate_campaign_checks(loaded.plan.layout, {}, loaded.campaign_checks,
                                             spec.path.string());
        }
      }
      std::cout << "ok: " << file << " (" << kind << ")\n";
    } catch (const UserError& e) {
      std::cerr << "rpbc: error: " << one_line(e.what()) << '\n';
      failed = true;
    }
  }
  return failed ? kExitUserError : kExitOk;
}

}  // namespace

void add_validate_command(CLI::App& root, Context& ctx) {
  auto opt = std::make_shared<ValidateOptions>();
  CLI::App* sub = root.add_subcommand(
      "validate",
      "Check model files (key \"rpbc_model\") and experiment specs (key \"rpbc_spec\") "
      "against their schemas and semantic rules");
  sub->add_option("files", opt->files, "JSON files to check")->required();
  add_set_option(*sub, opt->sets);
  sub->callback([opt, &ctx] { ctx.exit_code = run_validate(*opt); });
}

}  // namespace rpbc::cli
