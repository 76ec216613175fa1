#pragma once
// A file that grows a line at a time and survives being killed: each line is written with one
// write(2) straight to the OS, so a crash loses at most the line being written, and reopening
// keeps only the complete lines a validator accepts. commit() fsyncs and renames it to its
// final name, so the final name only ever holds a finished file.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace rpbc::io {

class AppendLog {
 public:
  // Creates (truncating) `path` with `header` (a line with its newline).
  static AppendLog create(const std::filesystem::path& path, std::string_view header);
  // Reopens `path`: the first line must equal `header`; then keeps every complete line, each of
  // which `accept(line, n)` (n = 0, 1, … lines kept before) must return true for, and truncates
  // an unfinished last line (no newline: the one being written when the run was killed).
  // Throws rpbc::UserError when the header differs or a complete line is not accepted.
  static AppendLog reopen(const std::filesystem::path& path, std::string_view header,
                          const std::function<bool(std::string_view, long)>& accept);
  // Reads `path` as reopen() does, with its checks and errors, and changes nothing; a finished
  // log (`finished`: one commit() renamed into place, so every line is whole) with an
  // unfinished last line is an error too. Returns the number of lines kept.
  static long check(const std::filesystem::path& path, std::string_view header,
                    const std::function<bool(std::string_view, long)>& accept,
                    bool finished = false);

  AppendLog(AppendLog&& other) noexcept;
  AppendLog& operator=(AppendLog&&) = delete;
  ~AppendLog();

  long lines() const { return lines_; }  // data lines, not counting the header
  // The file appended to (every line written through to it), until commit() renames it.
  const std::filesystem::path& path() const { return path_; }
  void append(std::string_view line);  // throws rpbc::UserError on a write error
  void commit(const std::filesystem::path& final_path);

 private:
  AppendLog(std::filesystem::path path, int fd, long lines);
  std::filesystem::path path_;
  int fd_ = -1;
  long lines_ = 0;
};

}  // namespace rpbc::io
