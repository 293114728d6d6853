#include "render/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>

#include "core/atomic_file.h"

namespace ml {

namespace {

std::atomic<int> g_signal{0};
std::atomic<bool> g_stop{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the handler may only touch lock-free atomics");

void on_signal(int sig) {
  if (g_stop.exchange(true)) {
    // The second signal: nothing more is written; leave no temporary behind.
    remove_pending_temporaries();
    static const char msg[] = "\nmanylight: interrupted again, exiting without output\n";
    ssize_t ignored = ::write(2, msg, sizeof msg - 1);
    (void)ignored;
    ::_exit(128 + sig);
  }
  g_signal.store(sig);
  static const char msg[] = "\nmanylight: stopping after the current pass (interrupt again to quit at once)\n";
  ssize_t ignored = ::write(2, msg, sizeof msg - 1);
  (void)ignored;
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop.load(std::memory_order_relaxed); }
int stop_signal() { return g_signal.load(); }

}  // namespace ml
