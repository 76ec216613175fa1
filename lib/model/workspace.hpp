#pragma once
// Every mutable buffer the model algorithms need, sized once for one model. One workspace per
// thread: the model stays const and shared, so campaigns run without locks.
#include <algorithm>
#include <vector>

#include "model/chain.hpp"
#include "model/mass_factor.hpp"

namespace rpbc::model {

struct Workspace {
  explicit Workspace(const Model& model);

  int dof = 0;
  // Kinematics, filled by update_kinematics(): the configuration q itself (for the joint
  // springs), the parent→body transform of each joint, its motion subspace S (body
  // coordinates), and the body pose in the world frame (update_planar_kinematics fills only q,
  // the joint sines and cosines and the planar pX, pW).
  VectorN q;
  VectorN joint_cos, joint_sin;  // cos q_i, sin q_i of the revolute joints
  std::vector<spatial::Transform> X;
  std::vector<Vec6> S;
  std::vector<Mat3> R_world;
  std::vector<Vec3> p_world;
  // False after update_planar_kinematics, which leaves X, S, R_world and p_world stale: the 3D
  // point functions and passes then refuse the workspace (they throw std::logic_error).
  bool spatial_valid = false;
  // True once either update has filled the plane-frame transforms and poses (planar chains):
  // it guards against a workspace never updated, not against one updated at another q.
  bool planar_valid = false;
  // Recursive passes: velocity V (with q̇), reference velocity Vr (with v), reference
  // acceleration Ar (with a, including gravity), body force f.
  std::vector<Vec6> V, Vr, Ar, f;
  std::vector<spatial::BodyRegressor> Phi;
  std::vector<spatial::BodyParams> Ic_params;  // composite inertias (CRBA), as parameters
  // The same for a planar chain (planar.hpp), in each body's plane frame: transforms and poses
  // (from update_kinematics or update_planar_kinematics), V, the coefficients of the Slotine–Li
  // body force of V, Vr and Ar (planar.hpp, from the reference pass), the bias pass's body
  // forces.
  std::vector<planar::Transform> pX;
  std::vector<planar::WorldPose> pW;  // each body's plane frame in the base's
  std::vector<planar::Vec3p> pV, pf;
  std::vector<planar::BodyForceCoefficients> pG;
  // The q̇ from which the body velocities that the Newton–Euler bias reads (pV on a planar
  // chain, else V) were last computed, at the current kinematics (update_kinematics forgets
  // it). The plant's bias after a law's reference pass reuses them only if they are of its q̇.
  VectorN velocities_qd;
  bool velocities_valid = false;
  void mark_velocities(const VectorN& qd) {
    velocities_qd = qd;
    velocities_valid = true;
  }
  bool velocities_are(const VectorN& qd) const {
    return velocities_valid && velocities_qd.size() == qd.size() &&
           std::equal(qd.begin(), qd.end(), velocities_qd.begin());
  }
  std::vector<planar::Params> pParams;  // bodies' planar parameters (base_torque_from_pass)
  ParamVector standard_scratch;         // a standard vector (the base products' general route)
  // Joint-space buffers.
  MatrixN M;
  VectorN tau, zero, unit;
  Jacobian3 J;
  MassMatrixFactor mass_factor;  // M is symmetric positive definite: Cholesky, no pivoting
};

}  // namespace rpbc::model
