#pragma once
// Shared helpers for the test suite: paths to shipped files and seeded random states.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>

#include "model/chain.hpp"
#include "spec/error.hpp"

namespace rpbc::test {

inline std::filesystem::path source_path(const std::string& relative) {
  return std::filesystem::path(RPBC_SOURCE_DIR) / relative;
}

inline std::filesystem::path model_path(const std::string& name) {
  return source_path("experiments/models/" + name + ".json");
}

inline const char* const kShippedModels[] = {"prosthesis_test_robot", "planar_2link",
                                             "spatial_3dof", "prosthesis_test_robot_springs"};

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

inline std::string read_all_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// How often `needle` occurs in `text` (overlapping occurrences counted).
inline std::size_t count_occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// A fresh directory per test case, removed afterwards.
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("rpbc_test_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() { std::filesystem::remove_all(path); }
};

// The UserError that f() throws; fails the test when it throws none.
template <class F>
UserError user_error_of(F&& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e;
  }
  FAIL("expected a rpbc::UserError");
  throw std::logic_error("unreachable");
}

}  // namespace rpbc::test
