#include "spec/semantic_checks.hpp"

#include <map>
#include <mutex>
#include <vector>

namespace rpbc::spec {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, std::vector<SemanticCheck>> checks;
};

// Function-local static: constructed on first use, so registration order cannot matter.
Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_semantic_check(const std::string& schema_name, SemanticCheck check) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.checks[schema_name].push_back(std::move(check));
}

void check_semantics(const std::string& schema_name, const nlohmann::json& doc,
                     const std::filesystem::path& file) {
  std::vector<SemanticCheck> checks;
  {
    // Copy under the lock and run outside it, so a check may itself validate other files.
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    if (auto it = r.checks.find(schema_name); it != r.checks.end()) checks = it->second;
  }
  for (const auto& check : checks) check(doc, file);
}

}  // namespace rpbc::spec
