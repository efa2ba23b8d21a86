// The boundary between the protocol runner (what trial comes next, with which settings, and what
// the experimenter wants) and the lab that runs a trial (the virtual lab in process, or the real
// processes over LCM). The runner creates the trial row in the database; the executor runs the
// trial from "treadmill on" to "treadmill off", streams every sample into the recorder with that
// trial id, watches the stop rules and returns how the trial ended.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "model/marker_set.h"
#include "model/study.h"
#include "model/types.h"
#include "store/database.h"
#include "store/recorder.h"
#include "store/records.h"

namespace slb::lab {

/// One trial as the protocol defines it.
struct TrialPlan {
  int index{0};                  // 0-based position in the session
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  int repetition{1};             // 1..trials_per_condition
  int repetitions{5};            // trials per condition
  double treadmill_speed_mps{0.04};  // backward belt speed
  double max_duration_s{7.5};
  bool stop_on_button_release{true};
  bool stop_on_foot_lift{true};
  /// Where the trial starts on the session clock (µs; the runner's trials.start_utime). Executors
  /// stamp recorded samples as clock_origin_us + time since the trial's start (the belt command),
  /// so samples, events and start_utime share one clock.
  std::int64_t clock_origin_us{0};
};

/// What drives the arms during a trial, as the live line shows it.
enum class ControllerState {
  kOff,       // no arms (HOnly)
  kHold,      // the arms hold their home posture (NoComp)
  kActive,    // the balance controller drives them (Comp)
  kSafeHold,  // Comp, but the controller holds them (stale inputs, a rejected solution, not active yet)
};
/// Its word on the experimenter's screen: "off", "hold", "active", "safe-hold".
constexpr std::string_view ControllerStateName(ControllerState s) {
  switch (s) {
    case ControllerState::kOff: return "off";
    case ControllerState::kHold: return "hold";
    case ControllerState::kActive: return "active";
    case ControllerState::kSafeHold: return "safe-hold";
  }
  return "?";
}
/// The state of a trial of `condition` whose controller (Comp) is `active`; every executor's rule.
constexpr ControllerState LiveControllerState(model::Condition condition, bool active) {
  if (model::ControllerOn(condition)) return active ? ControllerState::kActive : ControllerState::kSafeHold;
  return model::WearsBackpack(condition) ? ControllerState::kHold : ControllerState::kOff;
}

/// The streams whose live rate the experimenter sees, each against its nominal rate
/// (comm/channels.h).
enum class LiveStream { kMocap, kPlates, kBelt, kButton, kArmStatus, kArmCommands, kController };
inline constexpr int kNumLiveStreams = 7;
/// "mocap", "plates", "belt", "button", "arm status", "arm commands", "controller".
constexpr std::string_view LiveStreamName(LiveStream s) {
  switch (s) {
    case LiveStream::kMocap:
      return "mocap";
    case LiveStream::kPlates:
      return "plates";
    case LiveStream::kBelt:
      return "belt";
    case LiveStream::kButton:
      return "button";
    case LiveStream::kArmStatus:
      return "arm status";
    case LiveStream::kArmCommands:
      return "arm commands";
    case LiveStream::kController:
      return "controller";
  }
  return "?";
}
using StreamRates = std::array<double, kNumLiveStreams>;  // by LiveStream, messages per second
/// What each stream should carry in a trial of `condition` with `plates` force plates and
/// `arms` arms (comm/channels.h's rates; 0: the stream is not expected): arm status whenever the
/// backpack is worn, arm commands and controller status only when the controller drives the arms.
StreamRates NominalRates(model::Condition condition, int plates, int arms);

/// What the experimenter sees during a trial (at about 10 Hz of the trial clock).
struct LiveStatus {
  double t_s{0};
  double belt_speed_mps{0};  // measured, as stored: negative = backward
  bool button_pressed{true};
  double com_sup_m{0};  // the paper's model on the last motion-capture frame (live_com_sup.h); NaN: not seen
  ControllerState controller_state{ControllerState::kOff};
  // Stream health, from what the executor records (HealthMeter): each stream's messages per second
  // since the previous update (NaN: no update yet) against its nominal rate (0: not expected in
  // this trial); markers occluded in the last frame (-1: no frame); the load on the force plates,
  // N = -(sum of F_z), the body's weight on the belt (NaN: none).
  StreamRates rate_hz{NaNRates()};
  StreamRates nominal_hz{};
  int occluded_markers{-1};
  double plate_load_n{std::numeric_limits<double>::quiet_NaN()};
  // The arms as their own status last said (arm_status_t.state per arm, -1: none heard).
  int num_arms{0};
  std::array<int, model::kMaxArms> arm_state{-1, -1, -1, -1};
  /// The belt has been commanded off and the executor waits for the treadmill to confirm it: one
  /// update, a copy of the last one (over LCM; in process the stop is immediate).
  bool stopping{false};

  double rate(LiveStream s) const { return rate_hz[static_cast<std::size_t>(s)]; }
  double nominal(LiveStream s) const { return nominal_hz[static_cast<std::size_t>(s)]; }
  static StreamRates NaNRates() {
    StreamRates r;
    r.fill(std::numeric_limits<double>::quiet_NaN());
    return r;
  }
};

/// Counts what the executor records, per stream, for LiveStatus's stream health.
class HealthMeter {
 public:
  void Count(LiveStream s, int n = 1) { counts_[static_cast<std::size_t>(s)] += n; }
  void Frame(const model::MarkerFrame& f) {
    Count(LiveStream::kMocap);
    ++frames_;
    occluded_ = 0;
    for (int i = 0; i < f.size(); ++i) occluded_ += f.Visible(i) ? 0 : 1;
  }
  /// `fz_n`: the sum of F_z over the plates (negative when standing on them).
  void Plates(double fz_n) { load_n_ = -fz_n; }
  void Arm(int arm, int state) {
    if (arm >= 0 && arm < model::kMaxArms) arm_state_[static_cast<std::size_t>(arm)] = state;
  }
  /// The rates since the previous Fill (none at the first), the last frame, load and arm states.
  void Fill(std::int64_t now_us, LiveStatus* s) {
    if (last_us_ >= 0 && now_us > last_us_) {
      for (std::size_t k = 0; k < counts_.size(); ++k) {
        s->rate_hz[k] =
            static_cast<double>(counts_[k] - last_counts_[k]) * 1e6 / static_cast<double>(now_us - last_us_);
      }
    }
    last_us_ = now_us;
    last_counts_ = counts_;
    s->occluded_markers = frames_ > 0 ? occluded_ : -1;
    s->plate_load_n = load_n_;
    s->arm_state = arm_state_;
  }

 private:
  std::array<std::int64_t, kNumLiveStreams> counts_{}, last_counts_{};
  std::int64_t frames_{0}, last_us_{-1};
  int occluded_{0};
  double load_n_{std::numeric_limits<double>::quiet_NaN()};
  std::array<int, model::kMaxArms> arm_state_{-1, -1, -1, -1};
};

struct TrialOutcome {
  model::StopReason reason{model::StopReason::kTimeout};
  double duration_s{0};
  std::string detail;  // e.g. what fault
  /// The belt was commanded on in this trial (false: a fault or an abort before the belt started;
  /// the participant stood still, so the runner gives no rest).
  bool belt_ran{true};
  /// Each stream's counts at the source (lib/lab/stream_tally.h; empty: not counted, e.g. the
  /// in-process lab, whose streams are its own) and what makes the trial not whole: "" when every
  /// stream is whole. A trial that is not whole is not completed (model::StatusFor).
  std::vector<store::StreamCompleteness> completeness{};
  std::string not_whole{};
};

class TrialExecutor {
 public:
  virtual ~TrialExecutor() = default;
  /// Runs one trial for `participant`, recording into `recorder` under `trial_id`. Returns when a
  /// stop rule fires, the time limit is reached, `abort` becomes true (operator_abort) or a fault
  /// occurs. `live` may be empty. Must not throw for lab faults: return kFault with a detail.
  /// `database` is the runner's connection, for lookups on the calling thread only (marker ids);
  /// every sample goes through `recorder`.
  virtual TrialOutcome Run(const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
                           store::Database* database, store::Recorder* recorder,
                           const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) = 0;
  /// "sim" or "lcm": stored with the session.
  virtual std::string backend() const = 0;
  /// Before the first trial (`next` null: is the lab there?) and before each trial's countdown
  /// (`next`: the trial; in Comp the controller must answer too): "" when everything the trial
  /// needs answers (the in-process lab always does), else what is missing and what to start, said
  /// so the operator can act on it.
  virtual std::string Preflight(const TrialPlan* /*next*/) { return ""; }
};

}  // namespace slb::lab
