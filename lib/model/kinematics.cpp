#include "model/kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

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
      pW(dof),
      pV(dof),
      pf(dof),
      pG(dof),
      pParams(dof),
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
  ws.spatial_valid = true;
  if (model.planar.enabled) update_planar_transforms(model, ws);
}

void update_planar_kinematics(const Model& model, Workspace& ws, const VectorN& q) {
  if (!model.planar.enabled) throw std::logic_error("update_planar_kinematics: not a planar chain");
  ws.q = q;
  ws.velocities_valid = false;
  ws.spatial_valid = false;
  for (int i = 0; i < model.dof(); ++i)
    if (model.joints[i].type == JointType::Revolute)
      ::sincos(q[i], &ws.joint_sin[i], &ws.joint_cos[i]);
  update_planar_transforms(model, ws);
}

void update_kinematics_as_needed(const Model& model, Workspace& ws, const VectorN& q,
                                 bool need_3d) {
  if (model.planar.enabled && !need_3d)
    update_planar_kinematics(model, ws, q);
  else
    update_kinematics(model, ws, q);
}

namespace {

void require_spatial(const Workspace& ws, const char* what) {
  if (!ws.spatial_valid)
    throw std::logic_error(std::string(what) +
                           ": the workspace holds planar kinematics only (update_kinematics)");
}

// The point in base plane coordinates (x, y) and along n (h), from the plane-frame poses.
void planar_point(const planar::Structure& ps, const Workspace& ws, int body,
                  const Vec3& local_point, double& x, double& y, double& h) {
  if (!ws.planar_valid)
    throw std::logic_error("point kinematics: the workspace holds no kinematics yet");
  const auto& B = ps.basis[static_cast<std::size_t>(body)];
  const double px = B.col(0).dot(local_point), py = B.col(1).dot(local_point);
  const planar::WorldPose& P = ws.pW[body];
  x = P.ox + P.W00 * px + P.W01 * py;
  y = P.oy + P.W10 * px + P.W11 * py;
  h = ps.offset_n[static_cast<std::size_t>(body)] +
      ps.normal[static_cast<std::size_t>(body)].dot(local_point);
}

}  // namespace

Vec3 point_position(const Workspace& ws, int body, const Vec3& local_point) {
  require_spatial(ws, "point_position");
  return ws.p_world[body] + ws.R_world[body] * local_point;
}

Vec3 point_position(const Model& model, const Workspace& ws, int body, const Vec3& local_point) {
  if (!model.planar.enabled) return point_position(ws, body, local_point);
  const planar::Structure& ps = model.planar;
  double x, y, h;
  planar_point(ps, ws, body, local_point, x, y, h);
  return ps.basis_world.col(0) * x + ps.basis_world.col(1) * y + ps.normal_world * h;
}

double point_height(const Model& model, const Workspace& ws, int body, const Vec3& local_point) {
  if (!model.planar.enabled) return point_position(ws, body, local_point).z();
  const planar::Structure& ps = model.planar;
  double x, y, h;
  planar_point(ps, ws, body, local_point, x, y, h);
  // point_position's z row, in its order.
  return ps.basis_world(2, 0) * x + ps.basis_world(2, 1) * y + ps.normal_world.z() * h;
}

void point_jacobian(const Model& model, const Workspace& ws, int body, const Vec3& local_point,
                    Jacobian3& J) {
  if (model.planar.enabled) {
    // In the plane: a revolute joint moves the point by σq̇ n×(p − o_j), n×(x, y) = (−y, x); a
    // prismatic one along its axis, W_j S_j.
    const planar::Structure& ps = model.planar;
    J.setZero(3, model.dof());
    double x, y, h;
    planar_point(ps, ws, body, local_point, x, y, h);
    for (int j = 0; j <= body; ++j) {
      const planar::WorldPose& P = ws.pW[j];
      const planar::Vec3p& S = ps.S[static_cast<std::size_t>(j)];
      double jx, jy;
      if (model.joints[j].type == JointType::Revolute) {
        jx = -S.w * (y - P.oy);
        jy = S.w * (x - P.ox);
      } else {
        jx = P.W00 * S.x + P.W01 * S.y;
        jy = P.W10 * S.x + P.W11 * S.y;
      }
      J.col(j) = ps.basis_world.col(0) * jx + ps.basis_world.col(1) * jy;
    }
    return;
  }
  J.setZero(3, model.dof());
  const Vec3 p = point_position(ws, body, local_point);
  for (int j = 0; j <= body; ++j) {
    const Vec3 z = joint_axis_world(model, ws, j);
    J.col(j) = model.joints[j].type == JointType::Revolute ? Vec3(z.cross(p - ws.p_world[j])) : z;
  }
}

void point_jacobian_derivative(const Model& model, const Workspace& ws, int body,
                               const Vec3& local_point, const VectorN& qd, Jacobian3& Jdot) {
  require_spatial(ws, "point_jacobian_derivative");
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
