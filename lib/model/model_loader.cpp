#include "model/model_loader.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>

#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/planar_dynamics.hpp"
#include "spec/error.hpp"
#include "spec/json_file.hpp"
#include "spec/name_hint.hpp"
#include "spec/schema.hpp"

namespace rpbc::model {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kMaxComDistance_m = 10.0;

Vec3 vec3(const nlohmann::json& j) {
  return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

std::string ptr(const std::string& base, std::size_t i, const std::string& rest = "") {
  return base + "/" + std::to_string(i) + rest;
}

void read_geometry(const nlohmann::json& g, Joint& joint, const std::string& file,
                   const std::string& pointer) {
  if (g.contains("mdh")) {
    const auto& mdh = g["mdh"];
    const double alpha = mdh["alpha_deg"].get<double>() * kDegToRad;
    const double theta = mdh["theta_deg"].get<double>() * kDegToRad;
    const double a = mdh["a"].get<double>(), d = mdh["d"].get<double>();
    // Rot_x(α)·Trans_x(a)·Rot_z(θ)·Trans_z(d): the fixed part of a modified DH row.
    const Mat3 Rx = spatial::axis_rotation(Vec3::UnitX(), alpha);
    const Mat3 Rz = spatial::axis_rotation(Vec3::UnitZ(), theta);
    joint.placement_rotation = Rx * Rz;
    joint.placement_translation = Vec3(a, 0, 0) + Rx * Rz * Vec3(0, 0, d);
    joint.axis = Vec3::UnitZ();
    return;
  }
  const auto& origin = g["origin"];
  const Vec3 rpy = vec3(origin["rpy_deg"]) * kDegToRad;
  joint.placement_rotation = spatial::axis_rotation(Vec3::UnitZ(), rpy.z()) *
                             spatial::axis_rotation(Vec3::UnitY(), rpy.y()) *
                             spatial::axis_rotation(Vec3::UnitX(), rpy.x());
  joint.placement_translation = vec3(origin["xyz"]);
  // Only the direction counts: scaled by its largest entry first, a huge axis is no overflow.
  const Vec3 axis = vec3(g["axis"]);
  const double largest = axis.cwiseAbs().maxCoeff();
  if (!(largest > 0) || !std::isfinite(largest) || !((axis / largest).norm() * largest > 1e-9))
    throw UserError(file, pointer + "/axis", "the joint axis has zero length",
                    "give a direction such as [0, 0, 1]");
  joint.axis = (axis / largest).normalized();
}

Body read_link(const nlohmann::json& l, const std::string& file, const std::string& pointer) {
  Body b;
  b.mass = l["mass"].get<double>();
  b.com = vec3(l["com"]);
  const auto& in = l["inertia"];
  const double Ixx = in["Ixx"], Iyy = in["Iyy"], Izz = in["Izz"];
  const double Ixy = in["Ixy"], Ixz = in["Ixz"], Iyz = in["Iyz"];
  b.inertia_about_com << Ixx, Ixy, Ixz, Ixy, Iyy, Iyz, Ixz, Iyz, Izz;
  if (b.com.stableNorm() > kMaxComDistance_m)
    throw UserError(file, pointer + "/com",
                    "the centre of mass is " + std::to_string(b.com.stableNorm()) +
                        " m from the joint frame origin, outside reason (limit 10 m)",
                    "COM coordinates are in metres, in the link's joint frame");
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(b.inertia_about_com);
  const Vec3 d = eig.eigenvalues();
  const double scale = std::max(1e-12, d.cwiseAbs().maxCoeff());
  if (b.mass > 0 && !(d.minCoeff() > 1e-12 * scale))
    throw UserError(file, pointer + "/inertia",
                    "the inertia tensor is not positive definite (principal moments " +
                        std::to_string(d[0]) + ", " + std::to_string(d[1]) + ", " +
                        std::to_string(d[2]) + " kg·m²)",
                    "inertia is about the centre of mass; products of inertia enter with "
                    "their sign as in [[Ixx, Ixy, Ixz], ...]");
  // A rigid body's principal moments satisfy the triangle inequalities.
  const double slack = 1e-9 * scale;
  if (d[0] + d[1] < d[2] - slack || d[0] + d[2] < d[1] - slack || d[1] + d[2] < d[0] - slack)
    throw UserError(file, pointer + "/inertia",
                    "the principal moments violate the triangle inequality: no rigid body has "
                    "this inertia",
                    "each principal moment must not exceed the sum of the other two");
  if (b.mass == 0 && d.cwiseAbs().maxCoeff() > 0)
    throw UserError(file, pointer + "/mass", "a link of zero mass must have zero inertia");
  return b;
}

}  // namespace

Model build_model(const nlohmann::json& raw, const std::string& file) {
  nlohmann::json doc = raw;
  spec::apply_schema_defaults(doc, "model");
  Model m;
  m.name = doc["name"].get<std::string>();
  m.description = doc["description"].get<std::string>();
  m.gravity = vec3(doc["gravity"]);
  std::set<std::string> names;
  const auto& joints = doc["joints"];
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const auto& jj = joints[i];
    Joint joint;
    joint.name = jj["name"].get<std::string>();
    if (!names.insert(joint.name).second)
      throw UserError(file, ptr("/joints", i, "/name"),
                      "duplicate joint name \"" + joint.name + "\"");
    joint.type = jj["type"] == "revolute" ? JointType::Revolute : JointType::Prismatic;
    read_geometry(jj["geometry"], joint, file, ptr("/joints", i, "/geometry"));
    m.joints.push_back(joint);
    m.bodies.push_back(read_link(jj["link"], file, ptr("/joints", i, "/link")));
    Friction fr;
    if (jj.contains("friction")) {
      const auto& f = jj["friction"];
      fr.has_viscous = f.contains("viscous");
      fr.has_coulomb = f.contains("coulomb");
      fr.viscous = f.value("viscous", 0.0);
      fr.coulomb = f.value("coulomb", 0.0);
      fr.coulomb_velocity = f.value("coulomb_velocity", 0.01);
    }
    m.friction.push_back(fr);
    Spring sp;
    if (jj.contains("spring")) {
      const auto& s = jj["spring"];
      sp.present = true;
      sp.stiffness = s["stiffness"].get<double>();
      sp.rest = s.value("rest", 0.0);
      // The schema says so too; this also guards documents that skipped validation.
      if (!(sp.stiffness >= 0))
        throw UserError(file, ptr("/joints", i, "/spring/stiffness"),
                        "the spring stiffness is negative (" + std::to_string(sp.stiffness) +
                            "): a parallel spring stores energy, it cannot supply it",
                        "give k_s ≥ 0 in N·m/rad (revolute) or N/m (prismatic); the spring "
                        "torque is k_s·(q − rest)");
    }
    m.springs.push_back(sp);
  }
  std::vector<std::string> joint_names(names.begin(), names.end());
  std::set<std::string> point_names;
  const auto& points = doc["contact_points"];
  for (std::size_t i = 0; i < points.size(); ++i) {
    ContactPoint cp;
    cp.name = points[i]["name"].get<std::string>();
    if (!point_names.insert(cp.name).second)
      throw UserError(file, ptr("/contact_points", i, "/name"),
                      "duplicate contact point name \"" + cp.name + "\"");
    const std::string link = points[i]["link"].get<std::string>();
    cp.body = m.joint_index(link);
    if (cp.body < 0) {
      throw UserError(file, ptr("/contact_points", i, "/link"),
                      "no joint named \"" + link + "\" carries a link",
                      spec::name_hint(link, joint_names, "joints"));
    }
    cp.position = vec3(points[i]["position"]);
    m.contact_points.push_back(cp);
  }
  // Every joint must move some inertia, or M(q) is singular and the robot cannot be simulated.
  const ParameterLayout layout = make_parameter_layout(m);
  const ParamVector pi = standard_parameters(m, layout);
  Workspace ws(m);
  VectorN q = VectorN::Zero(m.dof());
  for (int trial = 0; trial < 3; ++trial) {
    for (int i = 0; i < m.dof(); ++i) q[i] = 0.37 * trial * (i + 1);
    update_kinematics(m, ws, q);
    mass_matrix(m, pi, ws, ws.M);
    if (!ws.M.allFinite())  // (the schema's bounds keep every product finite; this says so)
      throw UserError(file, "/joints",
                      "the mass matrix overflows double precision: the masses, inertias and "
                      "lengths are too large together",
                      "give masses in kg, lengths in m and inertias in kg·m²");
    const Eigen::SelfAdjointEigenSolver<MatrixN> eig(ws.M);
    if (!(eig.eigenvalues().minCoeff() > 1e-12 * std::max(1.0, eig.eigenvalues().maxCoeff()))) {
      int worst = 0;
      eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
      throw UserError(file, ptr("/joints", static_cast<std::size_t>(worst)),
                      "the mass matrix is singular: joint \"" + m.joints[worst].name +
                          "\" moves no mass or inertia",
                      "give the links it carries a mass and an inertia about its axis");
    }
  }
  detect_planar_structure(m);
  return m;
}

void check_model_semantics(const nlohmann::json& doc, const std::filesystem::path& file) {
  (void)build_model(doc, file.string());
}

Model load_model_file(const std::filesystem::path& path) {
  const nlohmann::json doc = spec::load_json_file(path);
  // An experiment spec given as a model would fail the schema on its first spec-only key.
  if (doc.is_object() && doc.contains("rpbc_spec") && !doc.contains("rpbc_model"))
    throw WrongFileKind(path.string(), "", "this is an experiment spec, not a model file",
                        "a model file has a top-level \"rpbc_model\" key");
  spec::validate_against_schema(doc, "model", path.string());
  return build_model(doc, path.string());
}

}  // namespace rpbc::model
