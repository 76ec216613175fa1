// Every fuzz seed and every past fuzzer finding, replayed through the fuzzed loaders in the
// normal suite: each must end as a valid object or a rpbc::UserError, nothing else.
#include <catch2/catch.hpp>
#include <filesystem>

#include "fuzz/fuzz_entry.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using rpbc::test::read_all_text;
using rpbc::test::source_path;

namespace {
std::vector<fs::path> files_in(const fs::path& dir, const std::string& extension) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && (extension.empty() || e.path().extension() == extension) &&
        e.path().filename() != ".keep")
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

template <class Entry>
int replay(const std::vector<fs::path>& files, Entry entry) {
  for (const auto& f : files) {
    INFO(f.string());
    CHECK_NOTHROW(entry(read_all_text(f)));
  }
  return static_cast<int>(files.size());
}
}  // namespace

TEST_CASE("fuzz: the spec loader survives its seeds and past findings", "[fuzz]") {
  auto files = files_in(source_path("experiments"), ".json");
  const auto found = files_in(source_path("tests/fuzz/regressions/spec"), "");
  files.insert(files.end(), found.begin(), found.end());
  CHECK(replay(files, rpbc::fuzz::spec_input) >= 5);
}

TEST_CASE("fuzz: the model loader survives its seeds and past findings", "[fuzz]") {
  auto files = files_in(source_path("experiments/models"), ".json");
  const auto found = files_in(source_path("tests/fuzz/regressions/model"), "");
  files.insert(files.end(), found.begin(), found.end());
  CHECK(replay(files, rpbc::fuzz::model_input) >= 3);
}

TEST_CASE("fuzz: the gait CSV reader survives its seeds and past findings", "[fuzz]") {
  auto files = files_in(source_path("experiments/data"), ".csv");
  const auto found = files_in(source_path("tests/fuzz/regressions/gait_csv"), "");
  files.insert(files.end(), found.begin(), found.end());
  CHECK(replay(files, rpbc::fuzz::gait_csv_input) >= 1);
}
