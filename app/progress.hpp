#pragma once
// Campaign progress on stderr: a one-line bar with rate and ETA when stderr is a terminal
// (and CI is not set), JSON lines for machines (--progress jsonl), or nothing.
#include <chrono>
#include <string>

namespace rpbc::cli {

enum class ProgressMode { Auto, Bar, Jsonl, None };

ProgressMode parse_progress_mode(const std::string& text);  // throws UserError

// A message for stderr beside the progress (kind: "warning", "resuming", "interrupted"): under
// --progress jsonl a JSON object {"event": kind, "message": text}, so every line parses;
// otherwise "rpbc: <kind>: text" ("rpbc: text" for the notes that are not warnings).
void report_note(ProgressMode mode, const std::string& kind, const std::string& text);

class ProgressReporter {
 public:
  // `total` samples in this run's range, `done` of them already on disk (a resume), `failed`
  // of those failed: the counts are of the whole range, not of this run alone.
  ProgressReporter(ProgressMode mode, long total, long done, long failed = 0);
  void sample_done(bool failed);
  // Samples found on disk after the start (a resumed campaign point): done, not computed now.
  void already_done(long done, long failed);
  void finish();

 private:
  void emit(bool final);
  ProgressMode mode_;
  long total_, done_, failed_, done_at_start_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drew_ = false;
};

}  // namespace rpbc::cli
