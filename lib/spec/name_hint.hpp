#pragma once
// The hint for a name that is not among the valid ones: the closest valid name, and the list.
#include <string>
#include <vector>

namespace rpbc::spec {

// "did you mean \"ankle\"? joints: hip, thigh, knee, ankle" (list_label "joints"); without a
// label only the suggestion, and "" when nothing is close and no list is wanted.
std::string name_hint(const std::string& word, const std::vector<std::string>& valid,
                      const std::string& list_label = "");

}  // namespace rpbc::spec
