#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>

#include "spec/error.hpp"

namespace rpbc::cli {

ProgressMode parse_progress_mode(const std::string& text) {
  if (text == "auto") return ProgressMode::Auto;
  if (text == "bar") return ProgressMode::Bar;
  if (text == "jsonl") return ProgressMode::Jsonl;
  if (text == "none") return ProgressMode::None;
  throw UserError("", "--progress", "unknown progress mode \"" + text + "\"",
                  "one of auto, bar, jsonl, none");
}

void report_note(ProgressMode mode, const std::string& kind, const std::string& text) {
  if (mode == ProgressMode::Jsonl) {
    // A file name quoted in the text need not be UTF-8: replace what is not.
    std::cerr << nlohmann::json{{"event", kind}, {"message", text}}.dump(
                     -1, ' ', false, nlohmann::json::error_handler_t::replace)
              << '\n';
  } else if (kind == "warning") {
    std::cerr << "rpbc: warning: " << text << '\n';
  } else {
    std::cerr << "rpbc: " << text << '\n';
  }
}

ProgressReporter::ProgressReporter(ProgressMode mode, long total, long done, long failed)
    : mode_(mode), total_(total), done_(done), failed_(failed), done_at_start_(done) {
  if (mode_ == ProgressMode::Auto)
    mode_ = isatty(STDERR_FILENO) && std::getenv("CI") == nullptr ? ProgressMode::Bar
                                                                  : ProgressMode::None;
  start_ = last_ = std::chrono::steady_clock::now();
}

void ProgressReporter::sample_done(bool failed) {
  ++done_;
  failed_ += failed ? 1 : 0;
  if (mode_ == ProgressMode::None) return;
  const auto now = std::chrono::steady_clock::now();
  // The bar redraws at most 10 times a second; machines get every sample.
  if (mode_ == ProgressMode::Bar && now - last_ < std::chrono::milliseconds(100) && done_ < total_)
    return;
  last_ = now;
  emit(false);
}

void ProgressReporter::already_done(long done, long failed) {
  done_ += done;
  failed_ += failed;
  done_at_start_ += done;  // not in the rate
}

void ProgressReporter::finish() {
  if (mode_ == ProgressMode::Bar && drew_) std::fputc('\n', stderr);
}

void ProgressReporter::emit(bool) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const long computed = done_ - done_at_start_;
  const double rate = elapsed > 0 ? computed / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  if (mode_ == ProgressMode::Jsonl) {
    std::fprintf(
        stderr,
        "{\"event\":\"progress\",\"done\":%ld,\"total\":%ld,\"failed\":%ld,\"elapsed_s\":%.3f,"
        "\"samples_per_second\":%.3f,\"eta_s\":%.3f}\n",
        done_, total_, failed_, elapsed, rate, eta);
  } else {
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? static_cast<int>(kWidth * done_ / total_) : kWidth;
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    std::fprintf(stderr, "\r[%s] %ld/%ld  %.1f samples/s  ETA %.0f s  failed %ld ", bar, done_,
                 total_, rate, eta, failed_);
    drew_ = true;
  }
  std::fflush(stderr);
}

}  // namespace rpbc::cli
