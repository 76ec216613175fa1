#pragma once
// SIGINT/SIGTERM as a stop request: while an InterruptGuard lives, the first signal sets a flag
// that long-running work polls (a campaign stops cleanly, keeping its finished samples). The
// SIGINT handler then resets itself, so a second Ctrl-C ends the process at once; a repeated
// SIGTERM (as timeout(1) sends) is the same stop request.
#include <atomic>

namespace rpbc::cli {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  const std::atomic<bool>* flag() const;
  int signal_number() const;  // 0 while none arrived
};

}  // namespace rpbc::cli
