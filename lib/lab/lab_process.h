// The virtual lab as a process (slb-lab), in real time over LCM (channels: lib/comm/channels.h):
// the lab step (lab_step.h) at 1 kHz publishing motion capture, force plates, treadmill, button
// and arm status, taking treadmill and arm commands. The arms are behind their simulated Gen3
// drivers, so a stale or missing command brakes them to a hold.
// With Kortex arms (`kortex_arms`, slb-lab --arms kortex) each simulated arm is served over Kinova's
// Kortex protocol instead (lab::KortexArmRack: one endpoint per arm at the lab config's address,
// pumped from this loop between ticks, for the process's whole life, trials or not): the driver
// that runs a real Gen3 (slb-controller --arm-backend kortex) commands it, and the lab neither
// takes arm commands from LCM nor publishes arm status (the controller publishes both).
//
// Two modes:
// - one trial (default): `trial` describes it; it runs for `duration_s` of simulated time (the belt
//   starts on a treadmill command or at `start_belt_mps`).
// - session: the lab of `slb session run --lab lcm`. Between trials it stands idle and says so
//   (lab_idle, 1 Hz); a trial_start event from the runner (lib/comm/trial_wire.h) puts that trial's
//   participant on the belt (the same virtual participant and trial variation as the in-process
//   lab, virtual_trial.h), it answers lab_ready and runs until the runner's trial_end. It takes
//   only the running trial's commands (comm/bus_trust.h) and, when the runner gives no valid sign
//   of life for comm::kRunnerSilenceUs, stops the belt, says "fault" and ends the trial once the
//   belt is at rest.
//   `duration_s` is then the process's lifetime (0 = until SIGINT/SIGTERM).
// The simulated world runs on the wall clock: after a late tick the missed milliseconds are
// simulated back to back (DeadlineLoop::WaitCatchUp), so its time stamps never fall behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "comm/bus_trust.h"
#include "comm/bus_options.h"
#include "comm/lcm_datagram.h"
#include "model/study.h"

namespace slb::lab {

struct LabProcessOptions {
  comm::BusOptions bus;            // --lcm-url, the lab key, the test clock skew (comm/bus_options.h)
  std::filesystem::path data_dir;  // empty: slb::DataDir()
  bool session{false};
  double duration_s{10};           // one trial: simulated time; session: lifetime (0 = until a signal)
  // One trial:
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kComp};
  std::string participant{"P01"};
  double height_m{1.74}, mass_kg{73.7};
  std::uint64_t seed{1};
  std::optional<double> start_belt_mps;  // backward, m/s
  // The arms over Kortex:
  bool kortex_arms{false};
  std::filesystem::path lab_config;            // empty: <data_dir>/lab/gen3_arms_virtual.toml
  std::vector<std::string> kortex_addresses;   // empty: the lab config's; else one per backpack arm
};

/// One arm's Kortex endpoint (--arms kortex), as it counted its traffic.
struct KortexEndpointSummary {
  std::string address;
  std::uint64_t refreshes{0}, feedbacks{0}, error_frames{0}, dropped{0}, faults{0}, sessions_opened{0};
  std::string arm_state;  // Kortex's ArmState name at the end
};

/// What a run of the lab process did.
struct LabProcessSummary {
  double seconds{0};  // simulated (one trial) or lifetime (session)
  long trials{0};
  long mocap_frames{0}, plate_messages{0}, arm_status_messages{0};
  long arm_commands_received{0}, arm_commands_rejected{0};
  long bad_events{0};                 // malformed trial events
  comm::TrustCounts refused;          // runner and controller messages refused by bus_trust.h
  long implausible_belt_commands{0};
  long runner_silent_stops{0};
  std::vector<double> silent_belt_stop_ms;  // per stop: the runner's last valid message to the belt at rest
  std::uint64_t dropped_messages{0};  // messages the subscriptions refused
  comm::DatagramCounts datagrams;
  nlohmann::json auth;                // the lab key's refusals per channel (comm::ToJson(const MessageAuth*))
  nlohmann::json clock;               // this clock's offset to the runner's (comm::ToJson(const ClockClient&))
  long overruns{0};
  double trial_setup_ms_max{0};
  std::string stop{"none"};  // the last trial's stop rule ("none": the runner or the time limit ended it)
  double stop_s{0};
  double mean_com_sup_model_m{0}, mean_com_sup_physics_m{0};  // the paper model on the markers; the simulator's true CoM
  bool realtime{false};      // SCHED_FIFO was granted
  bool kortex_arms{false};   // the arms served over Kortex
  std::vector<KortexEndpointSummary> kortex_endpoints;  // --arms kortex
  /// The stop signal that ended a session's trial (0: none; between trials a signal is the
  /// ordinary way to stop a session lab). The process then exits 128 + it.
  int signal_in_trial{0};

  /// The `--summary-json` object.
  nlohmann::json ToJson() const;
};

/// Runs until done or a stop signal; returns the run's summary.
/// Throws slb::Error when LCM cannot be opened or the data files are bad.
LabProcessSummary RunLabProcess(const LabProcessOptions& options);

}  // namespace slb::lab
