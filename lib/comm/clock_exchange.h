// The clock exchange on the bus (SLB_CLOCK, clock_sync_t): each lab process asks the session
// runner for its time every kRequestPeriodUs, continuously, and feeds the answers to its own
// requests to a ClockSync (clock_sync.h); the runner answers every request as it handles it. Both
// sides stamp with their bus clock (BusClockUs). Nothing here allocates.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "comm/clock_sync.h"
#include "slb_lcm/clock_sync_t.hpp"

namespace slb::comm {

inline constexpr std::int8_t kClockRequest = 1;
inline constexpr std::int8_t kClockAnswer = 2;

/// The asking side (slb-lab, slb-controller).
class ClockClient {
 public:
  static constexpr std::int64_t kRequestPeriodUs = 100000;
  ClockClient();
  /// True, with the request in `*msg`, when one is due at `now_us`.
  bool Due(std::int64_t now_us, slb_lcm::clock_sync_t* msg);
  /// A message of the channel, arrived at `arrival_us`: an answer to this client is added.
  void OnMessage(const slb_lcm::clock_sync_t& msg, std::int64_t arrival_us);
  const ClockSync& sync() const { return sync_; }
  long requests() const { return requests_; }
  long answers() const { return answers_; }

 private:
  std::int64_t id_;
  std::int64_t last_request_us_{0};
  long requests_{0}, answers_{0};
  ClockSync sync_;
};

/// The largest uncertainty with which a process's clock is taken as the runner's (a quarter of the
/// arm drivers' 20 ms command staleness); above it, or unknown, the process is not live.
inline constexpr double kMaxClockUncertaintyUs = 5000;
/// True when the client knows its offset within kMaxClockUncertaintyUs.
bool ClockUsable(const ClockClient& client);
/// When usable, puts the process's bus clock (common/clock.h BusClockUs) on the runner's timeline
/// with the client's fit; the processes call it after every answer.
void UseForBusClock(const ClockClient& client);

/// The runner's answer to `request`, received at `received_us` and sent at `sent_us`; false when
/// `request` is not a request.
bool ClockAnswerTo(const slb_lcm::clock_sync_t& request, std::int64_t received_us, std::int64_t sent_us,
                   slb_lcm::clock_sync_t* answer);

/// {"known", "offset_us", "uncertainty_us", "drift_ppm", "exchanges", "requests"} of a client
/// (offset: runner − this process, at `now_us`), for a process's summary.
nlohmann::json ToJson(const ClockClient& client, std::int64_t now_us);
/// The same in words, for a trial's record: "clock offset to the runner +12.3 us +/- 45.6 us (drift
/// 0.12 ppm, 23 exchanges)", or "clock offset to the runner unknown (2 exchanges)".
std::string ClockWords(const ClockClient& client, std::int64_t now_us);
/// False for ClockWords' "unknown"; true for any other text (a lab that says nothing of its clock).
bool ClockWordsKnown(const std::string& words);

}  // namespace slb::comm
