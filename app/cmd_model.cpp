// `rpbc model MODEL.json [--q …] [--qd …] [--v …] [--a …] [--state FILE]`: prints the model
// summary, its parameter sets, and every dynamics term at one state, as JSON, so a robot can
// be inspected and rpbc cross-checked against other code.
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "model/regressor.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"

namespace rpbc::cli {
namespace {

struct ModelOptions {
  std::string file, state_file;
  std::vector<double> q, qd, v, a;
};

template <class Matrix>
nlohmann::json matrix_json(const Matrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

template <class Vector>
nlohmann::json vector_json(const Vector& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

VectorN to_vector(const std::vector<double>& values, int n, const std::string& what,
                  const std::string& source) {
  if (values.empty()) return VectorN::Zero(n);
  if (static_cast<int>(values.size()) != n)
    throw UserError(
        source, what,
        "expected " + std::to_string(n) + " values, got " + std::to_string(values.size()),
        "one value per joint, in joint order");
  VectorN out(n);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(values[i]))
      throw UserError(source, what + "/" + std::to_string(i), "is not a finite number",
                      "give one finite value per joint");
    out[i] = values[i];
  }
  return out;
}

int run_model(ModelOptions& o) {
  const model::Model m = model::load_model_file(o.file);
  const int n = m.dof();
  std::string source = "command line";
  if (!o.state_file.empty()) {
    const nlohmann::json s = spec::load_json_file(o.state_file);
    source = o.state_file;
    for (auto it = s.begin(); it != s.end(); ++it) {
      auto read = [&](std::vector<double>& dst) {
        if (!it->is_array())
          throw UserError(source, "/" + it.key(), "expected an array of numbers");
        dst.clear();
        for (std::size_t i = 0; i < it->size(); ++i) {
          if (!(*it)[i].is_number())
            throw UserError(source, "/" + it.key() + "/" + std::to_string(i), "expected a number");
          dst.push_back((*it)[i].get<double>());
        }
      };
      if (it.key() == "q")
        read(o.q);
      else if (it.key() == "qd")
        read(o.qd);
      else if (it.key() == "v")
        read(o.v);
      else if (it.key() == "a")
        read(o.a);
      else
        throw UserError(source, "/" + it.key(), "unknown key \"" + it.key() + "\"",
                        "keys: q, qd, v, a");
    }
  }
  const VectorN q = to_vector(o.q, n, "/q", source), qd = to_vector(o.qd, n, "/qd", source);
  // v and a default to q̇ and 0: then Y·Θ is the inverse dynamics C q̇ + g + R.
  const VectorN v = o.v.empty() ? qd : to_vector(o.v, n, "/v", source);
  const VectorN a = to_vector(o.a, n, "/a", source);

  const model::Parameterization params = [&] {
    try {
      return model::make_parameterization(m);
    } catch (const UserError& e) {
      throw UserError(o.file, e.pointer(), e.message(), e.hint());
    }
  }();
  const ParamVector pi = model::standard_parameters(m, params.layout);
  const ParamVector theta = model::base_from_standard(params.base, pi);
  model::Workspace ws(m);
  model::update_kinematics(m, ws, q);
  MatrixN M, C;
  VectorN g, spring, R, tau;
  RegressorMatrix Y, Yb;
  model::mass_matrix(m, pi, ws, M);
  model::coriolis_matrix(m, params.layout, pi, ws, qd, C);
  model::gravity_torque(m, params.layout, pi, ws, g);  // gravity + springs
  model::spring_torque(m, params.layout, pi, ws, spring);
  model::friction_torque(m, params.layout, pi, qd, R);
  model::slotine_li_torque(m, params.layout, pi, ws, qd, v, a, tau);
  model::base_regressor(m, params, ws, qd, v, a, Y, Yb);

  nlohmann::json out;
  out["model"] = {{"name", m.name}, {"dof", n}, {"description", m.description}};
  // A planar chain runs its dynamics passes in the plane (model/planar.hpp).
  out["model"]["planar"] = m.planar.enabled;
  if (m.planar.enabled) {
    const Vec3& normal = m.planar.normal_world;
    out["model"]["plane_normal"] = {normal.x(), normal.y(), normal.z()};
  }
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& j : m.joints)
    joints.push_back({{"name", j.name},
                      {"type", j.type == model::JointType::Revolute ? "revolute" : "prismatic"}});
  out["joints"] = joints;
  nlohmann::json std_params = nlohmann::json::array();
  for (int k = 0; k < params.layout.size; ++k)
    std_params.push_back({{"name", params.layout.names[k]}, {"value", pi[k]}});
  nlohmann::json base_params = nlohmann::json::array();
  for (int k = 0; k < params.base.size(); ++k)
    base_params.push_back({{"name", params.base.names[k]},
                           {"expression", params.base.expressions[k]},
                           {"value", theta[k]}});
  out["standard_parameters"] = std_params;
  out["base_parameters"] = base_params;
  out["state"] = {
      {"q", vector_json(q)}, {"qd", vector_json(qd)}, {"v", vector_json(v)}, {"a", vector_json(a)}};
  out["M"] = matrix_json(M);
  out["C"] = matrix_json(C);
  out["g"] = vector_json(g);
  out["spring"] = vector_json(spring);
  out["g_doc"] =
      "g is the whole potential force: gravity plus the joint springs' spring = "
      "k_s (q - q_rest), which is also listed alone";
  out["R"] = vector_json(R);
  out["tau"] = vector_json(tau);
  out["tau_doc"] = "M a + C v + g + R = Y theta_standard = Y_base theta_base";
  out["Y"] = matrix_json(Y);
  out["Y_base"] = matrix_json(Yb);
  nlohmann::json points = nlohmann::json::array();
  Jacobian3 J, Jdot;
  for (const auto& cp : m.contact_points) {
    model::point_jacobian(m, ws, cp.body, cp.position, J);
    model::point_jacobian_derivative(m, ws, cp.body, cp.position, qd, Jdot);
    points.push_back({{"name", cp.name},
                      {"link", m.joints[cp.body].name},
                      {"position", vector_json(model::point_position(ws, cp.body, cp.position))},
                      {"jacobian", matrix_json(J)},
                      {"jacobian_derivative", matrix_json(Jdot)}});
  }
  out["contact_points"] = points;
  // JSON has no NaN or infinity (they would print as null): a state whose dynamics overflow
  // is the user's to change, not a result.
  std::string where;
  const std::function<void(const nlohmann::json&, const std::string&)> find_non_finite =
      [&](const nlohmann::json& node, const std::string& path) {
        if (!where.empty()) return;
        if (node.is_number_float() && !std::isfinite(node.get<double>())) where = path;
        if (node.is_structured())
          for (const auto& [key, value] : node.items()) find_non_finite(value, path + "/" + key);
      };
  find_non_finite(out, "");
  if (!where.empty())
    throw UserError(
        o.state_file.empty() ? std::string() : o.state_file,
        o.state_file.empty() ? "--q/--qd/--v/--a" : "",
        "the dynamics at this state overflow double precision (" + where + " is not finite)",
        "give joint values of physical magnitude");
  std::cout << out.dump(2) << '\n';
  return kExitOk;
}

}  // namespace

void add_model_command(CLI::App& root, Context& ctx) {
  auto o = std::make_shared<ModelOptions>();
  CLI::App* sub = root.add_subcommand(
      "model",
      "Print a model's parameters and its M, C, g (with springs), spring, R, Y and contact "
      "Jacobians at a state");
  sub->add_option("file", o->file, "Model file")->required();
  sub->add_option("--q", o->q, "Joint positions [rad or m], one per joint")->delimiter(',');
  sub->add_option("--qd", o->qd, "Joint velocities")->delimiter(',');
  sub->add_option("--v", o->v, "Reference velocity v of Y(q, qd, v, a) (default: qd)")
      ->delimiter(',');
  sub->add_option("--a", o->a, "Reference acceleration a (default: 0)")->delimiter(',');
  // The state comes from one place: a file and flags together would silently mix the two.
  sub->add_option("--state", o->state_file,
                  "JSON file {\"q\": [...], \"qd\": [...], \"v\": [...], \"a\": [...]} "
                  "(instead of --q, --qd, --v, --a)")
      ->excludes("--q")
      ->excludes("--qd")
      ->excludes("--v")
      ->excludes("--a");
  sub->callback([o, &ctx] { ctx.exit_code = run_model(*o); });
}

}  // namespace rpbc::cli
