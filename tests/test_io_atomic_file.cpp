#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "io/atomic_file.hpp"
#include "spec/error.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using rpbc::io::AtomicFile;
using rpbc::io::write_file_atomically;

namespace {

using rpbc::test::ScratchDir;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

// A full disk, simulated with a file-size limit: write(2) fails with EFBIG (SIGXFSZ ignored)
// until the limit goes out of scope.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &old_) == 0);
    rlimit small = old_;
    small.rlim_cur = bytes;
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    ::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

}  // namespace

TEST_CASE("io: atomic write then read back", "[io]") {
  ScratchDir dir("atomic_write");
  const fs::path target = dir.path / "out.txt";
  std::string content(200000, 'x');  // larger than the stream buffer
  content += "\nend\n";
  write_file_atomically(target, content);
  CHECK(slurp(target) == content);
  CHECK(entries(dir.path) == 1);  // no temp file left behind
}

TEST_CASE("io: uncommitted AtomicFile leaves no file and no temp", "[io]") {
  ScratchDir dir("atomic_uncommitted");
  const fs::path target = dir.path / "out.txt";
  {
    AtomicFile f(target);
    f.stream() << "half-written";
    CHECK(fs::exists(f.temp_path()));
    CHECK(f.temp_path().parent_path() == dir.path);
  }
  CHECK_FALSE(fs::exists(target));
  CHECK(entries(dir.path) == 0);
}

TEST_CASE("io: AtomicFile commit replaces an existing file", "[io]") {
  ScratchDir dir("atomic_replace");
  const fs::path target = dir.path / "out.txt";
  write_file_atomically(target, "old content that is longer\n");
  {
    AtomicFile f(target);
    f.stream() << "new\n";
    CHECK(slurp(target) == "old content that is longer\n");  // untouched until commit
    f.commit();
  }
  CHECK(slurp(target) == "new\n");
  CHECK(entries(dir.path) == 1);
}

TEST_CASE("io: AtomicFile in a missing directory is a UserError naming the path", "[io]") {
  ScratchDir dir("atomic_missing_dir");
  const fs::path target = dir.path / "no_such_dir" / "out.txt";
  try {
    AtomicFile f(target);
    FAIL("expected a UserError");
  } catch (const rpbc::UserError& e) {
    CHECK(e.file() == target.string());
    CHECK_THAT(e.message(), Catch::Contains("No such file or directory"));
  }
}

TEST_CASE("io: AtomicFile in an unwritable directory is a UserError", "[io]") {
  ScratchDir dir("atomic_unwritable");
  // Root ignores permission bits, so use a directory the kernel refuses files in.
  fs::path target = dir.path / "ro" / "out.txt";
  if (::geteuid() == 0) {
    target = "/proc/self/out.txt";
  } else {
    fs::create_directory(target.parent_path());
    fs::permissions(target.parent_path(), fs::perms::owner_read | fs::perms::owner_exec);
  }
  CHECK_THROWS_AS(write_file_atomically(target, "x"), rpbc::UserError);
  if (::geteuid() != 0) fs::permissions(target.parent_path(), fs::perms::owner_all);
}

TEST_CASE("io: a failed write on commit is a UserError and leaves no file", "[io]") {
  ScratchDir dir("atomic_write_fails");
  const fs::path target = dir.path / "out.txt";
  bool threw = false;
  {
    const FileSizeLimit limit(1024);
    try {
      write_file_atomically(target, std::string(100000, 'x'));
    } catch (const rpbc::UserError& e) {
      threw = true;
      CHECK(e.file() == target.string());
    }
  }
  CHECK(threw);
  CHECK_FALSE(fs::exists(target));
  CHECK(entries(dir.path) == 0);
}

TEST_CASE("io: staged files replace their targets together or not at all", "[io]") {
  ScratchDir dir("staged_files");
  const fs::path a = dir.path / "a.csv", b = dir.path / "manifest.json";
  write_file_atomically(a, "old a\n");
  write_file_atomically(b, "old b\n");
  SECTION("the second file's write fails: the first target keeps its older content") {
    bool threw = false;
    {
      const FileSizeLimit limit(1024);
      try {
        rpbc::io::StagedFiles staged;
        staged.add(a, "new a\n");                 // fits
        staged.add(b, std::string(100000, 'x'));  // does not: thrown before any rename
        staged.commit();
      } catch (const rpbc::UserError& e) {
        threw = true;
        CHECK(e.file() == b.string());
      }
    }
    CHECK(threw);
    CHECK(slurp(a) == "old a\n");
    CHECK(slurp(b) == "old b\n");
    CHECK(entries(dir.path) == 2);  // the temporaries are gone
  }
  SECTION("committed: both have the new content; not committed: neither") {
    {
      rpbc::io::StagedFiles staged;
      staged.add(a, "new a\n");
      auto streamed = std::make_unique<AtomicFile>(b);
      streamed->stream() << "new b\n";
      staged.add(std::move(streamed));
      CHECK(slurp(a) == "old a\n");  // nothing replaced before commit()
      CHECK(entries(dir.path) == 4);
      staged.commit();
    }
    CHECK(slurp(a) == "new a\n");
    CHECK(slurp(b) == "new b\n");
    {
      rpbc::io::StagedFiles abandoned;
      abandoned.add(a, "newer a\n");
    }
    CHECK(slurp(a) == "new a\n");
    CHECK(entries(dir.path) == 2);
  }
}

TEST_CASE("io: a failed prepare is final: neither a retry nor commit renames the file", "[io]") {
  ScratchDir dir("atomic_prepare_fails");
  const fs::path target = dir.path / "out.txt";
  AtomicFile file(target);
  file.stream() << std::string(100000, 'x');
  {
    const FileSizeLimit limit(1024);
    CHECK_THROWS_AS(file.prepare(), rpbc::UserError);
  }
  CHECK_THROWS_AS(file.prepare(), rpbc::UserError);  // the limit is gone; the content is not
  CHECK_THROWS_AS(file.commit(), rpbc::UserError);
  CHECK_FALSE(fs::exists(target));
}

TEST_CASE("io: AtomicFile::stream after prepare is a logic error", "[io]") {
  ScratchDir dir("atomic_prepare");
  AtomicFile file(dir.path / "out.txt");
  file.stream() << "x";
  file.prepare();
  CHECK_THROWS_AS(file.stream(), std::logic_error);
  file.commit();
  CHECK(slurp(dir.path / "out.txt") == "x");
}

TEST_CASE("io: AtomicFile takes another name when a killed run's temporary has its own", "[io]") {
  // A container's pid repeats on every start: a temporary left by a killed run can carry the
  // very name this process would pick next. It must be passed over, not fail nor be reused.
  ScratchDir dir("atomic_stale_name");
  const fs::path target = dir.path / "summary.json";
  std::string next;
  {
    AtomicFile probe(target);  // learn this process's next counter; removed uncommitted
    next = probe.temp_path().string();
  }
  const std::string prefix = next.substr(0, next.rfind('.') + 1);
  const long counter = std::stol(next.substr(next.rfind('.') + 1));
  for (long k = counter + 1; k <= counter + 20; ++k)
    std::ofstream(prefix + std::to_string(k)) << "stale " << k;
  write_file_atomically(target, "new\n");
  CHECK(slurp(target) == "new\n");
  for (long k = counter + 1; k <= counter + 20; ++k)
    CHECK(slurp(prefix + std::to_string(k)) == "stale " + std::to_string(k));
}

TEST_CASE("io: temporary names are <name>.tmp.<pid>.<n>", "[io]") {
  using rpbc::io::is_temporary_name;
  CHECK(is_temporary_name("summary.json.tmp.123.0"));
  CHECK(is_temporary_name("samples.csv.tmp.4.17"));
  CHECK_FALSE(is_temporary_name("summary.json"));
  CHECK_FALSE(is_temporary_name("notes.tmp.txt"));
  CHECK_FALSE(is_temporary_name("x.tmp.12.a"));
  CHECK_FALSE(is_temporary_name("x.tmp.12."));
  CHECK_FALSE(is_temporary_name(".tmp.1.2"));
}
