#pragma once
// Crash-safe output files. Everything rpbc writes goes to a temporary file next to the target
// and is renamed over it only once complete and fsynced, so an interrupted or failed run leaves
// either the previous file or the new one, never a half-written one.
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <ostream>
#include <string_view>
#include <vector>

namespace rpbc::io {

class AtomicFile {
 public:
  // Creates `<target>.tmp.<pid>.<counter>` in the target's directory; throws rpbc::UserError
  // if it cannot be created.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream();  // valid until prepare() or commit()

  // Flushes, fsyncs and closes the temporary file: where a full disk fails, with the target
  // untouched. Throws rpbc::UserError naming the path; a failure is final (the content may be
  // incomplete), so a later prepare() or commit() throws again. commit() then only renames.
  void prepare();

  // prepare() if not yet done, then renames over the target and fsyncs the directory. Throws
  // rpbc::UserError naming the path on any failure (e.g. disk full): before the rename the
  // target is untouched; only a failed fsync of the directory comes after it.
  void commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }

 private:
  class FdBuf;
  std::filesystem::path target_, temp_;
  std::unique_ptr<FdBuf> buf_;
  std::ostream stream_{nullptr};
  bool prepared_ = false, committed_ = false, failed_ = false;

  void rename_into_place();  // commit() without the directory's fsync
  friend class StagedFiles;
};

// Files written together, such as a run's reports: each is written and fsynced to its
// temporary as it is added, so a full disk fails before any target changes, and commit()
// renames them over their targets in the order added (a manifest last), then fsyncs each
// directory once. Destroyed uncommitted, it removes every temporary and leaves every target as
// it was. A rename that fails in commit() (rare: the temporaries sit beside their targets)
// leaves the files before it replaced and the rest as they were, so a manifest added last
// never describes files that are not in place.
class StagedFiles {
 public:
  // Writes `content` to a temporary of `target` and fsyncs it.
  void add(const std::filesystem::path& target, std::string_view content);
  // A file the caller streamed (a time series): prepared here if it is not yet.
  void add(std::unique_ptr<AtomicFile> file);
  // Renames every file over its target, in the order added.
  void commit();

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
};

void write_file_atomically(const std::filesystem::path& target, std::string_view content);

// Removes the temporary files (<name>.tmp.<pid>.<n>) that writes of `names` in `dir` leave when
// the process is killed before their commit; for a resume, which rewrites those files.
void remove_temporaries(const std::filesystem::path& dir,
                        std::initializer_list<std::string_view> names);

// True for a name AtomicFile gives its temporary files, <name>.tmp.<pid>.<n>.
bool is_temporary_name(std::string_view file);

// Removes every such temporary file directly in `dir` whose writer is dead (no process has its
// pid, or it is this process's, which writes none yet): for a command that holds the
// directory's lock (prepare_output_dir). A writer alive under that pid in another pid
// namespace is not told apart.
void remove_stale_temporaries(const std::filesystem::path& dir);

}  // namespace rpbc::io
