#include "campaign/aggregate.hpp"

#include <cmath>
#include <fstream>
#include <map>

#include "campaign/samples_file.hpp"
#include "campaign/sensitivity.hpp"
#include "campaign/statistics.hpp"
#include "io/csv_cells.hpp"
#include "io/json_output.hpp"
#include "io/run_report.hpp"
#include "spec/error.hpp"

namespace rpbc::campaign {

namespace {

// Streams the rows of samples.csv, checking the header and the index sequence.
class SampleReader {
 public:
  SampleReader(const std::filesystem::path& path, const SampleRange& range)
      : path_(path), in_(path, std::ios::binary), range_(range) {
    if (!in_) throw UserError(path.string(), "", "cannot read the samples file");
    std::string header;
    std::getline(in_, header);
    try {
      layout_ = parse_samples_header(header);
    } catch (const std::exception& e) {
      throw UserError(path.string(), "", std::string("not a samples.csv: ") + e.what());
    }
    next_ = range.first;
  }
  const SamplesLayout& layout() const { return layout_; }

  bool next(SampleRecord& r) {
    std::string line;
    if (next_ == range_.end) {
      if (std::getline(in_, line))
        throw UserError(
            path_.string(), "",
            "holds rows beyond the campaign's last sample " + std::to_string(range_.end - 1));
      return false;
    }
    if (!std::getline(in_, line)) {
      if (next_ != range_.end)
        throw UserError(path_.string(), "",
                        "holds samples up to " + std::to_string(next_) + " but should hold [" +
                            std::to_string(range_.first) + ", " + std::to_string(range_.end) + ")",
                        "the campaign did not finish: run it again with --resume");
      return false;
    }
    const std::string problem = parse_sample_row(line, layout_, r);
    if (!problem.empty())
      throw UserError(path_.string(), "",
                      "row " + std::to_string(next_ - range_.first + 2) + ": " + problem);
    if (r.index != next_)
      throw UserError(path_.string(), "",
                      "row " + std::to_string(next_ - range_.first + 2) + " is sample " +
                          std::to_string(r.index) + ", expected " + std::to_string(next_));
    ++next_;
    return true;
  }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  SampleRange range_;
  SamplesLayout layout_;
  long next_ = 0;
};

nlohmann::json statistics_json(const MetricStatistics& s) {
  using io::finite_or_null;
  const bool any = s.count > 0;
  auto value = [&](double x) { return any ? finite_or_null(x) : nlohmann::json(nullptr); };
  return {{"count", s.count},
          {"mean", value(s.mean)},
          {"std", value(s.std)},
          {"min", value(s.min)},
          {"max", value(s.max)},
          {"p5", value(s.p5)},
          {"p50", value(s.p50)},
          {"p95", value(s.p95)},
          {"cvar95", value(s.cvar95)},
          {"min_sample", any ? nlohmann::json(s.min_sample) : nlohmann::json(nullptr)},
          {"max_sample", any ? nlohmann::json(s.max_sample) : nlohmann::json(nullptr)}};
}

std::string sensitivity_csv(const SamplesLayout& layout,
                            const std::vector<MetricSensitivity>& results) {
  std::string out = "metric,rank,factor,src,correlation,r_squared,samples,note\n";
  for (const auto& s : results) {
    const std::string metric = io::text_cell(layout.metrics[s.metric].substr(1));
    if (!s.note.empty()) {
      out += metric + ",,,,,," + std::to_string(s.samples) + "," + io::text_cell(s.note) + "\n";
      continue;
    }
    int rank = 1;
    for (const auto& f : s.factors) {
      out += metric + "," + std::to_string(rank++) + "," + io::text_cell(layout.factors[f.factor]) +
             "," + io::number_cell(f.src) + "," + io::number_cell(f.correlation) + "," +
             io::number_cell(s.r_squared) + "," + std::to_string(s.samples) + ",\n";
    }
  }
  return out;
}

// The run checks as bounds "in every sample" (one bound each, first), then the campaign's;
// `every_sample` is how many of the first kind there are.
std::vector<spec::Check> all_checks(const std::vector<spec::Check>& run,
                                    const std::vector<spec::Check>& campaign,
                                    std::size_t& every_sample) {
  std::vector<spec::Check> out;
  for (const auto& c : run) {
    // "In every sample": a max bound on the largest value, a min bound on the smallest.
    for (const bool upper : {true, false}) {
      if (!(upper ? c.has_max : c.has_min)) continue;
      spec::Check k = c;
      (upper ? k.has_min : k.has_max) = false;
      k.metric = "/metrics" + c.metric + (upper ? "/max" : "/min");
      // Distinct names for the two bounds of one check (JUnit readers merge equal names).
      k.name = c.name + (c.has_max && c.has_min
                             ? (upper ? " (max, every sample)" : " (min, every sample)")
                             : " (every sample)");
      out.push_back(k);
    }
  }
  every_sample = out.size();
  out.insert(out.end(), campaign.begin(), campaign.end());
  return out;
}

}  // namespace

Aggregate aggregate_samples(const AggregateInput& in) {
  Aggregate out;
  // Pass 1: counts, failures, plants and the sensitivity moments, row by row.
  SampleReader reader(in.samples_csv, in.range);
  const SamplesLayout layout = reader.layout();
  const int n_metrics = static_cast<int>(layout.metrics.size());
  SensitivityAccumulator sensitivity(static_cast<int>(layout.factors.size()), n_metrics);
  struct FailureKind {
    long count = 0, first_sample = 0;
    std::string first_reason;
  };
  std::map<std::string, FailureKind> failures;
  long within_rho = 0, redraws = 0, plants = 0;
  double norm_min = INFINITY, norm_max = -INFINITY, norm_sum = 0;
  SampleRecord r;
  while (reader.next(r)) {
    ++out.completed;
    redraws += r.redraws;
    if (std::isfinite(r.plant_relative_norm)) {
      ++plants;
      within_rho += r.within_rho ? 1 : 0;
      norm_min = std::min(norm_min, r.plant_relative_norm);
      norm_max = std::max(norm_max, r.plant_relative_norm);
      norm_sum += r.plant_relative_norm;
    }
    if (r.status != "ok") {
      ++out.failed;
      auto& f = failures[r.failure];
      if (f.count++ == 0) f.first_sample = r.index, f.first_reason = r.reason;
      continue;
    }
    sensitivity.add(r.factors.data(), r.metrics.data());
  }

  nlohmann::json s;
  s["rpbc_campaign_summary"] = "1";
  s["name"] = in.name;
  s["seed"] = in.seed;
  s["samples"] = in.total_samples;
  s["range"] = {{"first", in.range.first}, {"end", in.range.end}};
  s["completed"] = out.completed;
  s["succeeded"] = out.completed - out.failed;
  s["failed"] = out.failed;
  nlohmann::json fj = nlohmann::json::object();
  for (const auto& [kind, f] : failures)
    fj[kind] = {
        {"count", f.count}, {"first_sample", f.first_sample}, {"first_reason", f.first_reason}};
  s["failures"] = fj;
  s["plants"] = {{"rho", io::finite_or_null(in.rho)},
                 {"within_rho", within_rho},
                 {"outside_rho", plants - within_rho},
                 {"redraws", redraws},
                 {"relative_norm",
                  {{"min", plants ? io::finite_or_null(norm_min) : nullptr},
                   {"mean", plants ? io::finite_or_null(norm_sum / plants) : nullptr},
                   {"max", plants ? io::finite_or_null(norm_max) : nullptr}}}};

  // Passes 2…: the metrics' distributions, a group of columns at a time.
  nlohmann::json metrics = nlohmann::json::object();
  const long rows = std::max(1L, out.completed);
  const int per_pass = static_cast<int>(std::clamp(in.values_per_pass / rows, 1L, 1L << 20));
  for (int first = 0; first < n_metrics; first += per_pass) {
    const int last = std::min(n_metrics, first + per_pass);
    std::vector<std::vector<double>> values(last - first);
    std::vector<std::vector<long>> indices(last - first);
    SampleReader pass(in.samples_csv, in.range);
    while (pass.next(r)) {
      if (r.status != "ok") continue;
      for (int j = first; j < last; ++j) {
        if (!std::isfinite(r.metrics[j])) continue;
        values[j - first].push_back(r.metrics[j]);
        indices[j - first].push_back(r.index);
      }
    }
    for (int j = first; j < last; ++j)
      metrics[nlohmann::json::json_pointer(layout.metrics[j])] =
          statistics_json(describe(values[j - first], indices[j - first]));
  }
  s["metrics"] = metrics;
  s["sensitivity"] = {{"file", "sensitivity.csv"},
                      {"method", "standardised regression coefficients"}};
  const auto results = sensitivity.results();
  out.sensitivity_csv = sensitivity_csv(layout, results);

  // A check may bound a failure category that did not occur: its count is 0, not missing.
  nlohmann::json checked = s;
  for (const std::string& kind : failure_categories())
    if (!checked["failures"].contains(kind)) checked["failures"][kind] = {{"count", 0}};
  std::size_t every_sample = 0;
  const auto checks = all_checks(in.run_checks, in.campaign_checks, every_sample);
  out.outcomes = io::evaluate_checks(checked, checks);
  s["checks"] = checked["checks"];  // evaluate_checks lists them in the summary it reads
  // A bound in every sample holds only if every succeeded sample has a value to bound (an
  // impedance fit may be unidentifiable in some), while the max and min skip such samples.
  // Outcome k is check k for these (one bound each).
  const long succeeded = out.completed - out.failed;
  for (std::size_t k = 0; k < every_sample; ++k) {
    std::string count_pointer = checks[k].metric;
    count_pointer.replace(count_pointer.rfind('/'), std::string::npos, "/count");
    const long count = s.at(nlohmann::json::json_pointer(count_pointer)).get<long>();
    if (count == succeeded || !out.outcomes[k].passed) continue;
    out.outcomes[k].passed = false;
    out.outcomes[k].message = "the metric has no value in " + std::to_string(succeeded - count) +
                              " of the " + std::to_string(succeeded) +
                              " succeeded samples (see its \"count\"): the bound cannot be "
                              "checked in those";
    s["checks"][k]["passed"] = false;
  }
  io::CheckOutcome all_ok{"all samples succeeded",
                          "/failed",
                          static_cast<double>(out.failed),
                          "<=",
                          0.0,
                          out.failed == 0,
                          "",
                          ""};
  if (out.failed > 0)
    all_ok.message = std::to_string(out.failed) + " of " + std::to_string(out.completed) +
                     " samples failed (see /failures)";
  out.outcomes.push_back(all_ok);
  s["checks"].push_back({{"name", all_ok.name},
                         {"metric", all_ok.metric},
                         {"value", all_ok.value},
                         {"comparison", "<="},
                         {"bound", 0},
                         {"passed", all_ok.passed}});
  out.summary = std::move(s);
  return out;
}

const std::vector<std::string>& failure_categories() {
  static const std::vector<std::string> kinds{"too_much_work",
                                              "non_finite",
                                              "solver_error",
                                              "non_finite_state",
                                              "diverged",
                                              "non_finite_metric",
                                              "mass_matrix_indefinite",
                                              "non_physical_plant",
                                              "internal_error",
                                              "failed",
                                              "cancelled"};  // a run without a category of its own
  return kinds;
}

void validate_campaign_checks(const SamplesLayout& layout, const std::vector<spec::Check>& run,
                              const std::vector<spec::Check>& campaign, const std::string& file) {
  // The summary's shape without any rows: every metric present with null statistics.
  nlohmann::json skeleton = {{"samples", 0}, {"completed", 0}, {"succeeded", 0}, {"failed", 0}};
  skeleton["plants"] = {{"rho", 0},
                        {"within_rho", 0},
                        {"outside_rho", 0},
                        {"redraws", 0},
                        {"relative_norm", {{"min", 0}, {"mean", 0}, {"max", 0}}}};
  for (const auto& m : layout.metrics)
    skeleton["metrics"][nlohmann::json::json_pointer(m)] = statistics_json(MetricStatistics{});
  for (const std::string& kind : failure_categories())
    skeleton["failures"][kind] = {{"count", 0}};  // all a category that did not occur has
  for (std::size_t i = 0; i < run.size(); ++i) {
    if (std::find(layout.metrics.begin(), layout.metrics.end(), run[i].metric) ==
        layout.metrics.end())
      throw UserError(file, "/checks/" + std::to_string(i) + "/metric",
                      "no such metric in a run's summary.json: \"" + run[i].metric + "\"",
                      "metrics look like /joints/<joint>/peak_square_error, "
                      "/contacts/<point>/peak_normal_force_N, /energy_consumed_J");
  }
  for (std::size_t i = 0; i < campaign.size(); ++i) {
    nlohmann::json::json_pointer ptr;
    try {
      ptr = nlohmann::json::json_pointer(campaign[i].metric);
    } catch (const nlohmann::json::exception&) {
      throw UserError(file, "/campaign/checks/" + std::to_string(i) + "/metric",
                      "invalid JSON pointer \"" + campaign[i].metric + "\"",
                      "'~' must be written ~0 and a '/' inside a key ~1");
    }
    if (!skeleton.contains(ptr) || skeleton.at(ptr).is_object())
      throw UserError(
          file, "/campaign/checks/" + std::to_string(i) + "/metric",
          "no such value in the campaign's summary.json: \"" + campaign[i].metric + "\"",
          "campaign metrics look like /metrics/contacts/toe/peak_normal_force_N/p95, "
          "/metrics/joints/knee/peak_square_error/max, /failed, /failures/diverged/count");
  }
}

}  // namespace rpbc::campaign
