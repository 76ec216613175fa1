#pragma once
// The manipulator model: an immutable serial chain of revolute and prismatic joints.
// Built once from a model file (model_loader.hpp); every algorithm takes it by const
// reference and keeps its mutable buffers in a Workspace (workspace.hpp).
#include <string>
#include <vector>

#include "model/planar.hpp"
#include "model/spatial.hpp"

namespace rpbc::model {

enum class JointType { Revolute, Prismatic };

struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  // Fixed placement of the joint frame in the parent body frame (for a modified DH row:
  // Rot_x(α)·Trans_x(a)·Rot_z(θ)·Trans_z(d)); the joint then moves about / along `axis`.
  Mat3 placement_rotation = Mat3::Identity();
  Vec3 placement_translation = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();  // unit vector in the joint (= child body) frame
};

// Physical inertial data of the body moved by a joint, in that body's frame.
struct Body {
  double mass = 0;                        // kg
  Vec3 com = Vec3::Zero();                // m, centre of mass in the body frame
  Mat3 inertia_about_com = Mat3::Zero();  // kg·m², about the COM, body axes
};

// Joint friction R(q̇) = f_v·q̇ + f_c·tanh(q̇ / coulomb_velocity): Coulomb friction is
// smoothed so the plant stays Lipschitz; each term is a parameter only when declared.
struct Friction {
  bool has_viscous = false;
  bool has_coulomb = false;
  double viscous = 0;              // N·s/m or N·m·s/rad
  double coulomb = 0;              // N or N·m
  double coulomb_velocity = 0.01;  // m/s or rad/s, smoothing width of the Coulomb term
};

// Parallel joint spring: the generalized force τ_s = k_s (q − q_rest) enters the equation of
// motion like gravity, M q̈ + C q̇ + g(q) + τ_s(q) + R(q̇) + T_e = u, so the spring pushes the
// joint back towards q_rest with −τ_s. Its parameters k_s and k_s·q_rest enter π only when the
// joint declares a spring.
struct Spring {
  bool present = false;
  double stiffness = 0;  // k_s ≥ 0, N·m/rad or N/m
  double rest = 0;       // q_rest, rad or m
};

struct ContactPoint {
  std::string name;
  int body = 0;                  // index of the joint whose body carries the point
  Vec3 position = Vec3::Zero();  // m, in that body's frame
};

struct Model {
  std::string name;
  std::string description;
  std::vector<Joint> joints;
  std::vector<Body> bodies;        // bodies[i] is moved by joints[i]
  std::vector<Friction> friction;  // friction[i] acts at joints[i]
  std::vector<Spring> springs;     // springs[i] acts at joints[i] (may be empty: no springs)
  std::vector<ContactPoint> contact_points;
  Vec3 gravity = Vec3(0, 0, -9.81);  // m/s², in the world (base) frame
  // Set by the loader when the chain is planar: the dynamics passes then run in the plane.
  planar::Structure planar;

  int dof() const { return static_cast<int>(joints.size()); }
  int joint_index(const std::string& joint_name) const;    // -1 when absent
  int contact_index(const std::string& point_name) const;  // -1 when absent
};

}  // namespace rpbc::model
