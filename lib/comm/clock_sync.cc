#include "comm/clock_sync.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slb::comm {

bool ClockSync::Add(const ClockExchange& e) {
  if (e.t4 < e.t1 || e.t3 < e.t2 || e.delay_us() < 0) return false;
  ring_[static_cast<std::size_t>(next_)] = e;
  next_ = (next_ + 1) % kSamples;
  count_ = std::min(count_ + 1, kSamples);
  Fit();
  return true;
}

// Least squares of θ on the local midpoints of the quarter of the exchanges with the smallest
// delays (at least kMinSamples of them).
void ClockSync::Fit() {
  std::array<double, kSamples> delays{};
  for (int i = 0; i < count_; ++i)
    delays[static_cast<std::size_t>(i)] = ring_[static_cast<std::size_t>(i)].delay_us();
  const int keep = std::min(count_, std::max(kMinSamples, count_ / 4));
  std::nth_element(delays.begin(), delays.begin() + (keep - 1), delays.begin() + count_);
  const double threshold = delays[static_cast<std::size_t>(keep - 1)];
  const std::int64_t origin =
      ring_[static_cast<std::size_t>((next_ + kSamples - 1) % kSamples)].t1;  // the newest
  const auto midpoint = [origin](const ClockExchange& e) {
    return 0.5 * (static_cast<double>(e.t1 - origin) + static_cast<double>(e.t4 - origin));
  };
  int n = 0;
  double sx = 0, sy = 0, max_delay = 0;
  for (int i = 0; i < count_; ++i) {
    const ClockExchange& e = ring_[static_cast<std::size_t>(i)];
    if (e.delay_us() > threshold) continue;
    ++n;
    sx += midpoint(e);
    sy += e.offset_us();
    max_delay = std::max(max_delay, e.delay_us());
  }
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (int i = 0; i < count_; ++i) {
    const ClockExchange& e = ring_[static_cast<std::size_t>(i)];
    if (e.delay_us() > threshold) continue;
    sxx += (midpoint(e) - mx) * (midpoint(e) - mx);
    sxy += (midpoint(e) - mx) * (e.offset_us() - my);
  }
  // The drift by least squares, kept only when its standard error is under kMaxDriftErrorPpm
  // (exchanges spread over seconds, little noise): a slope fitted to noise would be extrapolated
  // into the offset. Without it the offset is the window's mean and the residual absorbs the drift.
  offset_ = my;
  t_ref_ = static_cast<double>(origin) + mx;
  drift_ = 0;
  double slope_error = 0;
  if (n >= 8 && sxx > 0) {
    const double slope = sxy / sxx;
    double sse = 0;
    for (int i = 0; i < count_; ++i) {
      const ClockExchange& e = ring_[static_cast<std::size_t>(i)];
      if (e.delay_us() > threshold) continue;
      const double r = e.offset_us() - (my + slope * (midpoint(e) - mx));
      sse += r * r;
    }
    slope_error = std::sqrt(sse / (n - 2) / sxx);
    if (slope_error < kMaxDriftErrorPpm * 1e-6) drift_ = slope;
  }
  residual_ = 0;
  double spread = 0;
  for (int i = 0; i < count_; ++i) {
    const ClockExchange& e = ring_[static_cast<std::size_t>(i)];
    if (e.delay_us() > threshold) continue;
    residual_ = std::max(residual_, std::abs(e.offset_us() - (offset_ + drift_ * (midpoint(e) - mx))));
    spread = std::max(spread, std::abs(midpoint(e) - mx));
  }
  extrapolation_ = drift_ != 0 ? 2 * slope_error * spread : 0;  // the slope's error out to the window's edge
  half_delay_ = 0.5 * max_delay;
  used_ = n;
}

double ClockSync::OffsetAt(std::int64_t local_us) const {
  if (!known()) return 0;
  return offset_ + drift_ * (static_cast<double>(local_us) - t_ref_);
}

double ClockSync::uncertainty_us() const {
  return known() ? half_delay_ + residual_ + extrapolation_ : std::numeric_limits<double>::infinity();
}

std::int64_t ClockSync::ToRunner(std::int64_t local_us) const {
  return local_us + static_cast<std::int64_t>(std::llround(OffsetAt(local_us)));
}

// r = l + offset + drift (l − t_ref)  ⇒  l = (r − offset + drift t_ref) / (1 + drift)
std::int64_t ClockSync::FromRunner(std::int64_t runner_us) const {
  if (!known()) return runner_us;
  const double r = static_cast<double>(runner_us) - t_ref_;  // relative to t_ref: no loss of precision
  return static_cast<std::int64_t>(std::llround(t_ref_ + (r - offset_) / (1.0 + drift_)));
}

}  // namespace slb::comm
