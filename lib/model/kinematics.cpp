#include "model/kinematics.hpp"

#include <cmath>

#include "model/planar_dynamics.hpp"

namespace rpbc::model {

Workspace::Workspace(const Model& model)
    : dof(model.dof()),
      q(VectorN::Zero(dof)),
      joint_cos(VectorN::Ones(dof)),
      joint_sin(VectorN::Zero(dof)),
      X(dof),
      S(dof),
      R_world(dof),
      p_world(dof),
      V(dof),
      Vr(dof),
      Ar(dof),
      f(dof),
      Phi(dof),
      Ic_params(dof),
      pX(dof),
      pV(dof),
      pVr(dof),
      pAr(dof),
      pf(dof),
      pIc(dof),
      M(dof, dof),
      tau(dof),
      zero(VectorN::Zero(dof)),
      unit(VectorN::Zero(dof)),
      J(3, dof),
      mass_factor(dof) {}

void update_kinematics(const Model& model, Workspace& ws, const VectorN& q) {
  ws.q = q;
  ws.velocities_valid = false;
  Mat3 R_parent = Mat3::Identity();
  Vec3 p_parent = Vec3::Zero();
  for (int i = 0; i < model.dof(); ++i) {
    const Joint& joint = model.joints[i];
    Mat3 R_local = joint.placement_rotation;
    Vec3 r_local = joint.placement_translation;
    const bool axis_is_z = joint.axis.x() == 0 && joint.axis.y() == 0 && joint.axis.z() == 1;
    if (joint.type == JointType::Revolute) ::sincos(q[i], &ws.joint_sin[i], &ws.joint_cos[i]);
    if (joint.type == JointType::Revolute && axis_is_z) {
      // The (modified) DH case: P·Rot_z(q) mixes two columns of P, with one sincos.
      const double c = ws.joint_cos[i], s = ws.joint_sin[i];
      const Mat3& P = joint.placement_rotation;
      R_local.col(0) = P.col(0) * c + P.col(1) * s;
      R_local.col(1) = P.col(1) * c - P.col(0) * s;
      ws.S[i].setZero();
      ws.S[i][2] = 1;
    } else if (joint.type == JointType::Revolute) {
      R_local = R_local * spatial::axis_rotation(joint.axis, ws.joint_cos[i], ws.joint_sin[i]);
      ws.S[i].head<3>() = joint.axis;
      ws.S[i].tail<3>().setZero();
    } else {
      r_local += joint.placement_rotation * (joint.axis * q[i]);
      ws.S[i].head<3>().setZero();
      ws.S[i].tail<3>() = joint.axis;
    }
    ws.X[i].E = R_local.transpose();
    ws.X[i].r = r_local;
    ws.p_world[i] = p_parent + R_parent * r_local;
    ws.R_world[i] = R_parent * R_local;
    R_parent = ws.R_world[i];
    p_parent = ws.p_world[i];
  }
  if (model.planar.enabled) update_planar_transforms(model, ws);
}

Vec3 point_position(const Workspace& ws, int body, const Vec3& local_point) {
  return ws.p_world[body] + ws.R_world[body] * local_point;
}

void point_jacobian(const Model& model, const Workspace& ws, int body, const Vec3& local_point,
                    Jacobian3& J) {
  J.setZero(3, model.dof());
  const Vec3 p = point_position(ws, body, local_point);
  for (int j = 0; j <= body; ++j) {
    const Vec3 z = joint_axis_world(model, ws, j);
    J.col(j) = model.joints[j].type == JointType::Revolute ? Vec3(z.cross(p - ws.p_world[j])) : z;
  }
}

void point_jacobian_derivative(const Model& model, const Workspace& ws, int body,
                               const Vec3& local_point, const VectorN& qd, Jacobian3& Jdot) {
  // Angular velocity ω_j and origin velocity ȯ_j of each body frame, in world coordinates;
  // the joint axis z_j is fixed in body j, so ż_j = ω_j × z_j.
  Jdot.setZero(3, model.dof());
  const Vec3 p = point_position(ws, body, local_point);
  Vec3 omega = Vec3::Zero(), o_dot = Vec3::Zero(), o_prev = Vec3::Zero();
  Vec3 omegas[kMaxDof], o_dots[kMaxDof];
  for (int j = 0; j <= body; ++j) {
    const Vec3 z = joint_axis_world(model, ws, j);
    o_dot += omega.cross(ws.p_world[j] - o_prev);  // carried by the parent's rotation
    if (model.joints[j].type == JointType::Revolute) {
      omega += z * qd[j];
    } else {
      o_dot += z * qd[j];
    }
    omegas[j] = omega;
    o_dots[j] = o_dot;
    o_prev = ws.p_world[j];
  }
  const Vec3 p_dot = o_dots[body] + omegas[body].cross(p - ws.p_world[body]);
  for (int j = 0; j <= body; ++j) {
    const Vec3 z = joint_axis_world(model, ws, j);
    const Vec3 z_dot = omegas[j].cross(z);
    if (model.joints[j].type == JointType::Revolute) {
      Jdot.col(j) = z_dot.cross(p - ws.p_world[j]) + z.cross(p_dot - o_dots[j]);
    } else {
      Jdot.col(j) = z_dot;
    }
  }
}

int Model::joint_index(const std::string& joint_name) const {
  for (int i = 0; i < dof(); ++i)
    if (joints[i].name == joint_name) return i;
  return -1;
}

int Model::contact_index(const std::string& point_name) const {
  for (int i = 0; i < static_cast<int>(contact_points.size()); ++i)
    if (contact_points[i].name == point_name) return i;
  return -1;
}

}  // namespace rpbc::model
