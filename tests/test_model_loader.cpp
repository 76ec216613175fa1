// Model files as a new user gets them wrong: each mistake is one UserError naming the file and
// the JSON pointer, and `rpbc validate` exits 2 with it.
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "model/model_loader.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::test;

namespace {
nlohmann::json prosthesis() {
  return nlohmann::json::parse(read_all(model_path("prosthesis_test_robot")));
}

// Writes the broken model, loads it, and returns the error.
UserError broken(const std::string& name, const nlohmann::json& doc) {
  const auto path = write_temp_file(name + ".json", doc.dump(2));
  return user_error_of([&] { model::load_model_file(path); });
}
}  // namespace

TEST_CASE("model semantic errors name the file and the JSON pointer", "[model][loader]") {
  struct Case {
    const char* name;
    void (*mutate)(nlohmann::json&);
    const char* pointer;
    const char* words;
  } cases[] = {
      {"negative_mass", [](nlohmann::json& d) { d["joints"][2]["link"]["mass"] = -1.0; },
       "/joints/2/link/mass", "minimum"},
      {"indefinite_inertia",
       [](nlohmann::json& d) { d["joints"][1]["link"]["inertia"]["Ixy"] = 0.5; },
       "/joints/1/link/inertia", "positive definite"},
      {"triangle",
       [](nlohmann::json& d) {
         d["joints"][3]["link"]["inertia"] = {{"Ixx", 0.001}, {"Iyy", 0.001}, {"Izz", 0.012}};
       },
       "/joints/3/link/inertia", "triangle inequality"},
      {"missing_link", [](nlohmann::json& d) { d["contact_points"][1]["link"] = "ankel"; },
       "/contact_points/1/link", "did you mean \"ankle\""},
      {"duplicate_joint", [](nlohmann::json& d) { d["joints"][2]["name"] = "thigh"; },
       "/joints/2/name", "duplicate"},
      {"far_com",
       [](nlohmann::json& d) {
         d["joints"][1]["link"]["com"] = {194.0, 0, 0};
       },
       "/joints/1/link/com", "outside reason"},
      {"massless_joint",
       [](nlohmann::json& d) {
         d["joints"][3]["link"]["mass"] = 0.0;
         d["joints"][3]["link"]["inertia"] = {{"Ixx", 0.0}, {"Iyy", 0.0}, {"Izz", 0.0}};
       },
       "/joints/3", "singular"},
      {"zero_axis",
       [](nlohmann::json& d) {
         d["joints"][1]["geometry"] = {{"origin", {{"xyz", {0, 0, 0}}}}, {"axis", {0, 0, 0}}};
       },
       "/joints/1/geometry/axis", "zero length"},
      {"missing_mass", [](nlohmann::json& d) { d["joints"][0]["link"].erase("mass"); },
       "/joints/0/link", "mass"},
      {"unknown_key",
       [](nlohmann::json& d) { d["joints"][0]["frction"] = d["joints"][0]["friction"]; },
       "/joints/0/frction", "did you mean \"friction\""},
  };
  for (const auto& c : cases) {
    nlohmann::json doc = prosthesis();
    c.mutate(doc);
    const UserError e = broken(c.name, doc);
    INFO(c.name << ": " << e.what());
    CHECK(e.pointer() == c.pointer);
    CHECK(std::string(e.what()).find(c.name) != std::string::npos);  // the file name
    CHECK(std::string(e.what()).find(c.words) != std::string::npos);
    const Run r = run_rpbc(
        "validate " + shell_quote((cli_temp_dir() / (std::string(c.name) + ".json")).string()));
    CHECK(r.exit_code == 2);
    CHECK(r.err.find(c.pointer) != std::string::npos);
  }
}

TEST_CASE("a missing model file is a UserError naming it", "[model][loader]") {
  const UserError e = user_error_of([] { model::load_model_file("/nonexistent/robot.json"); });
  CHECK(std::string(e.what()).find("/nonexistent/robot.json") != std::string::npos);
}
