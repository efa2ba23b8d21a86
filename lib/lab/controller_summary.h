// What a run of the controller process (controller_process.h, slb-controller) did, as a typed
// result: counts, rates and timings, the arms' backend and, with Kortex arms, each driver's figures;
// ToJson() is its `--summary-json` object.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "comm/bus_trust.h"
#include "comm/lcm_datagram.h"
#include "lab/controller_step.h"
#include "lab/timing_summary.h"

namespace slb::lab {

/// Where the arms are: the lab's over LCM (sim: the virtual lab's simulated drivers), or Gen3 arms
/// over Kinova's Kortex protocol.
enum class ArmBackend { kSim, kKortex };
inline constexpr ArmBackend kArmBackends[] = {ArmBackend::kSim, ArmBackend::kKortex};
std::string_view ArmBackendName(ArmBackend backend);  // "sim", "kortex"

/// One Gen3 arm driven over Kortex (--arm-backend kortex), as its driver counted the 1 kHz loop.
struct KortexArmCycles {
  std::string address;
  double refresh_per_s{0};  // Refreshes answered from Start to the end of the 1 kHz loop, per second
  std::uint64_t frames_sent{0}, feedback_received{0}, lost{0}, late{0};
  int longest_gap_cycles{0};
  std::uint64_t gaps{0};          // runs of cycles without an answer (bridged: the last command held)
  double longest_gap_ms{0};       // the longest time without an answer, monotonic
  std::uint64_t bridged{0};       // cycles whose command repeated the last one
  std::uint64_t lead_clamped{0};
  double rtt_p50_us{0}, rtt_p99_us{0};  // type 7 (common/percentile.h), from the histogram's 1 us counts
  std::int64_t rtt_max_us{0};
  std::string fault;  // empty: none
  bool servoing_restored{false};
};

/// The Kortex side of a controller run.
struct KortexControllerSummary {
  double active_s{0}, stop_s{0};  // the 1 kHz loop; the braking stop after it
  std::vector<KortexArmCycles> arms;
  std::string fault;  // empty: none
  long arm_status_messages{0};
  TimingSummary cycle_us;  // the arms' Read + Write per cycle, wall
};

/// What a run of the controller process did.
struct ControllerProcessSummary {
  double seconds{0};
  long trials{0};
  long bad_events{0};
  comm::TrustCounts refused;  // runner messages refused by bus_trust.h
  long implausible_feedback{0}, implausible_holds{0}, commands_refused{0};
  long clock_holds{0};  // driving trials ended because the clock to the runner was unknown or too uncertain
  long runner_silent_holds{0};
  std::vector<double> silent_hold_ms;  // per hold: the runner's last valid message to the hold
  std::uint64_t dropped_messages{0};
  comm::DatagramCounts datagrams;
  nlohmann::json auth;  // the lab key's refusals per channel (comm::ToJson(const MessageAuth*))
  nlohmann::json clock;  // this clock's offset to the runner's (comm::ToJson(const ClockClient&))
  HoldCounts steps;  // steps, active steps and holds by reason
  std::int64_t overruns{0};
  long mocap_frames{0}, arm_status_messages{0}, rejected_messages{0}, arm_commands_sent{0};
  double mocap_hz{0}, arm_status_hz_per_arm{0};
  TimingSummary step_us;  // the controller step, wall
  bool realtime{false};   // SCHED_FIFO was granted
  ArmBackend arm_backend{ArmBackend::kSim};
  std::optional<KortexControllerSummary> kortex;
  /// The stop signal that ended the process during a trial (0: none; between trials a signal is
  /// the ordinary way to stop a session controller). The process then exits 128 + it.
  int signal_in_trial{0};

  /// The `--summary-json` object (its timing summaries give p50, p99 and max).
  nlohmann::json ToJson() const;
};

}  // namespace slb::lab
