// `rpbc merge OUT DIR…`: combines the shard directories of one campaign (`rpbc montecarlo
// --shard K/N`) into the exact result of the single run. Refuses shards of different specs,
// seeds or sample counts, missing or duplicate shards, and unfinished ones.
#include <algorithm>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "campaign/random.hpp"
#include "campaign/samples_file.hpp"
#include "commands.hpp"
#include "io/atomic_file.hpp"
#include "io/campaign_report.hpp"
#include "io/json_output.hpp"
#include "io/output_dir.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/json_file.hpp"

namespace rpbc::cli {
namespace {

namespace fs = std::filesystem;

struct MergeOptions {
  std::string out_dir, junit_file;
  std::vector<std::string> shard_dirs;
  bool force = false, quiet = false, junit_given = false;
};

struct Shard {
  fs::path dir;
  nlohmann::json manifest, summary;
};

const nlohmann::json& identity_of(const Shard& s) {
  return s.manifest.at("campaign");
}

// Everything merge reads from a shard's manifest and summary, checked up front so that an
// old, partial or hand-edited file is a clear error (the file and the JSON pointer), not a
// crash or a silently truncated value.
enum class Field { Any, Integer, Number, String };

void require_field(const Shard& s, const char* file, const nlohmann::json& doc, const char* pointer,
                   Field kind) {
  const nlohmann::json::json_pointer ptr(pointer);
  const fs::path path = s.dir / file;
  const char* hint = "give the --out directories of finished `rpbc montecarlo --shard K/N` runs";
  if (!doc.contains(ptr)) throw UserError(path.string(), pointer, "missing", hint);
  const nlohmann::json& v = doc.at(ptr);
  const bool ok = kind == Field::Any || (kind == Field::Integer && v.is_number_integer()) ||
                  (kind == Field::Number && v.is_number()) ||
                  (kind == Field::String && v.is_string());
  if (!ok) {
    const char* want = kind == Field::Integer  ? "an integer"
                       : kind == Field::Number ? "a number"
                                               : "a string";
    throw UserError(path.string(), pointer, std::string("must be ") + want + ", not " + v.dump(),
                    hint);
  }
}

struct RequiredField {
  const char* pointer;
  Field kind;
};

void check_shard_files(const Shard& s) {
  static constexpr RequiredField manifest_fields[] = {
      {"/campaign/resolved_spec_sha256", Field::Any},
      {"/campaign/inputs_sha256", Field::Any},
      {"/campaign/build", Field::Any},
      {"/campaign/seed", Field::Integer},
      {"/campaign/samples", Field::Integer},
      {"/campaign/samples_header_sha256", Field::Any},
      {"/campaign/shard/index", Field::Integer},
      {"/campaign/shard/count", Field::Integer},
      {"/campaign/range/first", Field::Integer},
      {"/resolved_spec/name", Field::String},
      {"/resolved_spec/checks", Field::Any},
      {"/resolved_spec/campaign/checks", Field::Any},
      {"/files/samples.csv/sha256", Field::String},
      {"/files/summary.json/sha256", Field::String},
  };
  static constexpr RequiredField summary_fields[] = {
      {"/plants/rho", Field::Any},
      {"/timing/wall_time_s", Field::Number},
      {"/timing/samples_computed", Field::Integer},
      {"/timing/threads", Field::Integer},
  };
  for (const auto& f : manifest_fields)
    require_field(s, "manifest.json", s.manifest, f.pointer, f.kind);
  for (const auto& f : summary_fields)
    require_field(s, "summary.json", s.summary, f.pointer, f.kind);
  // What the merge takes from the shard: its rows, its summary (ρ, timing) and its resolved
  // spec (name, checks), each as the campaign finished with it.
  for (const char* file : {"samples.csv", "summary.json"})
    if (!io::matches_manifest_hash(s.dir, s.manifest, file))
      throw UserError(
          (s.dir / file).string(), "",
          "changed since its campaign finished (its SHA-256 differs from the manifest's)");
  if (identity_of(s)["resolved_spec_sha256"] !=
      io::sha256_hex(io::compact_json(s.manifest["resolved_spec"])))
    throw UserError((s.dir / "manifest.json").string(), "/resolved_spec",
                    "changed since its campaign finished (it no longer hashes to "
                    "/campaign/resolved_spec_sha256)");
}

int run_merge(const MergeOptions& o) {
  std::map<int, Shard> shards;
  nlohmann::json first, first_resolved;
  for (const auto& d : o.shard_dirs) {
    Shard s{d, {}, {}};
    const fs::path manifest = s.dir / "manifest.json";
    std::error_code ec;
    if (!fs::is_directory(s.dir, ec))
      throw UserError(d, "", fs::exists(s.dir, ec) ? "not a directory" : "no such directory",
                      "give the --out directories of `rpbc montecarlo --shard K/N`");
    // A shard still being written is refused as such (and stays unchanged while it is read).
    io::hold_read_lock(s.dir);
    if (!fs::exists(manifest))
      throw UserError(
          d, "", "not a finished campaign: no manifest.json",
          fs::exists(s.dir / "samples.csv.partial") || fs::exists(s.dir / "campaign.partial.json")
              ? "it was interrupted: finish it with `rpbc montecarlo … --resume`"
              : "give the --out directories of `rpbc montecarlo --shard K/N`");
    s.manifest = spec::load_json_file(manifest);
    if (s.manifest.value("kind", "") != "montecarlo" || !s.manifest.contains("campaign"))
      throw UserError(manifest.string(), "/kind", "not the manifest of a Monte Carlo campaign");
    s.summary = spec::load_json_file(s.dir / "summary.json");
    check_shard_files(s);
    const auto& id = identity_of(s);
    if (first.is_null()) first = id, first_resolved = s.manifest["resolved_spec"];
    for (const char* key : {"resolved_spec_sha256", "inputs_sha256", "build", "seed", "samples",
                            "samples_header_sha256"})
      if (id[key] != first[key]) {
        // Say what differs: for the spec, the first field at which the two resolved specs part.
        std::string what = std::string(key) + " differs";
        const nlohmann::json patch =
            nlohmann::json::diff(first_resolved, s.manifest["resolved_spec"]);
        if (std::string(key) == "resolved_spec_sha256" && !patch.empty())
          what = "their resolved specs differ at " + patch[0].value("path", std::string("/"));
        throw UserError(manifest.string(), std::string("/campaign/") + key,
                        "this shard belongs to a different campaign than " + o.shard_dirs[0] +
                            " (" + what + ")",
                        "merge only shards of one spec, seed and sample count");
      }
    if (id["shard"]["count"] != first["shard"]["count"])
      throw UserError(manifest.string(), "/campaign/shard/count",
                      "this shard is one of " + id["shard"]["count"].dump() + ", not of " +
                          first["shard"]["count"].dump());
    const int k = id["shard"]["index"];
    if (shards.count(k))
      throw UserError(d, "", "shard " + std::to_string(k) + " is given twice",
                      "the other one is " + shards[k].dir.string());
    shards.emplace(k, std::move(s));
  }
  const int count = first["shard"]["count"];
  std::string missing;
  for (int k = 1; k <= count; ++k)
    if (!shards.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty())
    throw UserError("", "", "missing shard(s) " + missing + " of " + std::to_string(count));

  const fs::path out(o.out_dir);
  std::vector<fs::path> inputs;
  for (const auto& [k, s] : shards) {
    // The merged result would overwrite the shard it is read from.
    std::error_code ec;
    if (fs::exists(out, ec) && fs::equivalent(out, s.dir, ec))
      throw UserError(o.out_dir, "", "OUT is shard " + std::to_string(k) + " itself",
                      "give a new directory for the merged campaign");
    for (const char* f : {"manifest.json", "summary.json", "samples.csv"})
      inputs.push_back(s.dir / f);
  }
  const std::vector<std::string> finals{"samples.csv", "summary.json", "sensitivity.csv",
                                        "manifest.json"};
  check_report_path("--junit", o.junit_given, o.junit_file, o.force, out, inputs, finals);
  io::prepare_output_dir(out, o.force, finals, "merge");
  // Rows in shard order are rows in index order: the shards are contiguous slices. Every row
  // is checked before the merged file exists, so a bad shard leaves nothing behind.
  {
    io::AtomicFile merged(out / "samples.csv");
    std::string header;
    campaign::SamplesLayout layout;
    campaign::SampleRecord row;
    long next = 0;
    for (const auto& [k, s] : shards) {
      const fs::path file = s.dir / "samples.csv";
      std::ifstream in(file, std::ios::binary);
      std::string line;
      std::getline(in, line);
      if (k == 1) {
        header = line;
        layout = campaign::parse_samples_header(header);
        merged.stream() << line << '\n';
      }
      if (line != header) throw UserError(file.string(), "", "its columns differ from shard 1's");
      while (std::getline(in, line)) {
        std::string problem = campaign::parse_sample_row(line, layout, row);
        // Sample i's seed follows from (master seed, i) alone, so a row must carry that one.
        if (problem.empty() &&
            row.seed != campaign::RandomStream::sample_seed(first["seed"].get<std::uint64_t>(),
                                                            static_cast<std::uint64_t>(next)))
          problem = "its seed " + std::to_string(row.seed) + " is not sample " +
                    std::to_string(next) + "'s";
        if (!problem.empty() || row.index != next)
          throw UserError(
              file.string(), "",
              "row for sample " + std::to_string(next) + " is not valid: " +
                  (problem.empty() ? "it is sample " + std::to_string(row.index) : problem));
        merged.stream() << line << '\n';
        ++next;
      }
    }
    if (next != first["samples"].get<long>())
      throw UserError(o.shard_dirs[0], "",
                      "the shards hold " + std::to_string(next) + " samples, the campaign has " +
                          first["samples"].dump());
    // A forced merge must not leave an older merge's reports beside the new samples.
    if (o.force)
      for (const auto& f : finals) fs::remove(out / f);
    merged.commit();
  }
  const Shard& one = shards.begin()->second;
  const nlohmann::json& resolved = one.manifest["resolved_spec"];
  const std::string label = one.manifest.value("spec_file", "");
  campaign::AggregateInput in;
  in.samples_csv = out / "samples.csv";
  in.name = resolved["name"];
  in.seed = first["seed"];
  in.total_samples = first["samples"];
  in.range = {0, in.total_samples};
  in.rho =
      one.summary["plants"]["rho"].is_number() ? one.summary["plants"]["rho"].get<double>() : 0.0;
  in.run_checks = spec::parse_checks(resolved["checks"], label, "/checks");
  in.campaign_checks =
      spec::parse_checks(resolved["campaign"]["checks"], label, "/campaign/checks");
  io::CampaignTiming timing;
  nlohmann::json sources = nlohmann::json::array(), shard_sets = nlohmann::json::array();
  for (const auto& [k, s] : shards) {
    shard_sets.push_back(s.manifest.contains("set") ? s.manifest["set"] : nlohmann::json());
    timing.wall_time_s += s.summary["timing"]["wall_time_s"].get<double>();
    timing.samples_computed += s.summary["timing"]["samples_computed"].get<long>();
    timing.threads = std::max(timing.threads, s.summary["timing"]["threads"].get<int>());
    sources.push_back(s.dir.string());
  }
  nlohmann::json identity = first;
  identity["shard"] = {{"index", 1}, {"count", 1}};
  identity["range"] = {{"first", 0}, {"end", in.total_samples}};
  nlohmann::json manifest = {{"rpbc_manifest", "1"},
                             {"kind", "montecarlo"},
                             {"spec_file", label},
                             {"resolved_spec", resolved},
                             {"campaign", identity},
                             {"merged_from", sources},
                             {"started_utc", io::utc_timestamp_now()}};
  // The shards' --set lists (the same resolved spec may come from different ones): one list
  // when they agree, else each shard's, in shard order.
  if (std::all_of(shard_sets.begin(), shard_sets.end(),
                  [&](const nlohmann::json& v) { return v == shard_sets[0]; }))
    manifest["set"] = shard_sets[0];
  else
    manifest["shard_sets"] = shard_sets;
  const campaign::Aggregate agg =
      io::write_campaign_reports(out, in, timing, manifest, o.junit_file);
  if (!o.quiet)
    std::cout << "merged " << count << (count == 1 ? " shard: " : " shards: ") << agg.completed
              << " samples, " << agg.failed << " failed; reports in " << out.string() << '\n';
  for (const auto& c : agg.outcomes)
    if (!c.passed) return kExitCheckFailed;
  return kExitOk;
}

}  // namespace

void add_merge_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* sub = root.add_subcommand(
      "merge", "Combine the shard directories of a Monte Carlo campaign into one result");
  sub->add_option("out", o->out_dir, "Output directory of the merged campaign")
      ->required()
      ->check(non_empty_path());
  sub->add_option("shards", o->shard_dirs, "Shard directories (montecarlo --shard K/N --out …)")
      ->required();
  sub->add_option("--junit", o->junit_file, "Also write the checks as a JUnit XML report");
  sub->add_flag("--force", o->force, "Overwrite results already in the output directory");
  sub->add_flag("--quiet", o->quiet, "Print nothing but warnings and errors");
  sub->callback([o, sub, &ctx] {
    o->junit_given = sub->get_option("--junit")->count() > 0;
    ctx.exit_code = run_merge(*o);
  });
}

}  // namespace rpbc::cli
