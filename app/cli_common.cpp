#include "cli_common.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "io/campaign_report.hpp"
#include "spec/experiment_loader.hpp"
#include "spec/json_file.hpp"
#include "spec/overrides.hpp"
#include "spec/schema.hpp"
#include "spec/semantic_checks.hpp"

namespace rpbc::cli {

CLI::Option* add_set_option(CLI::App& sub, std::vector<std::string>& sets) {
  return sub
      .add_option("--set", sets,
                  "Override one value before validation: /json/pointer=value (value parsed as "
                  "JSON, else taken as a string); repeatable")
      ->type_name("PTR=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);  // one assignment per --set: a spec path after it stays one
}

const CLI::Validator& non_empty_path() {
  // An unset $OUT in a script must not send the results to the default directory.
  static const CLI::Validator v(
      [](std::string& s) { return s.empty() ? std::string("the path is empty") : std::string(); },
      "PATH");
  return v;
}

const CLI::Validator& non_empty_seed() {
  // An unset $SEED in a script must not fall back to the spec's seed unnoticed.
  static const CLI::Validator v(
      [](std::string& s) { return s.empty() ? std::string("the seed is empty") : std::string(); },
      "SEED");
  return v;
}

const CLI::Validator& decimal_integer() {
  static const CLI::Validator v(
      [](std::string& s) {
        const std::size_t sign = !s.empty() && s[0] == '-' ? 1 : 0;
        if (s.size() == sign || s.find_first_not_of("0123456789", sign) != std::string::npos)
          return "expected a decimal integer, got \"" + s + "\"";
        const std::size_t first = s.find_first_not_of('0', sign);
        s.erase(sign, (first == std::string::npos ? s.size() - 1 : first) - sign);
        return std::string();
      },
      "INT");
  return v;
}

void validate_document(const nlohmann::json& doc, const std::filesystem::path& path,
                       const std::string& schema_name, const std::vector<std::string>& sets) {
  try {
    spec::validate_against_schema(doc, schema_name, path.string());
    spec::check_semantics(schema_name, doc, path);
  } catch (const UserError& e) {
    // A misspelt joint is named as a run names it; the file may be fine and the override
    // wrong: point at the --set that wrote the value.
    throw spec::with_override_hint(
        schema_name == "spec" ? spec::with_joint_name_hint(doc, path, e) : e, sets);
  }
}

nlohmann::json load_spec_with_overrides(const std::filesystem::path& path,
                                        const std::vector<std::string>& sets,
                                        const std::string& schema_name) {
  const std::string label = path.string();
  nlohmann::json doc = spec::load_json_file(path);
  spec::apply_overrides(doc, sets, "--set");
  // A file of the wrong kind would fail the schema with a confusing list of keys; say it.
  std::string kind;
  try {
    kind = spec::detect_document_kind(doc, label);
  } catch (const UserError&) {
    // No (or an ambiguous) kind key: the schema's "required" gives the precise message.
  }
  if (!kind.empty() && kind != schema_name) {
    throw UserError(label, "",
                    "this is a " + kind + " file, but a " + schema_name + " file is needed");
  }
  validate_document(doc, path, schema_name, sets);
  return doc;
}

void check_report_path(const std::string& option, bool given, const std::string& path, bool force,
                       const std::filesystem::path& out_dir,
                       const std::vector<std::filesystem::path>& inputs,
                       const std::vector<std::string>& outputs) {
  namespace fs = std::filesystem;
  if (!given) return;
  if (path.empty())
    throw UserError("", option, "the file name is empty", "e.g. " + option + " junit.xml");
  std::error_code ec;
  const fs::path file(path);
  // Compared as absolute, normalised paths: out_dir and the report may not exist yet.
  // (weakly_canonical keeps the trailing "/" of a path that does not exist yet: drop it.)
  const auto canonical = [](const fs::path& p) {
    std::error_code e;
    fs::path c = fs::weakly_canonical(fs::absolute(p, e), e);
    return c.has_filename() ? c : c.parent_path();
  };
  const fs::path file_abs = canonical(file), out_abs = canonical(out_dir);
  // Whether `inner` is `outer` or lies below it (component by component).
  const auto within = [](const fs::path& inner, const fs::path& outer) {
    return std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end()).first ==
           outer.end();
  };
  if (fs::is_directory(file, ec) || file_abs == out_abs || !file.has_filename())
    throw UserError(path, option, file_abs == out_abs ? "is the --out directory" : "is a directory",
                    "give a file name, e.g. " + (fs::path(path) / "junit.xml").string());
  for (const fs::path& in : inputs) {
    std::error_code eq;
    if (fs::exists(file, eq) && fs::equivalent(file, in, eq))
      throw UserError(path, option, "is an input of this run (" + in.string() + ")",
                      "write the report to another file");
  }
  // The run creates --out and its parents as directories, and writes below its outputs (a
  // sweep's points/<i>/ directories).
  if (within(out_abs, file_abs))
    throw UserError(path, option, "is a directory above --out, which the run creates",
                    "write the report to another file, e.g. " + (out_dir / "junit.xml").string());
  for (const std::string& name : outputs)
    if (within(file_abs, canonical(out_dir / name)))
      throw UserError(path, option,
                      (file_abs == canonical(out_dir / name) ? "is " : "lies inside ") + name +
                          ", an output of this run in " + out_dir.string(),
                      "write the report to another file, e.g. " + (out_dir / "junit.xml").string());
  if (fs::exists(file, ec) && !force)
    throw UserError(path, option, "the file already exists", "pass --force to overwrite it");
  const fs::path parent = fs::absolute(file, ec).parent_path();
  if (!fs::exists(parent, ec)) {
    // The run creates its output directory and the ones above it: a report there is fine.
    if (within(out_abs, canonical(parent))) return;
    throw UserError(path, option, "the directory " + parent.string() + " does not exist",
                    "create it first, or write the report into --out");
  }
  if (!fs::is_directory(parent, ec))
    throw UserError(path, option, parent.string() + " is not a directory");
  // Permission bits do not tell the whole story (root, /proc, read-only mounts): try it, so a
  // report that cannot be written is refused before the run, not after it.
  const fs::path probe = parent / (".rpbc-report-probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    throw UserError(
        path, option,
        "the directory " + parent.string() + " is not writable: " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void check_inputs_not_outputs(const std::filesystem::path& out_dir,
                              const std::vector<std::filesystem::path>& inputs,
                              const std::vector<std::string>& files) {
  for (const auto& in : inputs)
    for (const std::string& name : files) {
      std::error_code ec;
      if (std::filesystem::exists(out_dir / name, ec) &&
          std::filesystem::equivalent(in, out_dir / name, ec))
        throw UserError(in.string(), "",
                        "is an input of this run, and the run would overwrite it with its " + name,
                        "keep the run's inputs outside --out " + out_dir.string());
    }
}

void check_thread_count(int threads) {
  if (threads < 0 || threads > kMaxThreads)
    throw UserError("", "--threads",
                    "must be 0 (all hardware threads) or 1 to " + std::to_string(kMaxThreads) +
                        ", got " + std::to_string(threads));
}

std::string canonical_seed(const std::string& text) {
  if (text.empty()) return text;
  std::uint64_t seed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, seed);
  if (ec != std::errc() || ptr != end || seed > 9007199254740991ULL)
    throw UserError("", "--seed",
                    "expected an integer 0 to 9007199254740991, got \"" + text + "\"");
  return std::to_string(seed);
}

std::string one_line(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace rpbc::cli
