// Process runtime for the 1 kHz processes and the session runner: stop flags set by SIGINT, SIGTERM
// and SIGHUP, real-time priority
// and memory locking when the system permits (a warning when not), and an absolute-deadline loop
// (next += period; sleep_until(next); overruns counted, missed slots skipped, no drift).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "common/clock.h"  // BusClockUs, the clock every deadline here is on

namespace slb {

/// Installs SIGINT, SIGTERM and SIGHUP handlers (without SA_RESTART, so a blocking read or poll
/// returns EINTR). Each sets StopFlag(); SIGTERM and SIGHUP also set TerminateFlag() and SIGINT
/// only StopFlag(), so a session can treat Ctrl-C as "abort this trial" and the others as "end the
/// whole run". The processes stop on any of them. Also: SIGPIPE is ignored (a closed stdout makes
/// writes fail with EPIPE instead of killing a session with its database open), and SIGBUS (a
/// memory-mapped database file gone bad) prints what happened and exits with kExitEnvironment.
void InstallStopHandlers();
bool StopRequested();
/// Set by any of the three signals; a session runner clears it once it has handled a Ctrl-C.
std::atomic<bool>* StopFlag();
/// Set by SIGTERM or SIGHUP, never cleared.
const std::atomic<bool>* TerminateFlag();
/// The last of the three signals received (0 when none).
int LastStopSignal();

/// SCHED_FIFO at `priority` for the calling thread and mlockall; returns what was refused ("" when
/// both worked). The processes warn and carry on; `slb bench --realtime` refuses to run.
std::string TryRealtime(int priority);

class DeadlineLoop {
 public:
  explicit DeadlineLoop(std::chrono::microseconds period);
  /// Sleeps until the next slot. Returns the number of slots missed (0 when on time); missed slots
  /// are skipped so the loop never drifts.
  int Wait();
  /// For a simulation whose clock must stay on the wall clock (the virtual lab: one call = one
  /// simulated tick). Sleeps until the next slot when on time; when late, returns at once so the
  /// caller runs the missed ticks back to back and catches up, never skipping one. Returns how many
  /// slots the loop is behind (0 when on time); an overrun is counted each time it falls behind.
  int WaitCatchUp();
  std::int64_t overruns() const { return overruns_; }
  std::int64_t ticks() const { return ticks_; }
  /// Microseconds since the loop started (steady clock).
  std::int64_t ElapsedUs() const;

 private:
  std::chrono::microseconds period_;
  std::chrono::steady_clock::time_point start_, next_;
  std::int64_t overruns_{0}, ticks_{0};
  bool behind_{false};
};

}  // namespace slb
