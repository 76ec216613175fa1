#include "io/append_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "spec/error.hpp"

namespace rpbc::io {

namespace {
[[noreturn]] void fail(const std::filesystem::path& p, const std::string& what) {
  throw OutputError(p.string(), "", what + ": " + std::strerror(errno));
}

void write_all(int fd, std::string_view data, const std::filesystem::path& p) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(p, "cannot write");
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}
}  // namespace

AppendLog::AppendLog(std::filesystem::path path, int fd, long lines)
    : path_(std::move(path)), fd_(fd), lines_(lines) {}

AppendLog::AppendLog(AppendLog&& o) noexcept
    : path_(std::move(o.path_)), fd_(o.fd_), lines_(o.lines_) {
  o.fd_ = -1;
}

AppendLog::~AppendLog() {
  if (fd_ >= 0) ::close(fd_);
}

AppendLog AppendLog::create(const std::filesystem::path& path, std::string_view header) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create");
  AppendLog log(path, fd, 0);
  write_all(fd, header, path);
  return log;
}

namespace {
struct ScanResult {
  long kept = 0;
  std::streamoff good_end = 0;   // the end of the last complete line kept
  bool unfinished_tail = false;  // a last line without its newline
};

ScanResult scan(const std::filesystem::path& path, std::string_view header,
                const std::function<bool(std::string_view, long)>& accept) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw UserError(path.string(), "", "not a regular file", "use --force to start over");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path.string(), "", std::string("cannot read: ") + std::strerror(errno));
  std::string line;
  std::getline(in, line);
  if (!in || line + '\n' != header) {
    // A header cut short: the run was killed (or the disk filled) while it started.
    if (header.starts_with(line) && in.eof())
      throw UserError(path.string(), "",
                      line.empty() ? "it is empty: the run ended as it started"
                                   : "its header is incomplete: the run ended as it started",
                      "nothing was done yet; start over with --force");
    throw UserError(path.string(), "",
                    "its columns are not those of this run (a different spec or model?)",
                    "resume only with the command that started it, or use --force");
  }
  ScanResult r;
  r.good_end = in.tellg();
  while (std::getline(in, line)) {
    if (in.eof()) {  // no newline: the line being written when the run was killed
      r.unfinished_tail = true;
      break;
    }
    // A kill loses only the unfinished last line; a whole line that is not the next one of
    // this run was changed by hand (or by another run): stop rather than drop it and all after.
    if (!accept(line, r.kept))
      throw UserError(path.string(), "",
                      "line " + std::to_string(r.kept + 2) + " is not the next entry of this run",
                      "the file was changed after it was written; use --force to start over");
    ++r.kept;
    r.good_end = in.tellg();
  }
  return r;
}
}  // namespace

long AppendLog::check(const std::filesystem::path& path, std::string_view header,
                      const std::function<bool(std::string_view, long)>& accept, bool finished) {
  const ScanResult r = scan(path, header, accept);
  if (finished && r.unfinished_tail)
    throw UserError(
        path.string(), "",
        "line " + std::to_string(r.kept + 2) + " has no newline, which a finished file never has",
        "the file was changed after it was written; use --force to start over");
  return r.kept;
}

AppendLog AppendLog::reopen(const std::filesystem::path& path, std::string_view header,
                            const std::function<bool(std::string_view, long)>& accept) {
  const ScanResult r = scan(path, header, accept);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open for appending");
  if (::ftruncate(fd, r.good_end) != 0 || ::lseek(fd, 0, SEEK_END) < 0) {
    ::close(fd);
    fail(path, "cannot truncate");
  }
  return AppendLog(path, fd, r.kept);
}

void AppendLog::append(std::string_view line) {
  write_all(fd_, line, path_);
  ++lines_;
}

void AppendLog::commit(const std::filesystem::path& final_path) {
  if (::fsync(fd_) != 0) fail(path_, "cannot sync");
  ::close(fd_);
  fd_ = -1;
  if (::rename(path_.c_str(), final_path.c_str()) != 0) fail(final_path, "cannot rename into");
  const int dir = ::open(final_path.parent_path().empty() ? "." : final_path.parent_path().c_str(),
                         O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

}  // namespace rpbc::io
