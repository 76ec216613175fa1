#include "model/parameters.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "model/kinematics.hpp"
#include "model/regressor.hpp"
#include "spec/error.hpp"

namespace rpbc::model {

ParameterLayout make_parameter_layout(const Model& model) {
  static const char* kBodyParamNames[kParamsPerBody] = {"m",   "mx",  "my",  "mz",  "Ixx",
                                                        "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};
  ParameterLayout layout;
  const int n = model.dof();
  layout.n_bodies = n;
  for (int i = 0; i < n; ++i)
    for (const char* p : kBodyParamNames) layout.names.push_back(model.joints[i].name + "." + p);
  int next = kParamsPerBody * n;
  layout.viscous_index.assign(n, -1);
  layout.coulomb_index.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (model.friction[i].has_viscous) {
      layout.viscous_index[i] = next++;
      layout.names.push_back(model.joints[i].name + ".fv");
    }
    if (model.friction[i].has_coulomb) {
      layout.coulomb_index[i] = next++;
      layout.names.push_back(model.joints[i].name + ".fc");
    }
  }
  // Springs after all friction terms: a model without springs keeps its layout.
  layout.spring_index.assign(n, -1);
  for (int i = 0; i < n && i < static_cast<int>(model.springs.size()); ++i) {
    if (!model.springs[i].present) continue;
    layout.spring_index[i] = next;
    next += kMaxSpringPerJoint;
    ++layout.n_springs;
    layout.names.push_back(model.joints[i].name + ".ks");
    layout.names.push_back(model.joints[i].name + ".ks_qrest");
  }
  layout.size = next;
  return layout;
}

ParamVector standard_parameters(const Model& model, const ParameterLayout& layout) {
  ParamVector pi = ParamVector::Zero(layout.size);
  for (int i = 0; i < model.dof(); ++i) {
    const Body& b = model.bodies[i];
    // Parallel-axis theorem: I_o = I_c + m (|c|² 1 − c cᵀ).
    const Mat3 I_o = b.inertia_about_com +
                     b.mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
    auto p = pi.segment<kParamsPerBody>(kParamsPerBody * i);
    p[0] = b.mass;
    p.segment<3>(1) = b.mass * b.com;
    p[4] = I_o(0, 0), p[5] = I_o(0, 1), p[6] = I_o(0, 2);
    p[7] = I_o(1, 1), p[8] = I_o(1, 2), p[9] = I_o(2, 2);
  }
  for (int i = 0; i < model.dof(); ++i) {
    if (layout.viscous_index[i] >= 0) pi[layout.viscous_index[i]] = model.friction[i].viscous;
    if (layout.coulomb_index[i] >= 0) pi[layout.coulomb_index[i]] = model.friction[i].coulomb;
    if (const int k = layout.spring_index[i]; k >= 0) {
      const Spring& s = model.springs[i];
      pi[k] = s.stiffness;
      pi[k + 1] = s.stiffness * s.rest;
    }
  }
  return pi;
}

BaseParameters identify_base_parameters(const Model& model, const ParameterLayout& layout,
                                        int samples, unsigned seed) {
  const int n = model.dof(), p = layout.size;
  if (samples <= 0) samples = std::max(40, 4 * p / std::max(n, 1));
  // Stack the regressor at random states; joint ranges span full turns so no configuration-
  // dependent column is missed.
  Eigen::MatrixXd W(samples * n, p);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0);
  Workspace ws(model);
  VectorN q(n), qd(n), v(n), a(n);
  RegressorMatrix Y;
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < n; ++i) {
      q[i] = model.joints[i].type == JointType::Revolute ? angle(rng) : unit(rng);
      qd[i] = 2 * unit(rng), v[i] = 2 * unit(rng), a[i] = 2 * unit(rng);
    }
    update_kinematics(model, ws, q);
    standard_regressor(model, layout, ws, qd, v, a, Y);
    W.block(s * n, 0, n, p) = Y;
  }
  // The regressor depends on the geometry and gravity alone: entries past double's range
  // (gravity or lengths of 1e154 and up) leave no column to keep.
  if (!std::isfinite(W.squaredNorm()))
    throw UserError("", "",
                    "model \"" + model.name +
                        "\": its dynamics overflow double precision (the regressor at random "
                        "states is not finite)",
                    "check the magnitudes of /gravity, the joint placements and the axes");
  // Greedy, in order: keep column c when it is not in the span of the kept columns.
  const double scale = std::max(W.norm(), 1e-300);
  const double tol = 1e-9;
  BaseParameters base;
  Eigen::MatrixXd Q(W.rows(), 0);  // orthonormal basis of the kept columns
  for (int c = 0; c < p; ++c) {
    Eigen::VectorXd w = W.col(c);
    if (w.norm() <= tol * scale) continue;  // the parameter has no effect at all
    Eigen::VectorXd residual = w - Q * (Q.transpose() * w);
    residual -= Q * (Q.transpose() * residual);  // re-orthogonalise (Gram–Schmidt twice)
    if (residual.norm() <= tol * w.norm()) continue;
    Q.conservativeResize(Eigen::NoChange, Q.cols() + 1);
    Q.col(Q.cols() - 1) = residual.normalized();
    base.independent.push_back(c);
  }
  const int nb = static_cast<int>(base.independent.size());
  if (nb == 0)
    throw UserError("", "",
                    "model \"" + model.name + "\": no parameter has any effect on its dynamics",
                    "a chain needs a mass that moves, or gravity, friction or a spring");
  Eigen::MatrixXd W_base(W.rows(), nb);
  for (int k = 0; k < nb; ++k) W_base.col(k) = W.col(base.independent[k]);
  // K = least-squares coefficients of every standard column on the base columns (identity on
  // the base columns themselves, zero for parameters with no effect).
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W_base);
  base.K = qr.solve(W);
  for (int k = 0; k < nb; ++k) {
    for (int c = 0; c < p; ++c) {
      double& kc = base.K(k, c);  // least-squares noise on exact zeros and ones
      if (std::abs(kc) < 1e-11) kc = 0.0;
      if (std::abs(kc - 1.0) < 1e-12) kc = 1.0;
    }
  }
  for (int k = 0; k < nb; ++k) {
    base.names.push_back(layout.names[base.independent[k]]);
    std::ostringstream expr;
    expr.precision(12);
    bool first = true;
    for (int c = 0; c < p; ++c) {
      const double kc = base.K(k, c);
      if (kc == 0.0) continue;
      if (!first)
        expr << (kc < 0 ? " - " : " + ");
      else if (kc < 0)
        expr << "-";
      if (std::abs(kc) != 1.0) expr << std::abs(kc) << "*";
      expr << layout.names[c];
      first = false;
    }
    base.expressions.push_back(expr.str());
  }
  return base;
}

Parameterization make_parameterization(const Model& model) {
  Parameterization params;
  params.layout = make_parameter_layout(model);
  params.base = identify_base_parameters(model, params.layout);
  make_planar_base_columns(model, params);
  return params;
}

void make_planar_base_columns(const Model& model, Parameterization& params) {
  params.planar_columns.clear();
  params.planar_body_begin.clear();
  const planar::Structure& ps = model.planar;
  if (!ps.enabled) return;
  const ParameterLayout& layout = params.layout;
  const auto& independent = params.base.independent;
  using Slot = PlanarBaseColumn::Slot;
  const int n = model.dof(), p = params.base.size();
  for (int k = 0; k < p; ++k) {
    if (k > 0 && independent[k] <= independent[k - 1])
      throw std::logic_error("make_planar_base_columns: base columns are not ascending");
    const int standard = independent[k];
    PlanarBaseColumn c;
    c.standard = standard;
    if (layout.is_body_parameter(standard)) {
      const int body = standard / kParamsPerBody, slot = standard % kParamsPerBody;
      const Vec3& nb = ps.normal[static_cast<std::size_t>(body)];
      const auto& B = ps.basis[static_cast<std::size_t>(body)];
      c.index = body;
      if (slot == 0) {
        c.slot = Slot::Mass;
        c.unit.m = 1;
      } else if (slot <= 3) {
        c.slot = Slot::FirstMoment;
        c.unit.hx = B(slot - 1, 0), c.unit.hy = B(slot - 1, 1);
      } else {
        // As reduce and expand_gradient: n_x², 2 n_x n_y, 2 n_x n_z, n_y², 2 n_y n_z, n_z².
        const double nx = nb.x(), ny = nb.y(), nz = nb.z();
        const double coefficient[6] = {nx * nx, 2 * nx * ny, 2 * nx * nz,
                                       ny * ny, 2 * ny * nz, nz * nz};
        c.slot = Slot::Inertia;
        c.unit.I = coefficient[slot - 4];
      }
    } else {
      bool found = false;
      for (int i = 0; i < n && !found; ++i) {
        found = true;
        c.index = i;
        if (standard == layout.viscous_index[i]) {
          c.slot = Slot::Viscous;
        } else if (standard == layout.coulomb_index[i]) {
          c.slot = Slot::Coulomb;
        } else if (layout.spring_index[i] >= 0 && standard == layout.spring_index[i]) {
          c.slot = Slot::Stiffness;
        } else if (layout.spring_index[i] >= 0 && standard == layout.spring_index[i] + 1) {
          c.slot = Slot::Preload;
        } else {
          found = false;
        }
      }
      if (!found) throw std::logic_error("make_planar_base_columns: unknown standard parameter");
    }
    params.planar_columns.push_back(c);
  }
  // The body columns come first (ascending standard indices); body i's start at its first one,
  // a body without columns where the next one starts.
  int body_columns = 0;
  for (const PlanarBaseColumn& c : params.planar_columns)
    if (c.slot == Slot::Mass || c.slot == Slot::FirstMoment || c.slot == Slot::Inertia)
      ++body_columns;
  auto& begin = params.planar_body_begin;
  begin.assign(n + 1, body_columns);
  for (int k = body_columns - 1; k >= 0; --k) begin[params.planar_columns[k].index] = k;
  for (int i = n - 1; i >= 0; --i) begin[i] = std::min(begin[i], begin[i + 1]);
}

ParamVector base_from_standard(const BaseParameters& base, const ParamVector& pi) {
  return base.K * pi;
}

Spring spring_from_standard(const ParameterLayout& layout, const ParamVector& pi, int j) {
  const int k = layout.spring_index[j];
  Spring s;
  s.present = true;
  s.stiffness = pi[k];
  s.rest = pi[k] != 0.0 ? pi[k + 1] / pi[k] : 0.0;
  return s;
}

ParamVector standard_from_base(const BaseParameters& base, const ParameterLayout& layout,
                               const ParamVector& theta_base) {
  ParamVector pi = ParamVector::Zero(layout.size);
  for (int k = 0; k < base.size(); ++k) pi[base.independent[k]] = theta_base[k];
  return pi;
}

}  // namespace rpbc::model
