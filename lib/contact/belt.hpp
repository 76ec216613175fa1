#pragma once
// The compliant treadmill belt of paper Section III (model card "Ground contact").
// Each contact point p penetrating the belt surface by d = max(0, z_belt − z_p) receives
//   F_z = K_belt·d + c_belt·max(0, −ż_p)            (paper Eq. 14, plus optional damping)
//   F_x = −μ·F_z·tanh(s / v_s),  s = ẋ_p + v_belt   (paper Eq. 15, smoothed, opposing slip
//                                                      relative to the belt moving at −v_belt)
// and the joints feel T_e = −Σ_p J_pᵀ F_p (paper Eq. 1 sign convention: M q̈ + … + T_e = u).
// A flat ground is belt_speed = 0; no contact at all is an empty point list.
#include <vector>

#include "model/workspace.hpp"

namespace rpbc::contact {

struct BeltParameters {
  double stiffness_N_per_m = 7.0e4;     // K_belt, per point
  double damping_Ns_per_m = 0.0;        // c_belt, acts only while penetrating and moving down
  double friction_coefficient = 0.5;    // μ
  double slip_velocity_m_per_s = 0.05;  // v_s, smoothing of the friction sign
  double belt_speed_m_per_s = 1.25;     // v_belt; the surface moves at −v_belt along x
  double surface_height_m = 0.0;        // z_belt
};

struct Environment {
  BeltParameters belt;
  std::vector<int> points;  // indices into model.contact_points that touch the belt
};

// Per-point contact quantities at one state, for reports and metrics.
struct PointContact {
  double height_m = 0;  // the point's world z
  Vec3 velocity = Vec3::Zero();
  double penetration_m = 0;
  double normal_force_N = 0;      // F_z ≥ 0
  double tangential_force_N = 0;  // F_x, along the walking direction
  double lateral_force_N = 0;     // F_y (zero for a sagittal-plane robot)
};

// Fills `contacts` (one per environment point) and T_e. Needs update_kinematics for q.
void contact_forces(const model::Model& model, model::Workspace& ws, const Environment& env,
                    const VectorN& qd, PointContact* contacts, VectorN& T_e);

// Signed height of each point above the belt surface (root functions for touchdown/lift-off).
void contact_gaps(const model::Model& model, const model::Workspace& ws, const Environment& env,
                  double* gaps);

}  // namespace rpbc::contact
