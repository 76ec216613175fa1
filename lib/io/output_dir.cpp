#include "io/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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
