// The planar dynamics passes (planar.hpp) against the spatial ones they replace, term by term,
// at random states of every shipped planar model.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <random>

#include "base_products_check.hpp"
#include "model/dynamics.hpp"
#include "model/kinematics.hpp"
#include "model/model_loader.hpp"
#include "model/planar_dynamics.hpp"
#include "model/regressor.hpp"
#include "test_support.hpp"

using namespace rpbc;
using namespace rpbc::model;

namespace {
constexpr int kStates = 50;
constexpr double kTol = 1e-12;  // relative; both paths round differently, nothing else

bool close(const VectorN& a, const VectorN& b) {
  return (a - b).norm() <= kTol * (1.0 + b.norm());
}

// Kinematics of q on both paths of one chain, and M(q) the same on both.
void same_kinematics_and_mass_matrix(const Model& planar_model, const Model& spatial_model,
                                     const ParamVector& pi, Workspace& wp, Workspace& wsp,
                                     const VectorN& q) {
  update_kinematics(planar_model, wp, q);
  update_kinematics(spatial_model, wsp, q);
  MatrixN Mp, Ms;
  mass_matrix(planar_model, pi, wp, Mp);
  mass_matrix(spatial_model, pi, wsp, Ms);
  CHECK((Mp - Ms).norm() <= kTol * Ms.norm());
}

Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
  return Eigen::AngleAxisd(std::uniform_real_distribution<double>(-3.0, 3.0)(rng), axis)
      .toRotationMatrix();
}

// A planar chain R P R R P R in a tilted plane with every frame scrambled: a chain in the
// z = 0 plane (revolute joints about z, prismatic ones along in-plane directions) whose body
// frames are then turned by random rotations G_i (placements G_{i-1}ᵀ P G_i, axes G_iᵀ u, COM
// and inertia and contact points re-expressed) and whose base is turned by Q, with gravity
// out of the plane. Nothing is aligned with a frame axis, so every term of the planar maps is
// exercised.
Model tilted_planar_chain(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Model m;
  m.name = "tilted";
  m.gravity = Vec3(u(rng), u(rng), -9.81);
  const Mat3 Q = random_rotation(rng);
  Mat3 G_parent = Q.transpose();  // the base: world = Q·(canonical)
  const JointType types[] = {JointType::Revolute, JointType::Prismatic, JointType::Revolute,
                             JointType::Revolute, JointType::Prismatic, JointType::Revolute};
  for (int i = 0; i < 6; ++i) {
    const Mat3 G = random_rotation(rng);
    Joint j;
    j.name = std::string("j").append(std::to_string(i));  // (GCC 12 -Wrestrict misfires on "j" + s)
    j.type = types[i];
    const Mat3 P = Eigen::AngleAxisd(u(rng) * 3, Vec3::UnitZ()).toRotationMatrix();  // in-plane
    const Vec3 t(u(rng), u(rng), u(rng));  // an offset along the normal too: allowed
    const Vec3 axis = j.type == JointType::Revolute ? Vec3(0, 0, u(rng) > 0 ? 1 : -1)
                                                    : Vec3(u(rng), u(rng), 0).normalized();
    j.placement_rotation = G_parent.transpose() * P * G;
    j.placement_translation = G_parent.transpose() * t;
    j.axis = G.transpose() * axis;
    m.joints.push_back(j);
    Body b;
    b.mass = 1.0 + u(rng) * 0.5;
    b.com = G.transpose() * Vec3(u(rng), u(rng), u(rng)) * 0.3;
    const Mat3 A = Eigen::Vector3d(0.1 + 0.05 * u(rng), 0.2 + 0.05 * u(rng), 0.3).asDiagonal();
    const Mat3 R = random_rotation(rng);
    b.inertia_about_com = G.transpose() * (R * A * R.transpose()) * G;  // off-diagonal terms
    m.bodies.push_back(b);
    Friction f;
    f.has_viscous = true;
    f.viscous = 0.5;
    m.friction.push_back(f);
    G_parent = G;
  }
  return m;
}
}  // namespace

TEST_CASE("the planar body force's closed form equals its Slotine-Li definition",
          "[model][planar]") {
  // f = I(Ar + ½V×Vr) + ½(V×*(I Vr) + Vr×*(I V)) = G p (planar.hpp), and Gᵀν is the gradient of
  // ν·f in p; with Vr = V, Ar = A, f is the Newton–Euler force I A + V×*(I V).
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  auto motion = [&] { return planar::Vec3p{u(rng), u(rng), u(rng)}; };
  auto close3 = [](const planar::Vec3p& a, const planar::Vec3p& b) {
    const double scale = 1.0 + std::abs(b.w) + std::abs(b.x) + std::abs(b.y);
    return std::abs(a.w - b.w) + std::abs(a.x - b.x) + std::abs(a.y - b.y) <= 1e-14 * scale;
  };
  for (int trial = 0; trial < 200; ++trial) {
    const planar::Vec3p V = motion(), Vr = motion(), Ar = motion(), nu = motion();
    const planar::Params p{u(rng), u(rng), u(rng), u(rng)};
    const planar::Vec3p definition =
        planar::inertia_times(p, Ar + 0.5 * planar::cross_motion(V, Vr)) +
        0.5 * (planar::cross_force(V, planar::inertia_times(p, Vr)) +
               planar::cross_force(Vr, planar::inertia_times(p, V)));
    const auto G = planar::body_force_coefficients(V, Vr, Ar);
    const planar::Vec3p f = planar::body_force(G, p);
    CHECK(close3(f, definition));
    const double nu_f = nu.dot(f);
    CHECK(std::abs(planar::dot(planar::body_force_gradient(G, nu), p) - nu_f) <=
          1e-13 * (1.0 + std::abs(nu_f) + 100.0));
    const planar::Vec3p newton_euler =
        planar::inertia_times(p, Ar) + planar::cross_force(V, planar::inertia_times(p, V));
    CHECK(close3(planar::body_force(planar::body_force_coefficients(V, V, Ar), p), newton_euler));
  }
}

TEST_CASE("planar chains are recognised and the spatial 3-DOF arm is not", "[model][planar]") {
  CHECK(load_model_file(test::model_path("prosthesis_test_robot")).planar.enabled);
  CHECK(load_model_file(test::model_path("prosthesis_test_robot_springs")).planar.enabled);
  CHECK(load_model_file(test::model_path("planar_2link")).planar.enabled);
  CHECK_FALSE(load_model_file(test::model_path("spatial_3dof")).planar.enabled);
}

TEST_CASE("the planar passes equal the spatial ones at random states", "[model][planar]") {
  for (const char* name : test::kShippedModels) {
    const Model planar_model = load_model_file(test::model_path(name));
    if (!planar_model.planar.enabled) continue;
    Model spatial_model = planar_model;
    spatial_model.planar = planar::Structure{};  // the same chain through the spatial passes
    const Parameterization params = make_parameterization(planar_model);
    const ParamVector pi = standard_parameters(planar_model, params.layout);
    Workspace wp(planar_model), wsp(spatial_model);
    std::mt19937_64 rng(21);
    for (int s = 0; s < kStates; ++s) {
      INFO(name << " state " << s);
      const auto x = test::random_state(planar_model, rng);
      same_kinematics_and_mass_matrix(planar_model, spatial_model, pi, wp, wsp, x.q);
      VectorN tp, ts;
      slotine_li_torque(planar_model, params.layout, pi, wp, x.qd, x.v, x.a, tp);
      slotine_li_torque(spatial_model, params.layout, pi, wsp, x.qd, x.v, x.a, ts);
      CHECK(close(tp, ts));
      bias_torque(planar_model, params.layout, pi, wp, x.qd, tp);
      bias_torque(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      gravity_torque(planar_model, params.layout, pi, wp, tp);
      gravity_torque(spatial_model, params.layout, pi, wsp, ts);
      CHECK(close(tp, ts));
      // One forward pass, then Yᵀr, Y·π and the bias reusing its velocities, as the control law.
      reference_pass(planar_model, wp, x.qd, x.v, x.a);
      reference_pass(spatial_model, wsp, x.qd, x.v, x.a);
      ParamVector wpl, wsl;
      regressor_transpose_times(planar_model, params.layout, wp, x.qd, x.a, wpl);
      regressor_transpose_times(spatial_model, params.layout, wsp, x.qd, x.a, wsl);
      CHECK((wpl - wsl).norm() <= kTol * (1.0 + wsl.norm()));
      torque_from_pass(planar_model, params.layout, pi, wp, x.qd, tp);
      torque_from_pass(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      bias_torque_after_pass(planar_model, params.layout, pi, wp, x.qd, tp);
      bias_torque_after_pass(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
    }
  }
}

TEST_CASE("the planar Y transpose r equals the full regressor's transpose times r",
          "[model][planar]") {
  for (const char* name : test::kShippedModels) {
    const Model m = load_model_file(test::model_path(name));
    if (!m.planar.enabled) continue;
    const Parameterization params = make_parameterization(m);
    Workspace ws(m);
    std::mt19937_64 rng(22);
    RegressorMatrix Y;
    ParamVector w;
    for (int s = 0; s < kStates; ++s) {
      INFO(name << " state " << s);
      const auto x = test::random_state(m, rng);
      update_kinematics(m, ws, x.q);
      standard_regressor(m, params.layout, ws, x.qd, x.v, x.a, Y);  // spatial, by columns
      reference_pass(m, ws, x.qd, x.v, x.a);
      regressor_transpose_times(m, params.layout, ws, x.qd, x.a, w);  // r := x.a
      const ParamVector expected = Y.transpose() * x.a;
      CHECK((w - expected).norm() <= 1e-10 * (1.0 + expected.norm()));
    }
  }
}

TEST_CASE("a tilted plane with scrambled frames: the planar passes equal the spatial ones",
          "[model][planar]") {
  std::mt19937_64 rng(23);
  for (int chain = 0; chain < 5; ++chain) {
    Model planar_model = tilted_planar_chain(rng);
    detect_planar_structure(planar_model);
    REQUIRE(planar_model.planar.enabled);
    Model spatial_model = planar_model;
    spatial_model.planar = planar::Structure{};
    const Parameterization params = make_parameterization(planar_model);
    const ParamVector pi = standard_parameters(planar_model, params.layout);
    Workspace wp(planar_model), wsp(spatial_model);
    for (int s = 0; s < 20; ++s) {
      INFO("chain " << chain << " state " << s);
      const auto x = test::random_state(planar_model, rng);
      same_kinematics_and_mass_matrix(planar_model, spatial_model, pi, wp, wsp, x.q);
      VectorN tp, ts;
      bias_torque(planar_model, params.layout, pi, wp, x.qd, tp);
      bias_torque(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      reference_pass(planar_model, wp, x.qd, x.v, x.a);
      reference_pass(spatial_model, wsp, x.qd, x.v, x.a);
      torque_from_pass(planar_model, params.layout, pi, wp, x.qd, tp);
      torque_from_pass(spatial_model, params.layout, pi, wsp, x.qd, ts);
      CHECK(close(tp, ts));
      ParamVector wpl, wsl;
      regressor_transpose_times(planar_model, params.layout, wp, x.qd, x.a, wpl);
      regressor_transpose_times(spatial_model, params.layout, wsp, x.qd, x.a, wsl);
      CHECK((wpl - wsl).norm() <= kTol * (1.0 + wsl.norm()));
    }
  }
}

TEST_CASE("a tilted plane: the base products equal the standard route to the bit",
          "[model][planar]") {
  // Scrambled body frames give every planar unit its general coefficients (2 n_x n_y, …), and
  // friction on every joint gives joint columns; then a base set with gaps: a body without
  // columns, a first moment and a friction term left out.
  std::mt19937_64 rng(31);
  for (int chain = 0; chain < 5; ++chain) {
    INFO("chain " << chain);
    Model m = tilted_planar_chain(rng);
    for (int i = 0; i < m.dof(); ++i) {
      m.friction[i].has_viscous = true, m.friction[i].viscous = 0.5;
      m.friction[i].has_coulomb = i % 2 == 0, m.friction[i].coulomb = 0.2;
    }
    detect_planar_structure(m);
    REQUIRE(m.planar.enabled);
    Parameterization params = make_parameterization(m);
    REQUIRE(params.planar_ready());
    bool general_inertia = false;  // some unit not 0 or 1
    for (const auto& c : params.planar_columns)
      general_inertia |= c.slot == PlanarBaseColumn::Slot::Inertia && c.unit.I != 1.0;
    CHECK(general_inertia);
    test::check_base_products(m, params, rng, 10);
    // The gaps: drop body 3's columns, the first FirstMoment column and the last joint column.
    std::vector<int> kept;
    bool first_moment_dropped = false;
    for (std::size_t k = 0; k < params.base.independent.size(); ++k) {
      const int standard = params.base.independent[k];
      const auto& c = params.planar_columns[k];
      if (c.slot != PlanarBaseColumn::Slot::Viscous && c.slot != PlanarBaseColumn::Slot::Coulomb &&
          c.index == 3)
        continue;
      if (c.slot == PlanarBaseColumn::Slot::FirstMoment && !first_moment_dropped) {
        first_moment_dropped = true;
        continue;
      }
      if (k + 1 == params.base.independent.size()) continue;
      kept.push_back(standard);
    }
    params.base.independent = kept;
    CHECK_FALSE(params.planar_ready());            // stale columns are never used
    test::check_base_products(m, params, rng, 3);  // the general route, on the planar passes
    make_planar_base_columns(m, params);
    REQUIRE(params.planar_ready());
    CHECK(params.planar_body_begin[3] == params.planar_body_begin[4]);
    test::check_base_products(m, params, rng, 10);
  }
}

TEST_CASE("a tilted revolute axis or a prismatic axis along the normal is not planar",
          "[model][planar]") {
  std::mt19937_64 rng(24);
  Model tilted = tilted_planar_chain(rng);
  tilted.joints[3].axis = (tilted.joints[3].axis + Vec3(1e-6, 0, 0)).normalized();
  detect_planar_structure(tilted);
  CHECK_FALSE(tilted.planar.enabled);
  Model along = tilted_planar_chain(rng);
  detect_planar_structure(along);
  REQUIRE(along.planar.enabled);
  along.joints[4].axis = along.planar.normal[4];  // the prismatic joint now leaves the plane
  detect_planar_structure(along);
  CHECK_FALSE(along.planar.enabled);
}

namespace {

// Positions, heights and Jacobians of random points on every body of a planar chain: from the
// plane-frame poses of update_planar_kinematics (and of update_kinematics, which fills them too)
// against the 3D kinematics of the same chain without its planar structure.
void same_point_kinematics(const Model& planar_model, std::mt19937_64& rng, int states) {
  Model spatial_model = planar_model;
  spatial_model.planar = planar::Structure{};
  Workspace wp(planar_model), wfull(planar_model), wsp(spatial_model);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int s = 0; s < states; ++s) {
    const auto x = test::random_state(planar_model, rng);
    update_planar_kinematics(planar_model, wp, x.q);
    update_kinematics(planar_model, wfull, x.q);
    update_kinematics(spatial_model, wsp, x.q);
    for (int body = 0; body < planar_model.dof(); ++body) {
      INFO("state " << s << " body " << body);
      const Vec3 local(u(rng), u(rng), u(rng));
      const Vec3 p = point_position(wsp, body, local);
      CHECK((point_position(planar_model, wp, body, local) - p).norm() <= kTol * (1 + p.norm()));
      CHECK((point_position(planar_model, wfull, body, local) - p).norm() <= kTol * (1 + p.norm()));
      // The height alone has the bits of the whole position's z, on either kind of chain.
      CHECK(point_height(planar_model, wp, body, local) ==
            point_position(planar_model, wp, body, local).z());
      CHECK(point_height(spatial_model, wsp, body, local) == p.z());
      Jacobian3 Jp, Js;
      point_jacobian(planar_model, wp, body, local, Jp);
      point_jacobian(spatial_model, wsp, body, local, Js);
      CHECK((Jp - Js).norm() <= kTol * (1 + Js.norm()));
    }
  }
}

}  // namespace

TEST_CASE("planar point positions and Jacobians equal the 3D ones", "[model][planar]") {
  std::mt19937_64 rng(25);
  for (const char* name : test::kShippedModels) {
    const Model m = load_model_file(test::model_path(name));
    if (!m.planar.enabled) continue;
    INFO(name);
    same_point_kinematics(m, rng, 20);
  }
  for (int chain = 0; chain < 5; ++chain) {  // tilted plane, scrambled frames, offsets along n
    Model m = tilted_planar_chain(rng);
    detect_planar_structure(m);
    REQUIRE(m.planar.enabled);
    INFO("tilted chain " << chain);
    same_point_kinematics(m, rng, 10);
  }
}

TEST_CASE("a workspace with planar kinematics only refuses the 3D functions", "[model][planar]") {
  const Model m = load_model_file(test::model_path("prosthesis_test_robot"));
  const Parameterization params = make_parameterization(m);
  const ParamVector pi = standard_parameters(m, params.layout);
  Workspace ws(m);
  const VectorN q = VectorN::Constant(m.dof(), 0.1), qd = VectorN::Zero(m.dof());
  Jacobian3 J;
  // A workspace no update has filled holds no kinematics of either kind.
  CHECK_THROWS_AS(point_position(m, ws, 1, Vec3::Zero()), std::logic_error);
  CHECK_THROWS_AS(point_jacobian(m, ws, 1, Vec3::Zero(), J), std::logic_error);
  update_planar_kinematics(m, ws, q);
  CHECK_NOTHROW(point_position(m, ws, 1, Vec3::Zero()));
  CHECK_THROWS_AS(point_position(ws, 1, Vec3::Zero()), std::logic_error);
  CHECK_THROWS_AS(point_jacobian_derivative(m, ws, 1, Vec3::Zero(), qd, J), std::logic_error);
  CHECK_THROWS_AS(potential_energy(m, pi, ws), std::logic_error);
  RegressorMatrix Y;
  CHECK_THROWS_AS(standard_regressor(m, params.layout, ws, qd, qd, qd, Y), std::logic_error);
  update_kinematics(m, ws, q);  // the 3D kinematics make them available again
  CHECK_NOTHROW(point_position(ws, 1, Vec3::Zero()));
  CHECK_NOTHROW(potential_energy(m, pi, ws));
  const Model spatial = load_model_file(test::model_path("spatial_3dof"));
  Workspace wsp(spatial);
  CHECK_THROWS_AS(update_planar_kinematics(spatial, wsp, VectorN::Zero(spatial.dof())),
                  std::logic_error);
}
