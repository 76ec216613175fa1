#include "io/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <system_error>

#include "io/atomic_file.hpp"
#include "spec/error.hpp"

namespace rpbc::io {

namespace fs = std::filesystem;

namespace {

bool exists_no_follow(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));  // a dangling symlink still counts
}

// Permission bits do not tell the whole story (root, read-only mounts, ACLs): try it.
void check_writable(const fs::path& dir) {
  const fs::path probe = dir / (".rpbc-write-probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw UserError(dir.string(), "",
                    std::string("output directory is not writable: ") + std::strerror(errno));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

// Opens `dir` and takes the flock `operation` (LOCK_SH or LOCK_EX, non-blocking) on it. The
// descriptor stays open, so the lock is held, until the process exits. Returns 0, or the errno
// of the failed open (as a negative number) or flock (the descriptor closed again).
int open_and_lock(const fs::path& dir, int operation) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return -errno;
  if (::flock(fd, operation | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    return err;
  }
  return 0;
}

}  // namespace

void hold_read_lock(const fs::path& dir) {
  // An unreadable directory has no lock to learn from: let it through.
  if (open_and_lock(dir, LOCK_SH) == EWOULDBLOCK)
    throw UserError(dir.string(), "", "an rpbc run is still writing this directory",
                    "wait for it to finish");
}

void lock_output_dir(const fs::path& dir) {
  // The descriptors stay open (and the locks held) until the process exits.
  static std::mutex mutex;
  static std::set<fs::path> locked;
  std::error_code ec;
  const fs::path key = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  const std::lock_guard<std::mutex> guard(mutex);
  if (locked.count(key)) return;
  const int err = open_and_lock(dir, LOCK_EX);
  if (err < 0)
    throw UserError(dir.string(), "",
                    std::string("cannot open output directory: ") + std::strerror(-err));
  if (err == EWOULDBLOCK)
    throw UserError(dir.string(), "", "another rpbc run is writing into this directory",
                    "wait for it to finish, or use another --out");
  if (err != 0)
    throw UserError(dir.string(), "",
                    std::string("cannot lock output directory: ") + std::strerror(err));
  locked.insert(key);
}

namespace {

// The files by which a directory is known to hold a command's results, and the commands that
// own them. Another command's results are never overwritten nor mixed with, even under
// --force, which replaces only the running command's own.
struct ResultMarker {
  const char* file;
  const char* holds;                // for the message
  std::vector<std::string> owners;  // the commands that may find it and handle it
};
const std::vector<ResultMarker>& result_markers() {
  static const std::vector<ResultMarker> markers{
      {"timeseries.csv", "an rpbc simulate run", {"simulate"}},
      {"samples.csv", "a Monte Carlo campaign", {"montecarlo", "merge"}},
      {"sensitivity.csv", "a Monte Carlo campaign", {"montecarlo", "merge"}},
      {"samples.csv.partial", "an interrupted Monte Carlo campaign", {"montecarlo"}},
      {"campaign.partial.json", "an interrupted Monte Carlo campaign", {"montecarlo"}},
      {"sweep.csv", "an rpbc sweep", {"sweep"}},
      {"sweep.partial.json", "an interrupted rpbc sweep", {"sweep"}},
      {"points", "an rpbc sweep", {"sweep"}},
      {"history.csv", "an rpbc optimize run", {"optimize"}},
      {"evaluations.jsonl", "an rpbc optimize run", {"optimize"}},
      {"evaluations.partial.jsonl", "an interrupted rpbc optimize run", {"optimize"}},
  };
  return markers;
}

// The command whose results a manifest.json in `dir` describes ("" when there is none, or it
// is not rpbc's): a run without a marker file (a simulate run without a time series) still has
// its manifest.
std::string manifest_owner(const fs::path& dir) {
  std::ifstream in(dir / "manifest.json");
  if (!in) return "";
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!m.is_object() || !m.contains("rpbc_manifest")) return "";
  const std::string kind = m.value("kind", ""), command = m.value("command", "");
  if (kind == "montecarlo" || kind == "sweep") return kind;
  if (command == "optimize") return command;
  return "simulate";
}

}  // namespace

void prepare_output_dir(const fs::path& dir, bool force,
                        const std::vector<std::string>& files_we_write,
                        const std::string& command) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (ec && st.type() != fs::file_type::not_found) {
    throw UserError(dir.string(), "", "cannot access output directory: " + ec.message());
  }
  if (fs::exists(st) && !fs::is_directory(st)) {
    throw UserError(dir.string(), "", "output path exists and is not a directory",
                    "choose another --out path");
  }
  if (!fs::exists(st) && !fs::create_directories(dir, ec) && ec) {
    throw UserError(dir.string(), "", "cannot create output directory: " + ec.message());
  }
  lock_output_dir(dir);  // before looking at what is there: another run may be writing it

  for (const ResultMarker& m : result_markers()) {
    if (std::find(m.owners.begin(), m.owners.end(), command) != m.owners.end()) continue;
    if (exists_no_follow(dir / m.file))
      throw UserError(
          dir.string(), "",
          std::string("this directory holds ") + m.holds + " (" + m.file + "): rpbc " + command +
              " would mix its results with them",
          "choose another --out; --force replaces only rpbc " + command + "'s own results");
  }
  const std::string owner = manifest_owner(dir);
  if (!owner.empty() && owner != command && !(owner == "montecarlo" && command == "merge"))
    throw UserError(
        dir.string(), "",
        "this directory holds the results of rpbc " + owner + " (manifest.json): rpbc " + command +
            " would mix its results with them",
        "choose another --out; --force replaces only rpbc " + command + "'s own results");

  std::string existing;
  for (const std::string& name : files_we_write) {
    if (exists_no_follow(dir / name)) existing += (existing.empty() ? "" : ", ") + name;
  }
  if (!existing.empty() && !force) {
    throw UserError(dir.string(), "", "output directory already holds results (" + existing + ")",
                    "pass --force to overwrite");
  }
  check_writable(dir);
  // A run killed mid-write left its temporary files; the lock says none is being written now.
  remove_stale_temporaries(dir);
}

}  // namespace rpbc::io
