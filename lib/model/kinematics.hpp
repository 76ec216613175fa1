#pragma once
// Forward kinematics of the chain, and position, Jacobian and Jacobian derivative of points
// fixed on its bodies (the contact points of paper Section III). World coordinates.
#include "model/workspace.hpp"

namespace rpbc::model {

// Fills ws.q, ws.joint_cos/sin, ws.X, ws.S, ws.R_world, ws.p_world for configuration q, and on
// a planar chain the plane-frame transforms and poses ws.pX, ws.pW. Call first.
void update_kinematics(const Model& model, Workspace& ws, const VectorN& q);

// The hot path's kinematics of a planar chain: ws.q, ws.joint_cos/sin and the plane-frame
// transforms and poses ws.pX, ws.pW, without the 3D X, S, R_world, p_world (about a third of
// the arithmetic). Enough for the planar dynamics passes and for the point functions that take
// the model; std::logic_error on a chain that is not planar.
void update_planar_kinematics(const Model& model, Workspace& ws, const VectorN& q);

// The cheaper of the two that serves the caller: update_planar_kinematics on a planar chain
// unless need_3d (the regressor, the 3D point functions), else update_kinematics.
void update_kinematics_as_needed(const Model& model, Workspace& ws, const VectorN& q, bool need_3d);

// Position of a point given in the frame of `body`, after update_kinematics.
Vec3 point_position(const Workspace& ws, int body, const Vec3& local_point);
// The same from whichever kinematics the workspace holds: on a planar chain from the plane-frame
// poses (after update_kinematics or update_planar_kinematics), else the 3D ones.
Vec3 point_position(const Model& model, const Workspace& ws, int body, const Vec3& local_point);
// Its world z coordinate alone, with point_position's bits (a contact point's height).
double point_height(const Model& model, const Workspace& ws, int body, const Vec3& local_point);

// J (3×n) with ṗ = J q̇ for the point; columns beyond `body` are zero. On a planar chain from
// the plane-frame poses, as point_position(model, …).
void point_jacobian(const Model& model, const Workspace& ws, int body, const Vec3& local_point,
                    Jacobian3& J);

// J̇ (3×n) for joint velocities qd, so that p̈ = J q̈ + J̇ q̇.
void point_jacobian_derivative(const Model& model, const Workspace& ws, int body,
                               const Vec3& local_point, const VectorN& qd, Jacobian3& Jdot);

// World axis of joint j (after update_kinematics).
inline Vec3 joint_axis_world(const Model& model, const Workspace& ws, int j) {
  return ws.R_world[j] * model.joints[j].axis;
}

}  // namespace rpbc::model
