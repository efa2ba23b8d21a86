#include "common/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>
#include <thread>

#include "common/error.h"

namespace slb {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_terminate{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler may only touch lock-free atomics");
void OnSignal(int signal) {
  g_signal.store(signal);
  if (signal != SIGINT) g_terminate.store(true);
  g_stop.store(true);
}
// SIGBUS: a memory-mapped file went away under the process (SQLite's -shm or a mapped database
// truncated, made immutable, its disk removed). Nothing mapped can be trusted any more: say so
// (write(2) only: async-signal-safe) and exit with the environment-failure code; the trial that was
// running is recovered as incomplete when the database is next opened (lib/store crash recovery).
void OnBusError(int) {
  static const char kMessage[] =
      "slb: fatal: SIGBUS: a memory-mapped file (the study database's -shm or -wal) became unreadable: "
      "truncated, made immutable, or its disk removed. Committed trials are kept; the running trial is "
      "marked incomplete when the database is next opened.\n";
  const ssize_t ignored = ::write(2, kMessage, sizeof kMessage - 1);
  (void)ignored;
  ::_exit(kExitEnvironment);
}
}  // namespace

void InstallStopHandlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a read at a prompt returns EINTR and sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  // A closed stdout (`slb session run ... | head`) is a failed write (EPIPE), never a kill with the
  // session open: the run goes on and closes the session.
  std::signal(SIGPIPE, SIG_IGN);
  struct sigaction bus;
  std::memset(&bus, 0, sizeof bus);
  bus.sa_handler = OnBusError;
  sigemptyset(&bus.sa_mask);
  sigaction(SIGBUS, &bus, nullptr);
}

bool StopRequested() { return g_stop.load(); }
std::atomic<bool>* StopFlag() { return &g_stop; }
const std::atomic<bool>* TerminateFlag() { return &g_terminate; }
int LastStopSignal() { return g_signal.load(); }

std::string TryRealtime(int priority) {
  std::string warning;
  sched_param p{};
  p.sched_priority = priority;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) {
    warning += "real-time priority (SCHED_FIFO " + std::to_string(priority) + ") not permitted";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    warning += std::string(warning.empty() ? "" : "; ") + "memory locking (mlockall) not permitted";
  }
  return warning;
}

DeadlineLoop::DeadlineLoop(std::chrono::microseconds period)
    : period_(period), start_(std::chrono::steady_clock::now()), next_(start_) {}

int DeadlineLoop::Wait() {
  next_ += period_;
  ++ticks_;
  const auto now = std::chrono::steady_clock::now();
  int missed = 0;
  if (now > next_) {
    missed = static_cast<int>((now - next_) / period_);
    next_ += missed * period_;
    overruns_ += 1;
    ticks_ += missed;
  }
  std::this_thread::sleep_until(next_);
  return missed;
}

int DeadlineLoop::WaitCatchUp() {
  next_ += period_;
  ++ticks_;
  const auto now = std::chrono::steady_clock::now();
  if (now > next_) {
    const int behind = static_cast<int>((now - next_) / period_);
    if (!behind_) overruns_ += 1;
    behind_ = true;
    return behind;
  }
  behind_ = false;
  std::this_thread::sleep_until(next_);
  return 0;
}

std::int64_t DeadlineLoop::ElapsedUs() const {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace slb
