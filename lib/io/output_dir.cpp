#include "io/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <system_error>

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

}  // namespace

void lock_output_dir(const fs::path& dir) {
  // The descriptors stay open (and the locks held) until the process exits.
  static std::mutex mutex;
  static std::set<fs::path> locked;
  std::error_code ec;
  const fs::path key = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  const std::lock_guard<std::mutex> guard(mutex);
  if (locked.count(key)) return;
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw UserError(dir.string(), "",
                    std::string("cannot open output directory: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK)
      throw UserError(dir.string(), "", "another rpbc run is writing into this directory",
                      "wait for it to finish, or use another --out");
    throw UserError(dir.string(), "",
                    std::string("cannot lock output directory: ") + std::strerror(err));
  }
  locked.insert(key);
}

void prepare_output_dir(const fs::path& dir, bool force,
                        const std::vector<std::string>& files_we_write) {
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

  std::string existing;
  for (const std::string& name : files_we_write) {
    if (exists_no_follow(dir / name)) existing += (existing.empty() ? "" : ", ") + name;
  }
  if (!existing.empty() && !force) {
    throw UserError(dir.string(), "", "output directory already holds results (" + existing + ")",
                    "pass --force to overwrite");
  }
  check_writable(dir);
}

}  // namespace rpbc::io
