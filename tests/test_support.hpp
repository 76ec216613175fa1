#pragma once
// Shared helpers for the test suite: paths to shipped files and seeded random states.
#include <filesystem>
#include <random>
#include <string>

#include "model/chain.hpp"

namespace rpbc::test {

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(RPBC_SOURCE_DIR) / relative;
}

inline std::filesystem::path model_path(const std::string& name) {
  return source_path("experiments/models/" + name + ".json");
}

inline const char* const kShippedModels[] = {"prosthesis_test_robot", "planar_2link",
                                             "spatial_3dof"};

struct RandomState {
  VectorN q, qd, v, a;
};

inline RandomState random_state(const model::Model& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = m.dof();
  RandomState s{VectorN(n), VectorN(n), VectorN(n), VectorN(n)};
  for (int i = 0; i < n; ++i) {
    s.q[i] = (m.joints[i].type == model::JointType::Revolute ? 3.0 : 0.3) * u(rng);
    s.qd[i] = 2 * u(rng), s.v[i] = 2 * u(rng), s.a[i] = 5 * u(rng);
  }
  return s;
}

}  // namespace rpbc::test
