// What the session runner tells the lab and the controller processes about a trial, on
// SLB_TRIAL_EVENT (trial_event_t). `kind` says what happened; for "trial_start" the `detail` is a
// JSON object with the trial's settings, so that lcm-spy shows it and any process can read it:
//   {"task":"frontal_bow","condition":"Comp","participant":"P01","height_m":1.74,"mass_kg":73.7,
//    "seed":1,"max_duration_s":7.5}
// Kinds: from the runner "trial_start", "treadmill_on", "runner_alive" (every 20 ms from
// trial_start to trial_end), "trial_end" (detail: the stop reason); from the lab "lab_idle" (1 Hz
// between trials; detail: its clock, comm/clock_exchange.h ClockWords), from the controller
// (slb-controller --session) "controller_idle" (the same, so the runner's preflight finds a
// missing controller before a Comp trial's countdown), "lab_ready" (the trial's participant stands on the belt), "button_release",
// "foot_lift", "fault" (also from the controller; detail: why).
// Every event carries its sender, the runner's session nonce, the trial's nonce and the sender's
// sequence number (bus_trust.h); the trial's identity is its nonce, never its index.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "comm/bus_trust.h"
#include "model/study.h"
#include "slb_lcm/trial_event_t.hpp"

namespace slb::comm {

inline constexpr const char* kEventTrialStart = "trial_start";
inline constexpr const char* kEventTreadmillOn = "treadmill_on";
inline constexpr const char* kEventTrialEnd = "trial_end";
inline constexpr const char* kEventRunnerAlive = "runner_alive";
inline constexpr const char* kEventFault = "fault";
inline constexpr const char* kEventLabIdle = "lab_idle";
inline constexpr const char* kEventControllerIdle = "controller_idle";
inline constexpr const char* kEventLabReady = "lab_ready";
// The controller's answer to a Comp trial_start: its clock to the runner's in words (ClockWords).
inline constexpr const char* kEventControllerReady = "controller_ready";
inline constexpr const char* kEventButtonRelease = "button_release";
inline constexpr const char* kEventFootLift = "foot_lift";

/// The settings of one trial as the runner announces them; the task and the condition are words
/// of the study vocabulary on the wire (model/study.h) and its enums here.
struct TrialStart {
  int trial{0};  // the trial's 0-based index in the session
  std::int64_t session{0}, nonce{0};  // the runner's session nonce, the trial's nonce (from the message)
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  std::string participant;
  double height_m{0}, mass_kg{0};
  std::uint64_t seed{1};
  double max_duration_s{7.5};
};

/// An event without trust fields (sender unknown, no nonces): for logs and tests; receivers drop it.
slb_lcm::trial_event_t MakeEvent(std::int64_t utime, int trial, const std::string& kind, const std::string& detail);
/// An event from `sender`, stamped with its session, trial nonce and next sequence number.
slb_lcm::trial_event_t MakeEvent(std::int64_t utime, int trial, const std::string& kind, const std::string& detail,
                                 Sender sender, Stamp* stamp);
/// The trial_start of `t` without trust fields (logs, tests): a lab or controller ignores it.
slb_lcm::trial_event_t ToMessage(std::int64_t utime, const TrialStart& t);
/// The trial_start of `t`, from the runner, stamped (`stamp` holds the session and the trial nonce).
slb_lcm::trial_event_t ToMessage(std::int64_t utime, const TrialStart& t, Stamp* stamp);
/// Reads a "trial_start" event (its session and nonce as they are; TrialEventInbox requires them).
/// Returns nothing and says why in `error` when the detail is not
/// the JSON object above (missing or mistyped field, a task or condition outside the study
/// vocabulary, height or mass out of range).
std::optional<TrialStart> FromMessage(const slb_lcm::trial_event_t& m, std::string* error);

/// What a lab or controller process keeps of the runner's events and commands (its LCM handlers),
/// with the checks of bus_trust.h: the latest trial_start not yet taken, the trial it is in (session,
/// nonce, index), whether the runner ended it, and when the runner last gave a valid sign of life.
/// A trial_start is taken from the runner while no trial runs, or from the running session (the
/// runner moved on); every other runner message needs the running trial's session and nonce, a
/// sequence number above the last one taken and a plausible time stamp. A malformed trial_start
/// is counted and reported on stderr as `<process>: ignored: <why>`, never taken; refused messages
/// are counted by reason and the first few reported.
struct TrialEventInbox {
  explicit TrialEventInbox(const char* process_name) : process(process_name) {}
  const char* process;
  std::optional<TrialStart> pending_start;
  std::int64_t session{0}, nonce{0};  // the trial taken last (0: none)
  int trial{-1};
  bool ended{true};                   // the runner's trial_end for it came, or the process ended it
  std::int64_t last_runner_us{0};     // wall clock of the runner's last valid message
  long bad_events{0};
  TrustCounts refused;

  void OnEvent(const slb_lcm::trial_event_t& msg);
  /// A runner command for the running trial (the belt): true when it passes the checks (then it
  /// is also a sign of life).
  bool AcceptRunnerCommand(std::int64_t msg_session, std::int64_t msg_nonce, std::int64_t seq, std::int64_t utime);
  /// A command from the controller for the running trial (the arms; `gate` per arm).
  bool AcceptControllerCommand(std::int64_t msg_session, std::int64_t msg_nonce, std::int64_t seq, std::int64_t utime,
                               SequenceGate* gate);
  bool running() const { return nonce != 0 && !ended; }
  /// The runner said nothing valid for kRunnerSilenceUs during a trial.
  bool RunnerSilent(std::int64_t now_us) const { return running() && now_us - last_runner_us > kRunnerSilenceUs; }

 private:
  bool Refuse(long* counter, const char* why, const slb_lcm::trial_event_t* msg);
  SequenceGate events_seq_, commands_seq_;
};

}  // namespace slb::comm
