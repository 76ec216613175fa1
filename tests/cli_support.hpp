#pragma once
// Running the rpbc executable from tests: exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rpbc::test {

struct Run {
  int exit_code;
  std::string out, err;
};

inline std::filesystem::path cli_temp_dir() {
  const auto dir =
      std::filesystem::temp_directory_path() / ("rpbc_test_cli_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::filesystem::path write_temp_file(const std::string& name, const std::string& content) {
  const auto path = cli_temp_dir() / name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline Run run_rpbc(const std::string& args) {
  const auto out = cli_temp_dir() / "stdout.txt", err = cli_temp_dir() / "stderr.txt";
  const std::string cmd = shell_quote(RPBC_BINARY) + " " + args + " >" + shell_quote(out.string()) +
                          " 2>" + shell_quote(err.string());
  const int status = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(status));
  return {WEXITSTATUS(status), read_all(out), read_all(err)};
}

// Runs rpbc ARGS --out DIR in the background, sends SIGINT once the shell test `ready` holds
// (polled every 5 ms), and returns its exit code; its stderr is in DIR.err.
inline int interrupt_when(const std::string& args, const std::filesystem::path& dir,
                          const std::string& ready, const std::string& signal = "kill -INT $pid") {
  const std::string script =
      shell_quote(RPBC_BINARY) + " " + args + " --out " + shell_quote(dir.string()) +
      " >/dev/null 2>" + shell_quote(dir.string() + ".err") +
      " & pid=$!; for i in $(seq 1 4000); do " + ready + " && break; sleep 0.005; done; " + signal +
      "; wait $pid; echo $? > " + shell_quote(dir.string() + ".rc");
  REQUIRE(std::system(("bash -c " + shell_quote(script) + " 2>/dev/null").c_str()) == 0);
  return std::stoi(read_all(dir.string() + ".rc"));
}

// A command line that must be refused before any work: exit 2, `expected` in stderr, and
// nothing under its --out, `base`/<its index> (appended to the command line).
struct RefusedCase {
  std::string args, expected;
};
inline void check_refused(const std::vector<RefusedCase>& cases,
                          const std::filesystem::path& base) {
  int i = 0;
  for (const auto& c : cases) {
    const std::filesystem::path out = base / std::to_string(i++);
    const Run r = run_rpbc(c.args + " --out " + shell_quote(out.string()));
    INFO(c.args << "\n" << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.expected));
    CHECK((!std::filesystem::exists(out) || std::filesystem::is_empty(out)));
  }
}

}  // namespace rpbc::test
