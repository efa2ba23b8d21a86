// What the bring-up tools for a real arm share (`slb gen3 probe | hold | jog`, lib/gen3/BRINGUP.md):
// the arm as the lab config describes it, the driver's figures they report, and the 1 kHz loop
// they run it from (absolute 1 ms deadlines on the monotonic clock, common/realtime.h's
// DeadlineLoop: missed slots counted and skipped, never caught up).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "gen3/kortex_gen3_driver.h"

namespace slb::gen3 {

/// One arm, as a bring-up tool drives it.
struct BringupArm {
  kortex::ArmConnection connection;
  kortex::Credentials credentials;
  KortexDriverConfig driver;
  drivers::LimiterConfig limits;
};

/// The arm at `address` as the lab config `lab_file` describes it: its credentials, wire and
/// driver settings, and its ports for that address unless given (else the config's [kortex]
/// defaults). *warning: the credentials file's warning ("" when none). Throws slb::Error naming
/// the file and field.
BringupArm BringupArmFromLab(const std::filesystem::path& lab_file, const std::string& address,
                             std::optional<int> tcp_port, std::optional<int> udp_port, std::string* warning);

/// The driver's figures of one run (KortexCycleStats, read out).
struct LinkReport {
  std::uint64_t frames_sent{0}, feedback_received{0}, lost{0}, late{0};
  std::uint64_t gaps{0};  // runs of cycles without an answer
  double longest_gap_ms{0.0};
  int longest_gap_cycles{0};
  std::uint64_t bridged{0};  // cycles that repeated the last command (gaps, and "not yet")
  std::uint64_t not_yet{0};  // WRONG_SERVOING_MODE before the first Refresh was served
  double feedback_budget_ms{0.0};
  double low_level_after_ms{0.0};           // SetServoingMode(LOW_LEVEL) to SERVOING_LOW_LEVEL
  double rtt_p50_us{0.0}, rtt_p99_us{0.0};  // type 7 (common/percentile.h)
  std::int64_t rtt_max_us{0};
  double max_command_step_deg{0.0};
  std::uint64_t step_capped{0};      // commands the limiter's step cap clipped
  std::uint64_t lead_clamped{0};     // positions the driver pulled back to max_lead_deg
  std::int64_t deadlines_missed{0};  // 1 ms slots the loop missed (skipped)
};
LinkReport LinkReportOf(const KortexGen3Driver& driver, std::int64_t deadlines_missed);

/// What every bring-up run in low-level servoing reports, whatever it commanded (hold, jog).
struct ServoingRun {
  std::string address;
  std::string arm_state_before;  // "ARMSTATE_SERVOING_READY", ...
  LinkReport link;
  bool servoing_restored{false};
  std::string fault;  // the driver's latched fault ("" when none)
  std::string error;  // why configure / activate / deactivate failed ("" when they did not)
  bool ok() const { return fault.empty() && error.empty() && servoing_restored; }
};

/// The one bring-up sequence: `arm`'s driver (J5-J7 held where they are measured) configured and
/// activated (low-level servoing entered as the arm enters it), `cycle(driver, k, now_us)` run at
/// 1 kHz (RunAtOneKilohertz) until it returns false, the driver deactivated (single-level servoing
/// restored, sessions closed), and *run filled. `cycle` is never called when configure or activate
/// failed (run->error says why).
void RunServoing(const BringupArm& arm, const model::ArmModel& model,
                 const std::function<bool(KortexGen3Driver& driver, std::int64_t k, std::int64_t now_us)>& cycle,
                 ServoingRun* run);

/// Runs `cycle(k, now_us)` on absolute 1 ms deadlines of the monotonic clock (k = 0, 1, ...; now_us
/// = MonotonicUs) until it returns false. Returns the slots missed.
std::int64_t RunAtOneKilohertz(const std::function<bool(std::int64_t k, std::int64_t now_us)>& cycle);

}  // namespace slb::gen3
