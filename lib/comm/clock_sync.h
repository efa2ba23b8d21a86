// One clock across machines: the offset and drift of this process's monotonic clock to the
// runner's, from NTP's four-time-stamp exchange (RFC 5905 §8, as LabStreamingLayer's time
// correction does for its streams). A process sends a request at t1 (its clock); the runner
// stamps its arrival t2 and its answer t3 (the runner's clock); the answer arrives at t4 (this
// process's clock). Then
//
//   offset θ = ((t2 − t1) + (t3 − t4)) / 2      (runner − local, µs)
//   delay  δ = (t4 − t1) − (t3 − t2)            (the round trip on the wire, µs)
//
// and the true offset at the exchange lies within θ ± δ/2 whatever the split of δ between the two
// ways. The estimator keeps the last kSamples exchanges (fixed storage), takes the quarter with
// the smallest delays (at least four; the queues of the others biased them), and fits
// θ(t) = offset + drift · (t − t_ref) by least squares over their local midpoints (t1 + t4)/2: the
// drift of a crystal (tens of ppm) over a window of seconds is then measured rather than left in
// the offset, when its standard error is under kMaxDriftErrorPpm (else 0). The uncertainty is the
// largest half-delay of the exchanges used, plus the fit's largest residual, plus the slope's
// error out to the window's edge; ToRunner / FromRunner translate a stamp between the two timelines.
//
// The exchange on the bus is clock_exchange.h; the processes' bus clock follows the fit
// (common/clock.h BusClockUs).
#pragma once

#include <array>
#include <cstdint>

#include "common/clock.h"

namespace slb::comm {

struct ClockExchange {
  std::int64_t t1{0}, t2{0}, t3{0}, t4{0};  // request sent, received, answer sent, received; µs
  double offset_us() const { return 0.5 * (static_cast<double>(t2 - t1) + static_cast<double>(t3 - t4)); }
  double delay_us() const { return static_cast<double>((t4 - t1) - (t3 - t2)); }
};

class ClockSync {
 public:
  static constexpr int kSamples = 128;

  /// Adds an exchange; false (not used) when its stamps are inconsistent (t4 < t1, t3 < t2, or a
  /// negative delay).
  bool Add(const ClockExchange& e);

  /// True once kMinSamples exchanges were added.
  bool known() const { return count_ >= kMinSamples; }
  /// runner − local at local time `local_us`, µs (0 while not known).
  double OffsetAt(std::int64_t local_us) const;
  /// The drift of the runner's clock against this one, ppm (dθ/dt × 1e6).
  double drift_ppm() const { return drift_ * 1e6; }
  /// The bound on |OffsetAt − true offset| over the window, µs (infinite while not known).
  double uncertainty_us() const;
  /// A stamp of this clock on the runner's timeline, and back.
  std::int64_t ToRunner(std::int64_t local_us) const;
  std::int64_t FromRunner(std::int64_t runner_us) const;
  int used() const { return used_; }
  /// The fit, for the process's bus clock (common/clock.h SetBusClockToRunner).
  BusClockTranslation translation() const { return {offset_, drift_, t_ref_}; }

 private:
  static constexpr int kMinSamples = 4;
  static constexpr double kMaxDriftErrorPpm = 10;
  void Fit();

  std::array<ClockExchange, kSamples> ring_{};
  int count_{0}, next_{0};
  int used_{0};
  double t_ref_{0}, offset_{0}, drift_{0}, half_delay_{0}, residual_{0}, extrapolation_{0};
};

}  // namespace slb::comm
