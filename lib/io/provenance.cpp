#include "io/provenance.hpp"

#include <chrono>
#include <ctime>
#include <rpbc/version.hpp>

namespace rpbc::io {

nlohmann::json provenance() {
  return {{"rpbc_version", kVersion},
          {"git_commit", kGitCommit},
          {"compiler", kCompiler},
          {"build_type", kBuildType}};
}

std::string utc_timestamp_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return std::string(buf, n);
}

}  // namespace rpbc::io
