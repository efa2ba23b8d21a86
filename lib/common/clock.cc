#include "common/clock.h"

#include <time.h>

#include <atomic>
#include <chrono>
#include <cmath>

namespace slb {

std::int64_t MonotonicUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {

// The process's bus clock: a test's skew of this machine's clock, then the translation to the
// runner's timeline (relaxed atomics: see clock.h).
std::atomic<double> skew_offset_us{0}, skew_drift{0}, skew_from_us{0};
std::atomic<double> runner_offset_us{0}, runner_drift{0}, runner_t_ref_us{0};

}  // namespace

std::int64_t LocalBusClockUs() {
  const std::int64_t mono = MonotonicUs();
  const double drift = skew_drift.load(std::memory_order_relaxed);
  const double offset = skew_offset_us.load(std::memory_order_relaxed);
  if (drift == 0 && offset == 0) return mono;
  const double since = static_cast<double>(mono) - skew_from_us.load(std::memory_order_relaxed);
  return mono + std::llround(offset + drift * since);
}

std::int64_t BusClockUs() {
  const std::int64_t local = LocalBusClockUs();
  const double offset = runner_offset_us.load(std::memory_order_relaxed);
  const double drift = runner_drift.load(std::memory_order_relaxed);
  if (offset == 0 && drift == 0) return local;
  const double since = static_cast<double>(local) - runner_t_ref_us.load(std::memory_order_relaxed);
  return local + std::llround(offset + drift * since);
}

void SetBusClockToRunner(const BusClockTranslation& t) {
  runner_t_ref_us.store(t.t_ref_us, std::memory_order_relaxed);
  runner_drift.store(t.drift, std::memory_order_relaxed);
  runner_offset_us.store(t.offset_us, std::memory_order_relaxed);
}

void SetBusClockSkewForTest(double offset_us, double drift_ppm) {
  skew_from_us.store(static_cast<double>(MonotonicUs()), std::memory_order_relaxed);
  skew_drift.store(drift_ppm * 1e-6, std::memory_order_relaxed);
  skew_offset_us.store(offset_us, std::memory_order_relaxed);
}

double TestSkewTrueOffsetUs(std::int64_t local_us) {
  const double offset = skew_offset_us.load(std::memory_order_relaxed);
  const double drift = skew_drift.load(std::memory_order_relaxed);
  if (offset == 0 && drift == 0) return std::nan("");
  // local = mono + offset + drift (mono − from)  ⇒  mono = (local − offset + drift from) / (1 + drift)
  const double from = skew_from_us.load(std::memory_order_relaxed);
  const double mono = (static_cast<double>(local_us) - offset + drift * from) / (1 + drift);
  return mono - static_cast<double>(local_us);
}

double ThreadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace slb
