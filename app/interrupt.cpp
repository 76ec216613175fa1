#include "interrupt.hpp"

#include <csignal>

namespace rpbc::cli {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  // the handler may run on any thread
struct sigaction g_old_int, g_old_term;

extern "C" void on_stop_signal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "set in a signal handler");
}  // namespace

InterruptGuard::InterruptGuard() {
  g_stop.store(false);
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // A second Ctrl-C is the user's "now": SIGINT's handler resets itself. SIGTERM comes from
  // tools (coreutils timeout sends it to the process and then to its process group, at once),
  // so a repeat is the same request; a scheduler that will not wait sends SIGKILL.
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, &g_old_int);
  sa.sa_flags = 0;
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<bool>* InterruptGuard::flag() const {
  return &g_stop;
}
int InterruptGuard::signal_number() const {
  return g_signal;
}

}  // namespace rpbc::cli
