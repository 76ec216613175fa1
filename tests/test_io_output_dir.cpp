#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/output_dir.hpp"
#include "spec/error.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using rpbc::io::prepare_output_dir;

namespace {

using rpbc::test::ScratchDir;

const std::vector<std::string> kFiles = {"summary.json", "timeseries.csv"};

}  // namespace

TEST_CASE("io: prepare_output_dir creates the directory and its parents", "[io]") {
  ScratchDir dir("outdir_create");
  const fs::path out = dir.path / "a" / "b";
  prepare_output_dir(out, false, kFiles, "simulate");
  CHECK(fs::is_directory(out));
  CHECK(fs::is_empty(out));  // the write probe is removed
}

TEST_CASE("io: prepare_output_dir refuses existing results without force", "[io]") {
  ScratchDir dir("outdir_existing");
  std::ofstream(dir.path / "summary.json") << "{}\n";
  try {
    prepare_output_dir(dir.path, false, kFiles, "simulate");
    FAIL("expected a UserError");
  } catch (const rpbc::UserError& e) {
    CHECK(e.file() == dir.path.string());
    CHECK_THAT(e.message(), Catch::Contains("already holds results (summary.json)"));
    CHECK_THAT(e.hint(), Catch::Contains("--force"));
  }
}

TEST_CASE("io: prepare_output_dir accepts existing results with force", "[io]") {
  ScratchDir dir("outdir_force");
  std::ofstream(dir.path / "summary.json") << "{}\n";
  CHECK_NOTHROW(prepare_output_dir(dir.path, true, kFiles, "simulate"));
  CHECK(fs::exists(dir.path / "summary.json"));  // overwriting is the writers' job, later
}

TEST_CASE("io: prepare_output_dir ignores unrelated files", "[io]") {
  ScratchDir dir("outdir_unrelated");
  std::ofstream(dir.path / "notes.txt") << "mine\n";
  CHECK_NOTHROW(prepare_output_dir(dir.path, false, kFiles, "simulate"));
}

TEST_CASE("io: prepare_output_dir refuses another command's results, even with force", "[io]") {
  ScratchDir dir("outdir_foreign");
  std::ofstream(dir.path / "samples.csv") << "index\n";
  for (bool force : {false, true}) {
    try {
      prepare_output_dir(dir.path, force, kFiles, "simulate");
      FAIL("a campaign's directory was accepted");
    } catch (const rpbc::UserError& e) {
      CHECK_THAT(e.what(), Catch::Contains("Monte Carlo campaign (samples.csv)"));
      CHECK_THAT(e.what(), Catch::Contains("choose another --out"));
    }
  }
  // The commands that write samples.csv take it; a merge does not take an interrupted
  // campaign's partial log, which only montecarlo --resume continues.
  CHECK_NOTHROW(prepare_output_dir(dir.path, true, {"samples.csv"}, "montecarlo"));
  CHECK_NOTHROW(prepare_output_dir(dir.path, true, {"samples.csv"}, "merge"));
  std::ofstream(dir.path / "samples.csv.partial") << "index\n";
  CHECK_THROWS_AS(prepare_output_dir(dir.path, true, {"samples.csv"}, "merge"), rpbc::UserError);
  CHECK_NOTHROW(prepare_output_dir(dir.path, true, {"samples.csv"}, "montecarlo"));
  // A sweep's point directories mark it too.
  ScratchDir sweep("outdir_foreign_sweep");
  fs::create_directories(sweep.path / "points");
  CHECK_THROWS_AS(prepare_output_dir(sweep.path, true, {"samples.csv"}, "montecarlo"),
                  rpbc::UserError);
  CHECK_NOTHROW(prepare_output_dir(sweep.path, true, {"sweep.csv"}, "sweep"));
}

TEST_CASE("io: a read lock excludes writers, not other readers", "[io]") {
  ScratchDir shard("outdir_read_lock");
  CHECK_NOTHROW(rpbc::io::hold_read_lock(shard.path));
  CHECK_NOTHROW(rpbc::io::hold_read_lock(shard.path));  // a second merge reading it
  ScratchDir running("outdir_read_lock_running");
  rpbc::io::lock_output_dir(running.path);  // a run writing it
  CHECK_THROWS_AS(rpbc::io::hold_read_lock(running.path), rpbc::UserError);
}

TEST_CASE("io: prepare_output_dir rejects a path that is not a directory", "[io]") {
  ScratchDir dir("outdir_notdir");
  const fs::path file = dir.path / "file";
  std::ofstream(file) << "x";
  CHECK_THROWS_AS(prepare_output_dir(file, true, kFiles, "simulate"), rpbc::UserError);
  CHECK_THROWS_AS(prepare_output_dir(file / "sub", true, kFiles, "simulate"), rpbc::UserError);
}

TEST_CASE("io: prepare_output_dir rejects an unwritable directory", "[io]") {
  ScratchDir dir("outdir_unwritable");
  if (::geteuid() == 0) {
    // Root ignores permission bits; /proc/self is a directory nobody can create files in.
    CHECK_THROWS_AS(prepare_output_dir("/proc/self", false, {}, "simulate"), rpbc::UserError);
    return;
  }
  const fs::path ro = dir.path / "ro";
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  CHECK_THROWS_AS(prepare_output_dir(ro, false, kFiles, "simulate"), rpbc::UserError);
  fs::permissions(ro, fs::perms::owner_all);
}

TEST_CASE("io: prepare_output_dir removes a killed run's temporaries once it accepts", "[io]") {
  ScratchDir dir("outdir_stale_temporaries");
  std::ofstream(dir.path / "summary.json") << "{}\n";
  // Pids beyond any pid_max: writers that are dead. This process's own pid: an earlier
  // process's (a container repeats pids). The parent's: a live writer, whose file stays.
  const std::string dead = "summary.json.tmp.999999999.1";
  const std::string own = "manifest.json.tmp." + std::to_string(::getpid()) + ".0";
  const std::string live = "report.xml.tmp." + std::to_string(::getppid()) + ".0";
  for (const auto& f : {dead, own, live}) std::ofstream(dir.path / f) << "half";
  std::ofstream(dir.path / "notes.tmp.txt") << "mine";
  // Refused (results without --force): nothing is touched.
  CHECK_THROWS_AS(prepare_output_dir(dir.path, false, kFiles, "simulate"), rpbc::UserError);
  CHECK(fs::exists(dir.path / dead));
  prepare_output_dir(dir.path, true, kFiles, "simulate");
  CHECK_FALSE(fs::exists(dir.path / dead));
  CHECK_FALSE(fs::exists(dir.path / own));
  CHECK(fs::exists(dir.path / live));
  CHECK(fs::exists(dir.path / "notes.tmp.txt"));
  CHECK(fs::exists(dir.path / "summary.json"));
}
