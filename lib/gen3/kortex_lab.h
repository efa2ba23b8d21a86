// The lab's Kortex arms as drivers: reads a lab config (data/lab/gen3_arms.toml; its format in
// lib/gen3/kortex/arm_config.h, plus an optional [driver] table of KortexDriverConfig) and its
// credentials file, and builds one KortexGen3Driver per backpack arm, matched by mount name;
// KortexArms runs them together from a 1 kHz loop (slb-controller --arm-backend kortex).
//
//   [driver]
//   feedback_budget_ms = 100       # [1, 60000] ms without an answer before the fault (unset: 5 x the
//                                  # limiter's stale-command timeout, kFeedbackBudgetPerStaleTimeout)
//   feedback_wait_us = 500         # integer in [0, 100000]
//   max_lead_deg = 5.0             # > 0
//   held_tolerance_deg = 2.0       # > 0
//   send_velocity = true
//   servoing_wait_ms = 2000        # [10, 60000]: SetServoingMode(LOW_LEVEL) to SERVOING_LOW_LEVEL
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gen3/kortex/arm_config.h"
#include "gen3/kortex_gen3_driver.h"
#include "model/backpack.h"

namespace slb::gen3 {

struct KortexLab {
  kortex::LabArms arms;
  kortex::Credentials credentials;
  KortexDriverConfig driver;
  std::string warning;  // e.g. a credentials file others can read
};

/// Reads the lab config and its credentials file; slb::Error names the file, line and field.
KortexLab LoadKortexLab(const std::filesystem::path& file);
/// The lab config of the real arms when none is given: $SLB_LAB_CONFIG when set and not empty,
/// else <data_dir>/lab/gen3_arms.toml (slb gen3 hold, slb-controller --arm-backend kortex).
std::filesystem::path DefaultKortexLabConfig(const std::filesystem::path& data_dir);

/// One driver per arm of `backpack`, in the backpack's order, each with the lab arm of the same
/// mount name (slb::Error naming the lab file when a mount has none).
std::vector<std::unique_ptr<KortexGen3Driver>> MakeKortexDrivers(const KortexLab& lab,
                                                                 const model::BackpackModel& backpack,
                                                                 const drivers::LimiterConfig& limits);

/// The lab's Kortex arms driven together, one Read and one Write per arm per cycle of the
/// caller's 1 kHz loop (slb-controller --arm-backend kortex and its bench). Times are the
/// commands' clock (BusClockUs in the controller process: the monotonic clock).
class KortexArms {
 public:
  /// One driver per backpack arm (MakeKortexDrivers); nothing is connected yet.
  KortexArms(const KortexLab& lab, const model::BackpackModel& backpack, const drivers::LimiterConfig& limits);
  ~KortexArms();  // deactivates what is still active (no braking phase: call Stop first)
  KortexArms(const KortexArms&) = delete;
  KortexArms& operator=(const KortexArms&) = delete;

  /// Configures and activates every arm, in order. Throws slb::Error with the failing driver's
  /// error (it names the address and the call); the arms already active are deactivated first.
  void Start();
  /// Reads every arm's answer to its last Refresh. fresh(a): arm a's answer came this cycle.
  void Read(std::int64_t now_us);
  bool fresh(int a) const { return fresh_[static_cast<std::size_t>(a)]; }
  const drivers::ArmState& state(int a) const { return state_[static_cast<std::size_t>(a)]; }
  /// Arm a's command through its driver (the limiter, the held wrist, the lead limit).
  void Write(int a, std::int64_t now_us, const drivers::ArmCommand& command);
  /// Arm a held by the limiter's braking hold (brakes to rest from where it is, then stays).
  void Hold(int a, std::int64_t now_us);
  /// The first fault any arm latched ("" when none); it names the arm's address.
  const std::string& fault() const { return fault_; }
  /// Brakes every active arm to rest (hold cycles on 1 ms deadlines until every joint is slower
  /// than 0.01 rad/s, at most `max_s`), then deactivates it (single-level servoing, sessions
  /// closed). `clock_us`: the commands' clock. Returns the deactivation errors ("" when none).
  std::string Stop(const std::function<std::int64_t()>& clock_us, double max_s = 2.0);

  int num_arms() const { return static_cast<int>(drivers_.size()); }
  const KortexGen3Driver& driver(int a) const { return *drivers_[static_cast<std::size_t>(a)]; }

 private:
  std::vector<std::unique_ptr<KortexGen3Driver>> drivers_;
  std::vector<drivers::ArmState> state_;
  std::vector<bool> fresh_;
  std::string fault_;
};

}  // namespace slb::gen3
