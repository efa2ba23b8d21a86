// The clocks of the toolkit, each read in one place.
//
// MonotonicUs: CLOCK_MONOTONIC (std::chrono::steady_clock on Linux) in microseconds, shared by
// every process of one machine and never stepped. Deadlines, timeouts, liveness and the time
// stamps on the lab's bus (BusClockUs) are all on it. Not the wall clock: an NTP step or a slew of
// the system time (seen on our 2-core build VM: steps of 5 ms every second, and one of 13 s) made
// the lab's steady trial clock and the controller's wall clock disagree, so the controller held
// the arms as stale and the lab took the runner for dead. Dates come from the store's UTC strings,
// never from this.
//
// ThreadCpuUs: the calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID) in microseconds, with the
// clock's nanosecond resolution: a step's wall time minus what the scheduler gave to others, and
// it does not advance while the thread waits (a ppoll for an answer).
#pragma once

#include <cstdint>

namespace slb {

/// Microseconds on CLOCK_MONOTONIC.
std::int64_t MonotonicUs();

/// The calling thread's CPU time, µs.
double ThreadCpuUs();

/// This machine's bus clock, µs: MonotonicUs, or, in a test that plays another machine, shifted
/// and drifting (SetBusClockSkewForTest). The clock exchange (comm/clock_exchange.h) stamps with it.
std::int64_t LocalBusClockUs();

/// The bus clock, µs: the time stamp on the wire and the clock of every liveness, staleness and
/// plausibility check. LocalBusClockUs on the session runner's timeline once the process has its
/// offset to the runner's clock (SetBusClockToRunner): runner = local + offset + drift (local −
/// t_ref); LocalBusClockUs before, and in the runner itself.
std::int64_t BusClockUs();

/// The translation from LocalBusClockUs to the runner's timeline (comm::ClockSync's fit). Set and
/// read by the process's own threads; a read during a set may mix the old and new fit, an error
/// of the size of the change (microseconds).
struct BusClockTranslation {
  double offset_us{0}, drift{0}, t_ref_us{0};
};
void SetBusClockToRunner(const BusClockTranslation& translation);

/// A test's other machine: LocalBusClockUs = MonotonicUs + offset_us + drift_ppm·1e-6·(MonotonicUs −
/// the call's MonotonicUs). slb-lab's and slb-controller's --test-clock-offset / --test-clock-drift.
void SetBusClockSkewForTest(double offset_us, double drift_ppm);
/// With a test's skew: the true offset of MonotonicUs (the runner's clock when it shares this
/// kernel, as network namespaces do) minus LocalBusClockUs at local time `local_us`, µs; NaN
/// without a skew. What a test compares a process's estimate with.
double TestSkewTrueOffsetUs(std::int64_t local_us);

}  // namespace slb
