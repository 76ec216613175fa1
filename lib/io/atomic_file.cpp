#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <streambuf>
#include <string>

#include "spec/error.hpp"

namespace rpbc::io {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int err) {
  return std::strerror(err);
}

[[noreturn]] void fail(const fs::path& target, const std::string& what, int err) {
  throw OutputError(target.string(), "", what + ": " + errno_text(err));
}

// Unique within the process; the pid makes it unique across concurrent runs.
std::atomic<unsigned> temp_counter{0};

// Makes the renames into `dir` durable. EINVAL means the filesystem does not support fsync on
// directories, which is not an error worth failing a finished run for.
void sync_directory(fs::path dir) {
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) fail(dir, "cannot open directory to fsync it", errno);
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0 && err != EINVAL) fail(dir, "cannot fsync directory", err);
}

}  // namespace

// A buffered streambuf over a POSIX fd, so commit() can fsync the very descriptor written to
// and report the errno of a failed write (std::ofstream loses both).
class AtomicFile::FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) { reset_put_area(); }
  ~FdBuf() override { close_fd(); }

  int fd() const { return fd_; }
  int error() const { return error_; }

  // Returns 0 or the errno of close(2), which can report deferred write errors (e.g. NFS).
  int close_fd() {
    if (fd_ < 0) return 0;
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }

  int sync() override { return drain() ? 0 : -1; }

 private:
  void reset_put_area() { setp(buffer_.data(), buffer_.data() + buffer_.size()); }

  bool drain() {
    if (error_ != 0) return false;
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = n < 0 ? errno : ENOSPC;
        return false;
      }
      p += n;
    }
    reset_put_area();
    return true;
  }

  int fd_;
  int error_ = 0;
  std::array<char, 64 * 1024> buffer_;
};

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  // A name that exists is a killed run's leftover (a container's pid repeats on every start)
  // or another pid namespace's: take the next one, never the existing file.
  int fd = -1;
  for (int attempt = 0; fd < 0; ++attempt) {
    temp_ = target_;
    temp_ += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(temp_counter++);
    fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && (errno != EEXIST || attempt >= 1000))
      fail(target_, "cannot create temporary file '" + temp_.string() + "'", errno);
  }
  buf_ = std::make_unique<FdBuf>(fd);
  stream_.rdbuf(buf_.get());
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  stream_.rdbuf(nullptr);
  buf_.reset();  // closes the fd without flushing: the content is being discarded
  ::unlink(temp_.c_str());
}

std::ostream& AtomicFile::stream() {
  if (prepared_) throw std::logic_error("AtomicFile::stream() after prepare() or commit()");
  return stream_;
}

void AtomicFile::prepare() {
  if (prepared_) return;
  if (failed_) fail(target_, "an earlier write of '" + temp_.string() + "' failed", EIO);
  failed_ = true;  // until every step below succeeded
  stream_.flush();
  if (!stream_) {
    const int err = buf_->error();
    fail(target_, "cannot write '" + temp_.string() + "'", err != 0 ? err : EIO);
  }
  if (::fsync(buf_->fd()) != 0) fail(target_, "cannot fsync '" + temp_.string() + "'", errno);
  if (const int err = buf_->close_fd(); err != 0)
    fail(target_, "cannot close '" + temp_.string() + "'", err);
  stream_.rdbuf(nullptr);
  buf_.reset();  // its 64 KiB buffer, while the file waits for its commit()
  failed_ = false;
  prepared_ = true;
}

void AtomicFile::commit() {
  rename_into_place();
  sync_directory(target_.parent_path());
}

void AtomicFile::rename_into_place() {
  if (committed_) throw std::logic_error("AtomicFile::commit() called twice");
  prepare();
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail(target_, "cannot replace file", errno);
  committed_ = true;
}

void write_file_atomically(const fs::path& target, std::string_view content) {
  AtomicFile file(target);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

void StagedFiles::add(const fs::path& target, std::string_view content) {
  auto file = std::make_unique<AtomicFile>(target);
  file->stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  add(std::move(file));
}

void StagedFiles::add(std::unique_ptr<AtomicFile> file) {
  file->prepare();
  files_.push_back(std::move(file));
}

void StagedFiles::commit() {
  std::vector<fs::path> dirs;
  for (auto& file : files_) {
    file->rename_into_place();
    fs::path dir = file->target().parent_path();
    if (std::find(dirs.begin(), dirs.end(), dir) == dirs.end()) dirs.push_back(std::move(dir));
  }
  files_.clear();
  for (const auto& dir : dirs) sync_directory(dir);
}

bool is_temporary_name(std::string_view file) {
  // <name>.tmp.<pid>.<n>, both decimal.
  const std::size_t at = file.rfind(".tmp.");
  if (at == std::string_view::npos || at == 0) return false;
  const std::string_view rest = file.substr(at + 5);
  const std::size_t dot = rest.find('.');
  auto digits = [](std::string_view s) {
    return !s.empty() && s.find_first_not_of("0123456789") == std::string_view::npos;
  };
  return dot != std::string_view::npos && digits(rest.substr(0, dot)) &&
         digits(rest.substr(dot + 1));
}

void remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || entry.is_symlink(ec) || !is_temporary_name(name)) continue;
    // Only a dead writer's: the directory's lock covers its own command's files, not a JUnit
    // report another run may be writing here. Our own pid's are an earlier process's (a
    // container repeats pids), as the caller writes nothing yet.
    const std::string pid_text = name.substr(name.rfind(".tmp.") + 5);
    long pid = 0;
    std::from_chars(pid_text.data(), pid_text.data() + pid_text.find('.'), pid);
    const bool dead = pid <= 0 || pid > std::numeric_limits<pid_t>::max() || pid == ::getpid() ||
                      (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
    if (dead) std::filesystem::remove(entry.path(), ec);
  }
}

void remove_temporaries(const std::filesystem::path& dir,
                        std::initializer_list<std::string_view> names) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    for (const std::string_view name : names)
      if (file.starts_with(name) && file.compare(name.size(), 5, ".tmp.") == 0)
        std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace rpbc::io
