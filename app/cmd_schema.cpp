// `rpbc schema [NAME]`: prints an embedded JSON Schema, the reference for writing input files.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "spec/schema.hpp"

namespace rpbc::cli {
namespace {

int run_schema(const std::string& name) {
  if (name.empty()) {
    for (const auto& n : spec::schema_names()) std::cout << n << '\n';
    return kExitOk;
  }
  spec::schema_json(name);  // throws UserError listing the valid names
  // ordered_json keeps the authors' key order, which reads better than sorted keys.
  std::cout << nlohmann::ordered_json::parse(spec::embedded_schemas().at(name)).dump(2) << '\n';
  return kExitOk;
}

}  // namespace

void add_schema_command(CLI::App& root, Context& ctx) {
  auto name = std::make_shared<std::string>();
  CLI::App* sub = root.add_subcommand(
      "schema", "Print the JSON Schema of a file format (without NAME: list the names)");
  sub->add_option("name", *name, "Schema name, e.g. model or spec");
  sub->callback([name, &ctx] { ctx.exit_code = run_schema(*name); });
}

}  // namespace rpbc::cli
