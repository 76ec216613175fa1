#include "contact/belt.hpp"

#include <cmath>

#include "model/kinematics.hpp"

namespace rpbc::contact {

void contact_forces(const model::Model& model, model::Workspace& ws, const Environment& env,
                    const VectorN& qd, PointContact* contacts, VectorN& T_e) {
  T_e.setZero(model.dof());
  const BeltParameters& belt = env.belt;
  for (std::size_t k = 0; k < env.points.size(); ++k) {
    const model::ContactPoint& cp = model.contact_points[env.points[k]];
    PointContact& c = contacts[k];
    c.height_m = model::point_height(model, ws, cp.body, cp.position);
    c.penetration_m = std::max(0.0, belt.surface_height_m - c.height_m);
    c.normal_force_N = 0;
    c.tangential_force_N = 0;
    c.lateral_force_N = 0;
    c.velocity.setZero();
    if (c.penetration_m <= 0) continue;  // no force: the Jacobian is not needed
    model::point_jacobian(model, ws, cp.body, cp.position, ws.J);
    // J q̇ and Jᵀ F column by column: Eigen's general matrix-vector kernel, which a 3 × n
    // matrix of runtime width gets, costs more than the arithmetic at this size.
    const int n = model.dof();
    for (int j = 0; j <= cp.body && j < n; ++j) c.velocity += ws.J.col(j) * qd[j];
    c.normal_force_N = belt.stiffness_N_per_m * c.penetration_m +
                       belt.damping_Ns_per_m * std::max(0.0, -c.velocity.z());
    // Slip of the point relative to the belt surface, in the belt plane; friction opposes it
    // with magnitude μ·F_z·tanh(|s|/v_s) (for a sagittal robot s has only an x component).
    const Eigen::Vector2d slip(c.velocity.x() + belt.belt_speed_m_per_s, c.velocity.y());
    const double slip_speed = slip.norm();
    Eigen::Vector2d F_t = Eigen::Vector2d::Zero();
    if (slip_speed > 0)
      F_t = -belt.friction_coefficient * c.normal_force_N *
            std::tanh(slip_speed / belt.slip_velocity_m_per_s) / slip_speed * slip;
    c.tangential_force_N = F_t.x();
    c.lateral_force_N = F_t.y();
    const Vec3 F(F_t.x(), F_t.y(), c.normal_force_N);
    for (int j = 0; j <= cp.body && j < n; ++j) T_e[j] -= ws.J.col(j).dot(F);
  }
}

void contact_gaps(const model::Model& model, const model::Workspace& ws, const Environment& env,
                  double* gaps) {
  for (std::size_t k = 0; k < env.points.size(); ++k) {
    const model::ContactPoint& cp = model.contact_points[env.points[k]];
    gaps[k] = model::point_height(model, ws, cp.body, cp.position) - env.belt.surface_height_m;
  }
}

}  // namespace rpbc::contact
