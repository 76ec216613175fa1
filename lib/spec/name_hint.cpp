#include "spec/name_hint.hpp"

#include "spec/schema.hpp"

namespace rpbc::spec {

std::string name_hint(const std::string& word, const std::vector<std::string>& valid,
                      const std::string& list_label) {
  const auto close = suggest_closest(word, valid);
  std::string hint = close.empty() ? "" : "did you mean \"" + close.front() + "\"?";
  if (list_label.empty()) return hint;
  std::string all;
  for (const auto& name : valid) all += (all.empty() ? "" : ", ") + name;
  return hint + (hint.empty() ? "" : " ") + list_label + ": " + all;
}

}  // namespace rpbc::spec
