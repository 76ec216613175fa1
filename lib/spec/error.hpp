#pragma once
// User-facing errors. A UserError is a mistake in the user's input (a file, a JSON field, a
// command-line value): it carries the file and the JSON pointer so the message can name them,
// and the CLI turns it into one line on stderr and exit code 2. Internal invariants are not
// UserErrors: they throw std::logic_error (or assert) and are bugs.
#include <stdexcept>
#include <string>

namespace rpbc {

class UserError : public std::runtime_error {
 public:
  UserError(std::string file, std::string pointer, std::string message, std::string hint = {})
      : std::runtime_error(format(file, pointer, message, hint)),
        file_(std::move(file)),
        pointer_(std::move(pointer)),
        message_(std::move(message)),
        hint_(std::move(hint)) {}

  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }  // JSON pointer, "" for the whole file
  const std::string& message() const { return message_; }
  const std::string& hint() const { return hint_; }

  static std::string format(const std::string& file, const std::string& pointer,
                            const std::string& message, const std::string& hint) {
    std::string s;
    if (!file.empty()) s += file + ": ";
    if (!pointer.empty()) s += pointer + ": ";
    s += message;
    if (!hint.empty()) s += " (hint: " + hint + ")";
    // what() is a C string: a NUL quoted from a binary file would cut the message there.
    for (std::size_t i = s.find('\0'); i != std::string::npos; i = s.find('\0', i))
      s.replace(i, 1, "\\x00");
    return s;
  }

 private:
  std::string file_, pointer_, message_, hint_;
};

// A file of another kind where one kind was expected (an experiment spec given as a model): a
// caller that named the file can say so at its own pointer.
class WrongFileKind : public UserError {
 public:
  using UserError::UserError;
};

// An output that could not be written once the work began (disk full, file size limit, an I/O
// error): not a mistake in the input, so the CLI gives it its own exit code, kExitOutputError.
// Still a UserError (one line naming the file), for every caller that handles those.
class OutputError : public UserError {
 public:
  using UserError::UserError;
};

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitUserError = 2;    // bad input: nothing was run
inline constexpr int kExitCheckFailed = 3;  // ran, but a run failed or a check did not pass
inline constexpr int kExitInternalError = 70;
inline constexpr int kExitOutputError = 74;  // sysexits' EX_IOERR: an output could not be written

}  // namespace rpbc
