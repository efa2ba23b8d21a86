#include "lab/lcm_trial.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "comm/bus.h"
#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/clock_exchange.h"
#include "comm/plausible.h"
#include "comm/safe_subscribe.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/numbers.h"
#include "common/realtime.h"
#include "control/status_codes.h"
#include "lab/fault_report.h"
#include "lab/live_com_sup.h"
#include "lab/stop_rules.h"
#include "lab/stream_tally.h"
#include "lab/wire_record.h"
#include "model/model_files.h"
#include "sim/force_plates.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
#include "store/sample_io.h"

namespace slb::lab {

// Everything heard on the bus: the handlers, on the runner's thread inside the bus's Handle (so
// the database lookups of marker ids are safe), write into the open trial's state.
//
// What is believed (issue 9): the lab's trial events, belt status and button only with this trial's
// session and nonce; every stream only when plausible (comm/plausible.h: within its device's limits
// + margin, time stamp within 1 s of this machine's clock). Anything else is refused before it is
// recorded, counted (`foreign`, `implausible`) and not taken as a sign of the lab's life. Only the
// lab's stamped streams (belt status and button, 100 Hz, this trial's nonces) are signs of its life:
// motion capture, plates and arm status carry no nonce, so a spoofer could keep a dead lab alive.
struct LcmTrialExecutor::Receiver {
  // Which trial is open, and where its rows go.
  struct Target {
    int index{-1};
    std::int64_t session{0}, nonce{0};  // nonce 0: no trial open (nothing heard is this trial's)
    std::int64_t trial_id{0};
    std::int64_t origin_us{0};  // the trial's start on the session clock
    store::Recorder* recorder{nullptr};
    store::Database* database{nullptr};
  };

  // Everything of one trial: what was heard for it and the recording of it. Rebuilt as a whole when
  // a trial starts (`trial = TrialState(...)`), so nothing of one trial is carried into the next.
  struct TrialState {
    // `frame` has the marker set's size: comm::FromMessage decodes into it in place.
    TrialState(int num_markers, const Target& open) : target(open), frame(num_markers) {
      for (auto& q : arm_q) q.setZero();
    }
    Target target;
    bool recording{false};
    std::int64_t t0_us{0};  // wall clock of the belt command: the trial clock's zero (0: the belt never started)
    double commanded_mps{0};
    std::map<std::string, std::int64_t> marker_ids;  // by name, looked up as names first appear
    std::vector<store::MocapSample> mocap_rows;
    // What was heard (wall clock of arrival, µs).
    std::string lab_clock;  // lab_ready's detail: the lab's clock offset and uncertainty to the runner's
    std::string controller_clock;  // controller_ready's detail (Comp): the same of the controller
    bool lab_ready{false};
    std::string lab_fault;
    std::int64_t last_lab_us{0}, last_controller_us{0};
    HealthMeter health;  // what this trial recorded, for the live line
    std::array<double, model::kMaxPlates> plate_fz{};
    std::array<bool, model::kMaxPlates> plates_seen{};  // the plates heard in this trial (their nominal rate)
    int controller_mode{-1};
    bool button_pressed{true}, button_seen{false}, foot_lift{false};
    double belt_mps{0};
    model::MarkerFrame frame;
    bool have_frame{false}, new_frame{false};  // the last frame was plausible; a plausible one came
    std::array<model::FullJoints, model::kMaxArms> arm_q;
    std::array<int, model::kMaxArms> arm_state{-1, -1, -1, -1};  // the last arm_status_t.state per arm
    std::int64_t last_arm_status_us{0};                          // wall clock of the last arm status
    long rejected{0}, foreign{0}, implausible{0};
    std::string first_implausible;
    // Motion capture while recording, by the capture system's frame counter (issue 22): one sender
    // counts up by one per frame; a counter that repeats or goes back is a second publisher of the
    // stream (a second lab, a spoofer) and ends the trial; counters skipped are frames lost.
    long mocap_frames{0}, mocap_repeated{0}, mocap_gaps{0};
    std::int64_t first_mocap_frame{0}, last_mocap_frame{0}, mocap_missing{0}, longest_mocap_gap{0};
    std::string first_repeat;
    // Every stream's counts while recording (stream_tally.h): what should have come, what came.
    StreamTally tally;
    // The belt's stop, confirmed by this trial's treadmill status after `stop_us`.
    std::int64_t stop_us{0};
    bool belt_stopped{false};

    std::int64_t TrialTime(std::int64_t utime) const { return target.origin_us + (utime - t0_us); }
  };

  Receiver(const model::MarkerSet& marker_set, const model::BackpackModel& backpack_model,
           const comm::Bus* the_bus)
      : bus(the_bus),
        markers(marker_set),
        backpack(backpack_model),
        num_arms(static_cast<int>(backpack_model.arms.size())),
        trial(marker_set.size(), {}) {}
  const comm::Bus* bus;  // whose origin() names the sender of the message being handled
  const model::MarkerSet& markers;
  const model::BackpackModel& backpack;
  int num_arms;
  comm::PlausibleBounds bounds;
  std::int64_t heard_idle_us{0};  // the last lab_idle event (between trials) of a lab that knows its clock
  std::int64_t heard_controller_idle_us{0};  // the last controller_idle of a controller that knows its clock
  TrialState trial;

  /// Opens `target`'s trial (nonce 0: none, what is heard is dropped).
  void Open(const Target& open) { trial = TrialState(markers.size(), open); }

  // A row the recorder may take: dated near now, else counted and refused.
  bool Plausible(std::int64_t utime, const char* what, bool ok, const std::string& why) {
    if (ok && comm::PlausibleTime(utime, BusClockUs())) return true;
    ++trial.implausible;
    if (trial.first_implausible.empty()) {
      trial.first_implausible =
          std::string(what) + ": " + (ok ? "time stamp " + std::to_string(utime) + " us more than 1 s off" : why);
    }
    return false;
  }
  bool Ours(std::int64_t msg_session, std::int64_t msg_nonce) {
    if (msg_session == trial.target.session && msg_nonce == trial.target.nonce && trial.target.nonce != 0) return true;
    ++trial.foreign;
    return false;
  }
  // While the trial records: is this message of `stream` (of plate or arm `index`) recorded? No for
  // a second sender's or a duplicate (the tally counts both).
  bool Take(store::Stream stream, int index, std::int64_t utime) {
    return trial.tally.Arrived(stream, bus->origin(), index, utime) == StreamTally::Verdict::kRecord;
  }
  void Refuse(store::Stream stream, Refusal why) {
    if (trial.recording) trial.tally.Refused(stream, why);
  }
  template <typename Sample>
  void Record(const Sample& row) {
    trial.target.recorder->Push(row);
  }

  void OnEvent(const slb_lcm::trial_event_t& msg) {
    const auto sender = static_cast<comm::Sender>(msg.sender);
    if (sender != comm::Sender::kLab && sender != comm::Sender::kController) return;  // our own echo, others
    if (msg.kind == comm::kEventLabIdle) {  // the idle lab's beacon: the preflight's answer
      // Heard once the lab knows its clock to this one's (or says nothing of it).
      if (sender == comm::Sender::kLab && comm::ClockWordsKnown(msg.detail)) heard_idle_us = BusClockUs();
      return;
    }
    if (msg.kind == comm::kEventControllerIdle) {  // the idle controller's beacon: before a Comp trial
      if (sender == comm::Sender::kController && comm::ClockWordsKnown(msg.detail)) {
        heard_controller_idle_us = BusClockUs();
      }
      return;
    }
    if (!Ours(msg.session, msg.nonce) || !comm::PlausibleTime(msg.utime, BusClockUs())) return;
    if (msg.kind == comm::kEventLabReady && sender == comm::Sender::kLab) {
      trial.lab_ready = true;
      trial.lab_clock = msg.detail;  // the lab's clock to this one's, as it estimates it
    }
    if (msg.kind == comm::kEventControllerReady && sender == comm::Sender::kController)
      trial.controller_clock = msg.detail;  // the controller's clock to this one's, as it estimates it
    if (msg.kind == comm::kEventFault && trial.lab_fault.empty()) trial.lab_fault = msg.detail;
  }
  void OnMocap(const slb_lcm::mocap_frame_t& msg) {
    std::string why;
    TrialState& t = trial;
    if (!comm::FromMessage(msg, markers, &t.frame)) {
      t.have_frame = false;
      ++t.rejected;
      Refuse(store::Stream::kMocap, Refusal::kMalformed);
      return;
    }
    t.have_frame = Plausible(msg.utime, "motion capture", comm::PlausibleMarkers(t.frame, bounds, &why), why);
    if (!t.have_frame) Refuse(store::Stream::kMocap, Refusal::kImplausible);
    t.new_frame = t.new_frame || t.have_frame;
    if (!t.have_frame || !t.recording) return;
    if (!Take(store::Stream::kMocap, 0, msg.utime)) return;
    if (t.mocap_frames > 0 && msg.frame <= t.last_mocap_frame) {  // never two streams in one recording
      if (t.mocap_repeated++ == 0) {
        t.first_repeat = "frame " + std::to_string(msg.frame) + " after frame " + std::to_string(t.last_mocap_frame);
      }
      return;
    }
    if (t.mocap_frames == 0) {
      t.first_mocap_frame = msg.frame;
    } else if (msg.frame > t.last_mocap_frame + 1) {
      const std::int64_t lost = msg.frame - t.last_mocap_frame - 1;
      ++t.mocap_gaps;
      t.mocap_missing += lost;
      t.longest_mocap_gap = std::max(t.longest_mocap_gap, lost);
    }
    t.last_mocap_frame = msg.frame;
    ++t.mocap_frames;
    auto id = [&t](const std::string& name) {
      auto it = t.marker_ids.find(name);
      if (it == t.marker_ids.end()) it = t.marker_ids.emplace(name, t.target.database->MarkerId(name)).first;
      return it->second;
    };
    if (ToSamples(msg, t.target.trial_id, t.TrialTime(msg.utime), id, &t.mocap_rows)) {
      for (const auto& row : t.mocap_rows) Record(row);
      t.health.Frame(t.frame);  // the rate of frames recorded
    }
  }
  void OnPlate(const slb_lcm::force_plate_t& msg) {
    model::PlateReading r;
    if (!comm::FromMessage(msg, &r) || msg.plate < 0 || msg.plate >= model::kMaxPlates) {
      ++trial.rejected;
      Refuse(store::Stream::kForcePlate, Refusal::kMalformed);
      return;
    }
    std::string why;
    if (!Plausible(msg.utime, "force plate", comm::PlausiblePlate(r, bounds, &why), why)) {
      Refuse(store::Stream::kForcePlate, Refusal::kImplausible);
      return;
    }
    store::ForcePlateSample row;
    if (trial.recording && Take(store::Stream::kForcePlate, msg.plate, msg.utime) &&
        ToSample(msg, trial.target.trial_id, trial.TrialTime(msg.utime), &row)) {
      Record(row);
      trial.health.Count(LiveStream::kPlates);
      trial.plates_seen[static_cast<std::size_t>(msg.plate)] = true;
      trial.plate_fz[static_cast<std::size_t>(msg.plate)] = r.force_n.z();
      double fz = 0;
      for (const double f : trial.plate_fz) fz += f;
      trial.health.Plates(fz);
    }
  }
  void OnTreadmill(const slb_lcm::treadmill_t& msg) {
    if (!Ours(msg.session, msg.nonce)) return Refuse(store::Stream::kTreadmill, Refusal::kForeign);
    std::string why;
    if (!Plausible(msg.utime, "treadmill status", comm::PlausibleBelt(msg.belt_speed, bounds, &why), why)) {
      return Refuse(store::Stream::kTreadmill, Refusal::kImplausible);
    }
    TrialState& t = trial;
    t.last_lab_us = BusClockUs();
    t.belt_mps = msg.belt_speed;
    if (t.stop_us != 0 && msg.utime > t.stop_us && std::abs(msg.belt_speed) < 0.005) t.belt_stopped = true;
    store::TreadmillSample row;
    if (t.recording && Take(store::Stream::kTreadmill, 0, msg.utime) &&
        ToSample(msg, -t.commanded_mps, t.target.trial_id, t.TrialTime(msg.utime), &row)) {
      Record(row);
      t.health.Count(LiveStream::kBelt);
    }
  }
  void OnButton(const slb_lcm::button_t& msg) {
    if (!Ours(msg.session, msg.nonce)) return Refuse(store::Stream::kButton, Refusal::kForeign);
    if (!Plausible(msg.utime, "button", true, ""))
      return Refuse(store::Stream::kButton, Refusal::kImplausible);
    TrialState& t = trial;
    t.last_lab_us = BusClockUs();
    if (!t.recording) return;  // the stop rules watch the trial only
    if (!Take(store::Stream::kButton, 0, msg.utime)) return;
    t.button_seen = true;
    t.button_pressed = msg.pressed;
    t.foot_lift = t.foot_lift || msg.foot_lift;
    store::ButtonSample row;
    if (ToSample(msg, t.target.trial_id, t.TrialTime(msg.utime), &row)) {
      Record(row);
      t.health.Count(LiveStream::kButton);
    }
  }
  void OnArmStatus(const slb_lcm::arm_status_t& msg) {
    drivers::ArmState st;
    if (!comm::FromMessage(msg, num_arms, &st)) {
      ++trial.rejected;
      return Refuse(store::Stream::kArmStatus, Refusal::kMalformed);
    }
    std::string why;
    const model::ArmModel& arm = backpack.arms[static_cast<std::size_t>(msg.arm)];
    if (!Plausible(msg.utime, "arm status", comm::PlausibleArm(st, arm, bounds, &why), why)) {
      return Refuse(store::Stream::kArmStatus, Refusal::kImplausible);
    }
    trial.arm_q[static_cast<std::size_t>(msg.arm)] = st.q;
    trial.arm_state[static_cast<std::size_t>(msg.arm)] = msg.state;
    trial.last_arm_status_us = BusClockUs();
    trial.health.Arm(msg.arm, msg.state);
    store::ArmStatusSample row;
    if (trial.recording && Take(store::Stream::kArmStatus, msg.arm, msg.utime) &&
        ToSample(msg, trial.target.trial_id, trial.TrialTime(msg.utime), &row)) {
      Record(row);
      trial.health.Count(LiveStream::kArmStatus);
    }
  }
  void OnArmCommand(const slb_lcm::arm_command_t& msg) {
    drivers::ArmCommand c;
    bool hold = false;
    if (!comm::FromMessage(msg, num_arms, &c, &hold)) {
      ++trial.rejected;
      return Refuse(store::Stream::kArmCommand, Refusal::kMalformed);
    }
    if (!Ours(msg.session, msg.nonce)) return Refuse(store::Stream::kArmCommand, Refusal::kForeign);
    std::string why;
    const model::ArmModel& arm = backpack.arms[static_cast<std::size_t>(msg.arm)];
    if (!Plausible(msg.utime, "arm command", hold || comm::PlausibleCommand(c, arm, bounds, &why), why)) {
      return Refuse(store::Stream::kArmCommand, Refusal::kImplausible);
    }
    store::ArmCommandSample row;
    if (trial.recording && Take(store::Stream::kArmCommand, msg.arm, msg.utime) &&
        ToSample(msg, trial.target.trial_id, trial.TrialTime(msg.utime), &row)) {
      Record(row);
      trial.health.Count(LiveStream::kArmCommands);
    }
  }
  void OnController(const slb_lcm::controller_status_t& msg) {
    const bool ok = msg.mode >= 0 && msg.mode <= 3 && std::isfinite(msg.com_sup_distance) &&
                    std::abs(msg.com_sup_distance) < 10.0;
    if (!Plausible(msg.utime, "controller status", ok, "mode or CoM-SUP distance out of range")) {
      return Refuse(store::Stream::kController, Refusal::kImplausible);
    }
    trial.last_controller_us = BusClockUs();
    trial.controller_mode = msg.mode;
    store::ControllerSample row;
    if (trial.recording && Take(store::Stream::kController, 0, msg.utime) &&
        ToSample(msg, trial.target.trial_id, trial.TrialTime(msg.utime), &row)) {
      Record(row);
      trial.health.Count(LiveStream::kController);
    }
  }
};

// One run of the protocol for one plan, in its four phases: announce (trial_start), wait (for
// lab_ready and, in Comp, an active controller), run (belt on until a stop rule or a fault), stop
// (belt off and trial_end until the stop is confirmed).
class LcmTrialExecutor::Trial {
 public:
  Trial(LcmTrialExecutor* executor, const TrialPlan& plan, const store::Participant& participant,
        const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort)
      : ex_(*executor), r_(*executor->receiver_), plan_(plan), participant_(participant), live_(live), abort_(abort),
        comp_(model::ControllerOn(plan.condition)),
        where_(" on " + ex_.bus_->url()) {}

  TrialOutcome Run() {
    try {
      Announce();
      std::optional<Ending> end = Wait();
      if (!end) end = RunBelt();
      return Stop(*end);
    } catch (const std::exception& e) {
      return Stop(Fault(std::string("lcm trial: ") + e.what(), 0.0, FaultSource::kOther));
    }
  }

 private:
  // How the trial ends: `early` when it did not run to a stop rule (a fault, an abort before the belt).
  struct Ending {
    model::StopReason reason{model::StopReason::kTimeout};
    std::string why;
    bool early{false};
    double duration_s{0};
    FaultSource source{FaultSource::kOther};  // a fault's: whose it is (the next step)
    std::string where{};                      // a fault's: " on URL (...)"
  };
  // A fault `duration_s` into the trial (before the belt started: 0), with what it is about.
  Ending Fault(const std::string& why, double duration_s, FaultSource source, const std::string& where = "") {
    return Ending{model::StopReason::kFault, why, true, duration_s, source, where};
  }
  // A process's own fault event: its detail names the process ("slb-controller: ...").
  Ending ProcessFault(const std::string& detail, double duration_s) {
    const bool controller = detail.rfind("slb-controller", 0) == 0;
    return Fault(detail, duration_s, controller ? FaultSource::kController : FaultSource::kLab);
  }
  bool Aborted() const { return abort_ != nullptr && abort_->load(); }

  // 1. The trial's announcement: the lab puts the participant on the belt and answers lab_ready.
  void Announce() {
    comm::TrialStart start;
    start.trial = plan_.index;
    start.task = plan_.task;
    start.condition = plan_.condition;
    start.participant = participant_.id;
    start.height_m = participant_.height_m;
    start.mass_kg = participant_.mass_kg;
    start.seed = ex_.options_.seed;
    start.max_duration_s = plan_.max_duration_s;
    start.session = ex_.stamp_.session;
    start.nonce = ex_.stamp_.nonce;
    const slb_lcm::trial_event_t announce = comm::ToMessage(BusClockUs(), start, &ex_.stamp_);
    ex_.bus_->Publish(comm::kTrialEventChannel, announce);
    asked_us_ = last_alive_us_ = BusClockUs();
  }

  // 2. Until the lab is ready and, in Comp, the controller active (it needs a few frames).
  std::optional<Ending> Wait() {
    const Receiver::TrialState& t = r_.trial;
    while (!t.lab_ready && t.lab_fault.empty()) {
      if (BusClockUs() - asked_us_ > ex_.options_.lab_timeout_s * 1e6) {
        return Fault("no lab answered the trial start", 0.0, FaultSource::kLab,
                     " within " + FormatDuration(ex_.options_.lab_timeout_s) + where_ +
                         " (is `slb-lab --session` running on that URL?)");
      }
      if (Aborted()) return Ending{model::StopReason::kOperatorAbort, "", true, 0.0};
      Pump(10);
    }
    if (!t.lab_fault.empty())
      return Fault("the lab refused the trial: " + t.lab_fault, 0.0, FaultSource::kLab);
    while (comp_ && t.controller_mode != static_cast<int>(control::ControllerMode::kActive)) {
      if (!t.lab_fault.empty()) return ProcessFault(t.lab_fault, 0.0);
      if (BusClockUs() - asked_us_ > (ex_.options_.lab_timeout_s + ex_.options_.controller_timeout_s) * 1e6) {
        return Fault("the controller did not become active", 0.0, FaultSource::kController,
                     where_ + (t.controller_mode < 0
                                   ? " (no controller status: is `slb-controller --session` running?)"
                                   : " (it holds: stale inputs or rejected solutions)"));
      }
      Pump(10);
    }
    return std::nullopt;
  }

  // 3. Belt on (the trial clock's zero), recording, until a stop rule fires or the lab faults.
  Ending RunBelt() {
    Receiver::TrialState& t = r_.trial;
    t.t0_us = BusClockUs();
    t.commanded_mps = plan_.treadmill_speed_mps;
    t.tally.Begin(plan_.condition, sim::kNumPlates, r_.num_arms, t.t0_us);
    t.recording = true;
    CommandBelt(-plan_.treadmill_speed_mps);
    Publish(comm::kEventTreadmillOn, "");
    const auto silence_us = static_cast<std::int64_t>(ex_.options_.silence_s * 1e6);
    t.last_lab_us = t.last_controller_us = t.t0_us;
    LiveLine line(ex_, participant_, plan_.condition);
    const std::function<void(const LiveStatus&)> shown = [this](const LiveStatus& s) {
      last_live_ = s;
      live_(s);
    };
    for (;;) {
      Pump(2);
      const std::int64_t now = BusClockUs();
      const std::int64_t since = now - t.t0_us;
      const std::optional<model::StopReason> stop =
          StopNow(plan_, StopSignals{since, t.foot_lift, t.button_seen && !t.button_pressed, Aborted()});
      if (stop) return Ending{*stop, "", false, since * 1e-6};
      if (!t.lab_fault.empty()) return ProcessFault(t.lab_fault, since * 1e-6);  // a process's "fault" event
      if (!t.tally.second_sender().empty()) {
        return Fault("a second publisher of " + t.tally.second_sender() + " on the bus" + where_ +
                         ": two streams are never recorded as one",
                     since * 1e-6, FaultSource::kOther);
      }
      if (t.mocap_repeated > 0) {
        return Fault("a second publisher of " + std::string(comm::kMocapChannel) + " on the bus" + where_ +
                         " (motion-capture " + t.first_repeat + "): two streams are never recorded as one",
                     since * 1e-6, FaultSource::kOther);
      }
      const std::string nothing = " (nothing for " + FormatDuration(ex_.options_.silence_s) + where_ + ")";
      if (now - t.last_lab_us > silence_us) {
        return Fault("slb-lab stopped publishing", since * 1e-6, FaultSource::kLab, nothing);
      }
      if (comp_ && now - t.last_controller_us > silence_us) {
        controller_silent_ = true;
        return Fault("slb-controller stopped publishing its status", since * 1e-6, FaultSource::kController,
                     nothing);
      }
      if (live_) line.Update(since, &t, shown);
    }
  }

  // 4. Belt off and trial_end (on which the lab stops the belt itself and winds the trial down),
  // trial_end repeated every 20 ms until this trial's treadmill status confirms the belt at rest
  // (|v| < 5 mm/s after the stop), for at most 2 s; a belt never started needs no confirmation.
  TrialOutcome Stop(const Ending& end) {
    Receiver::TrialState& t = r_.trial;
    t.recording = false;
    t.stop_us = BusClockUs();
    t.belt_stopped = false;
    CommandBelt(0.0);
    const std::string reason(model::StopReasonName(end.reason));
    Publish(comm::kEventTrialEnd, reason);
    std::string stop_note;
    if (t.t0_us != 0 && live_ && last_live_) {  // once: the screen says STOPPING while the stop is confirmed
      LiveStatus stopping = *last_live_;
      stopping.stopping = true;
      live_(stopping);
    }
    if (t.t0_us != 0) {
      std::int64_t last_sent = BusClockUs();
      while (!t.belt_stopped && BusClockUs() - t.stop_us < 2000000) {
        if (BusClockUs() - last_sent >= 20000) {
          Publish(comm::kEventTrialEnd, reason);
          last_sent = BusClockUs();
        }
        Pump(5);
      }
      if (!t.belt_stopped) stop_note = "the treadmill did not confirm the belt's stop within 2 s";
    }
    TrialOutcome out;
    out.reason = end.reason;
    out.duration_s = end.duration_s;
    out.detail = end.why;
    out.belt_ran = t.t0_us != 0;
    if (t.t0_us != 0) Count(end, &out);
    if (end.reason == model::StopReason::kFault) {
      out.detail = DescribeFault(StateAtTheEnd(end));
      return out;
    }
    if (end.early) {
      if (!stop_note.empty()) out.detail += "; " + stop_note;
      return out;
    }
    std::vector<std::string> notes = Notes();
    if (!stop_note.empty()) notes.push_back(stop_note);
    // Frames the counter skipped, said with the outcome (the analysis counts a trial's valid frames
    // against those its duration implies; no threshold here ends the trial: the counter's step is
    // the capture system's, not known to be one per 10 ms for every lab).
    if (t.mocap_missing > 0) {
      const std::int64_t span = t.last_mocap_frame - t.first_mocap_frame + 1;
      notes.push_back("motion capture: " + std::to_string(t.mocap_missing) + " of " + std::to_string(span) +
                      " frame counts skipped (" + std::to_string(t.mocap_gaps) + " gaps, the longest " +
                      std::to_string(t.longest_mocap_gap) + ")");
    }
    for (const std::string& n : notes) out.detail += (out.detail.empty() ? "" : "; ") + n;
    return out;
  }

  // Each stream's completeness (stream_tally.h), after its rows are committed: stored counted in the
  // database, an independent count of what the recorder kept.
  void Count(const Ending& end, TrialOutcome* out) const {
    const Receiver::TrialState& t = r_.trial;
    try {
      t.target.recorder->Flush();
      store::Database* db = t.target.database;
      const std::int64_t trial_id = t.target.trial_id;
      out->completeness = t.tally.Finish(
          end.duration_s, t.stop_us,
          [&](store::Stream s) { return store::CountStoredMessages(db, s, trial_id); },
          ex_.options_.completeness);
      out->not_whole = store::NotWholeText(out->completeness);
    } catch (const std::exception& e) {
      out->completeness.clear();
      out->not_whole = std::string("its streams could not be counted: ") + e.what();
    }
  }

  // The belt's and the arms' state at the end of a faulted trial, for the operator.
  FaultState StateAtTheEnd(const Ending& end) const {
    const Receiver::TrialState& t = r_.trial;
    FaultState s;
    s.what = end.why;
    s.source = end.source;
    s.where = end.where;
    s.at_s = t.t0_us != 0 ? end.duration_s : -1.0;
    s.belt_started = t.t0_us != 0;
    s.belt_stop_confirmed = t.belt_stopped;
    s.condition = plan_.condition;
    s.controller_heard = t.controller_mode >= 0;
    s.controller_silent = controller_silent_ || end.source == FaultSource::kController;
    s.num_arms = r_.num_arms;
    s.arm_state = t.arm_state;
    if (t.last_arm_status_us != 0) s.arm_status_age_s = (BusClockUs() - t.last_arm_status_us) * 1e-6;
    return s;
  }

  // What the trial's receiver refused, said with its outcome.
  std::vector<std::string> Notes() const {
    const Receiver::TrialState& t = r_.trial;
    std::vector<std::string> notes;
    const std::uint64_t bad = static_cast<std::uint64_t>(t.rejected) + ex_.subs_->dropped() - ex_.dropped_before_;
    if (bad > 0) notes.push_back(std::to_string(bad) + " malformed message(s) ignored");
    const std::uint64_t refused = ex_.bus_->datagrams().refused() - ex_.refused_before_;
    if (refused > 0) notes.push_back(std::to_string(refused) + " broken LCM datagram(s) refused");
    if (!t.lab_clock.empty()) notes.push_back("lab " + t.lab_clock);
    if (!t.controller_clock.empty()) notes.push_back("controller " + t.controller_clock);
    const std::uint64_t unauthentic = ex_.Unauthentic() - ex_.unauthentic_before_;
    if (unauthentic > 0) notes.push_back(std::to_string(unauthentic) + " unauthenticated message(s) refused (lab key)");
    if (t.implausible > 0) {
      notes.push_back(std::to_string(t.implausible) + " implausible message(s) refused, not recorded (first: " +
                      t.first_implausible + ")");
    }
    if (t.foreign > 0) notes.push_back(std::to_string(t.foreign) + " message(s) of another session or trial refused");
    return notes;
  }

  // The live line at 10 Hz of the trial clock: LiveStatus with the one CoM-SUP (live_com_sup.h).
  class LiveLine {
   public:
    LiveLine(const LcmTrialExecutor& ex, const store::Participant& p, model::Condition condition)
        : condition_(condition),
          num_arms_(ex.receiver_->num_arms),
          com_sup_(ex.anthropometrics_, p.height_m, p.mass_kg,
                   model::WearsBackpack(condition) ? std::optional<model::BackpackModel>(ex.backpack_)
                                                   : std::nullopt,
                   ex.markers_, ex.backpack_.in_trunk) {}
    void Update(std::int64_t t_us, Receiver::TrialState* t, const std::function<void(const LiveStatus&)>& live) {
      if (t->new_frame) com_sup_.Frame(t->frame);
      if (!t->have_frame) com_sup_.Clear();  // the last frame did not decode or was implausible
      t->new_frame = false;
      if (t_us < next_us_) return;
      next_us_ += 100000;
      for (int a = 0; a < model::kMaxArms; ++a) com_sup_.Arm(a, t->arm_q[static_cast<std::size_t>(a)]);
      const bool active = t->controller_mode == static_cast<int>(control::ControllerMode::kActive);
      LiveStatus status{t_us * 1e-6, t->belt_mps, t->button_pressed, com_sup_.Value(),
                        LiveControllerState(condition_, active)};
      const int plates = static_cast<int>(std::count(t->plates_seen.begin(), t->plates_seen.end(), true));
      status.nominal_hz = NominalRates(condition_, std::max(1, plates), num_arms_);
      status.num_arms = model::WearsBackpack(condition_) ? num_arms_ : 0;
      t->health.Fill(t_us, &status);
      live(status);
    }

   private:
    model::Condition condition_;
    int num_arms_;
    LiveComSup com_sup_;
    std::int64_t next_us_{0};
  };

  void Publish(const char* kind, const std::string& detail) {
    const slb_lcm::trial_event_t e =
        comm::MakeEvent(BusClockUs(), plan_.index, kind, detail, comm::Sender::kRunner, &ex_.stamp_);
    ex_.bus_->Publish(comm::kTrialEventChannel, e);
  }
  void CommandBelt(double speed_mps) {
    slb_lcm::treadmill_t t{};
    t.utime = BusClockUs();
    t.belt_speed = speed_mps;
    ex_.stamp_.Apply(&t);
    ex_.bus_->Publish(comm::kTreadmillCommandChannel, t);
  }
  // The bus for `ms`, with the runner's heartbeat (runner_alive) every kRunnerAlivePeriodUs: while
  // it beats, the lab keeps the belt and the controller the arms.
  void Pump(int ms) {
    const std::int64_t now = BusClockUs();
    if (now - last_alive_us_ >= comm::kRunnerAlivePeriodUs) {
      Publish(comm::kEventRunnerAlive, "");
      last_alive_us_ = now;
    }
    ex_.bus_->Handle(ms);
  }

  bool controller_silent_{false};  // the controller fell silent during the belt
  std::optional<LiveStatus> last_live_;  // the last live update of the belt's run
  LcmTrialExecutor& ex_;
  Receiver& r_;
  const TrialPlan& plan_;
  const store::Participant& participant_;
  const std::function<void(const LiveStatus&)>& live_;
  const std::atomic<bool>* abort_;
  const bool comp_;
  const std::string where_;
  std::int64_t asked_us_{0}, last_alive_us_{0};
};

LcmTrialExecutor::LcmTrialExecutor(const LcmTrialOptions& options) : LcmTrialExecutor(options, nullptr) {}

LcmTrialExecutor::LcmTrialExecutor(const LcmTrialOptions& options, comm::Bus* bus) : options_(options) {
  if (bus == nullptr) {
    std::string key_words;
    std::optional<comm::LabKey> key = comm::ResolveLabKey(options_.lab_key, &key_words);
    std::fprintf(stderr, "slb session run: %s\n", key_words.c_str());
    own_bus_ = std::make_unique<comm::Bus>(options_.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : options_.lcm_url,
                                           key);
  }
  bus_ = bus != nullptr ? bus : own_bus_.get();
  const std::string ttl_warning = comm::CheckLcmUrl(bus_->url(), options_.allow_lcm_ttl);
  if (!ttl_warning.empty()) std::fprintf(stderr, "slb session run: %s\n", ttl_warning.c_str());
  stamp_.session = comm::NewNonce();
  const std::filesystem::path dir = options_.data_dir.empty() ? DataDir() : options_.data_dir;
  model::ModelFiles files = model::ModelFiles::Load(dir);
  markers_ = std::move(files.markers);
  backpack_ = std::move(files.backpack);
  anthropometrics_ = std::move(files.anthropometrics);
  receiver_ = std::make_unique<Receiver>(markers_, backpack_, bus_);
  Receiver* r = receiver_.get();
  subs_ = std::make_unique<comm::Subscriptions>(bus_, "slb session run");
  subs_->Add<slb_lcm::trial_event_t>(comm::kTrialEventChannel, [r](const auto& m) { r->OnEvent(m); });
  subs_->Add<slb_lcm::mocap_frame_t>(comm::kMocapChannel, [r](const auto& m) { r->OnMocap(m); });
  subs_->Add<slb_lcm::force_plate_t>(comm::kForcePlateChannel, [r](const auto& m) { r->OnPlate(m); });
  subs_->Add<slb_lcm::treadmill_t>(comm::kTreadmillStatusChannel, [r](const auto& m) { r->OnTreadmill(m); });
  subs_->Add<slb_lcm::button_t>(comm::kButtonChannel, [r](const auto& m) { r->OnButton(m); });
  subs_->Add<slb_lcm::arm_status_t>(comm::kArmStatusChannel, [r](const auto& m) { r->OnArmStatus(m); });
  subs_->Add<slb_lcm::arm_command_t>(comm::kArmCommandChannel, [r](const auto& m) { r->OnArmCommand(m); });
  subs_->Add<slb_lcm::controller_status_t>(comm::kControllerStatusChannel, [r](const auto& m) { r->OnController(m); });
  subs_->Add<slb_lcm::clock_sync_t>(comm::kClockChannel, [this](const auto& m) { AnswerClock(m); });
  // On a bus it is given (a test's memq://, whose scripted lab reacts inside Handle calls) the
  // test drives every Handle: no thread of its own there.
  if (own_bus_) idle_ = std::thread([this] { IdleLoop(); });
}

void LcmTrialExecutor::IdleLoop() {
  while (!stop_idle_.load()) {
    if (bus_wanted_.load() == 0) {
      std::unique_lock<std::mutex> lock(bus_mutex_, std::try_to_lock);
      if (lock.owns_lock()) {
        bus_->Handle(20);
        continue;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::unique_lock<std::mutex> LcmTrialExecutor::BusTurn() {
  ++bus_wanted_;
  std::unique_lock<std::mutex> lock(bus_mutex_);
  --bus_wanted_;
  return lock;
}

// t2 is the kernel's receive time, so the time a request waited in the socket is not in the
// exchange's delay (δ = (t4 − t1) − (t3 − t2)) and a late answer is as good as a prompt one. But a
// request that waited longer than the request period was queued while the runner did not read the
// bus (a stopped or starved process), behind newer ones: of such a backlog one request is answered (at
// most one per kStaleAnswerGapUs), not all. Answering a backlog of seconds at once sent ~50 answers
// in 0.3 ms, which overflowed lcm-logger's subscription queue (liblcm's default, 30 messages) and
// lost the trial_start published behind them.
void LcmTrialExecutor::AnswerClock(const slb_lcm::clock_sync_t& request) {
  const std::int64_t now = BusClockUs(), age = bus_->arrival_age_us();
  if (age > comm::ClockClient::kRequestPeriodUs) {
    if (now - last_stale_answer_us_ < kStaleAnswerGapUs) return;
    last_stale_answer_us_ = now;
  }
  slb_lcm::clock_sync_t answer;
  if (comm::ClockAnswerTo(request, now - age, BusClockUs(), &answer)) bus_->Publish(comm::kClockChannel, answer);
}

LcmTrialExecutor::~LcmTrialExecutor() {
  stop_idle_.store(true);
  if (idle_.joinable()) idle_.join();
}

std::uint64_t LcmTrialExecutor::Unauthentic() const { return bus_->auth() != nullptr ? bus_->auth()->refused() : 0; }

std::string LcmTrialExecutor::Preflight(const TrialPlan* next) {
  const std::unique_lock<std::mutex> turn = BusTurn();
  const bool comp = next != nullptr && model::ControllerOn(next->condition);
  const std::int64_t asked = BusClockUs();
  const std::int64_t recent = asked - 1500000;  // the beacons come once a second
  auto lab = [&] { return receiver_->heard_idle_us > 0 && receiver_->heard_idle_us >= recent; };
  auto controller = [&] {
    return !comp ||
           (receiver_->heard_controller_idle_us > 0 && receiver_->heard_controller_idle_us >= recent);
  };
  while (!(lab() && controller()) && BusClockUs() - asked < options_.preflight_s * 1e6) bus_->Handle(50);
  std::string missing;
  if (!lab()) {
    missing = "no lab answered within " + FormatNumber(options_.preflight_s) + " s on " + bus_->url() +
              " (no lab_idle on " + comm::kTrialEventChannel + "): start `slb-lab --session` on that URL" +
              (comp ? " (and `slb-controller --session` for this Comp trial)"
                    : ", for Comp also `slb-controller --session`") +
              ", or the real lab's bridges";
  } else if (!controller()) {
    missing = "no controller answered within " + FormatNumber(options_.preflight_s) + " s on " + bus_->url() +
              " (no controller_idle on " + comm::kTrialEventChannel +
              "): this is a Comp trial, the arms need it: start `slb-controller --session` on that URL";
  }
  return missing;
}

TrialOutcome LcmTrialExecutor::Run(const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
                                   store::Database* database, store::Recorder* recorder,
                                   const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) {
  const std::unique_lock<std::mutex> turn = BusTurn();  // the trial has the bus to itself
  // What queued up since the last trial (its belt's wind-down, heard during the rest) is not this
  // trial's: handled with no trial open, and forgotten.
  receiver_->Open(Receiver::Target{});
  while (bus_->HandleReady() > 0) {
  }
  dropped_before_ = subs_->dropped();  // the counts are the executor's: this trial's share
  refused_before_ = bus_->datagrams().refused();
  unauthentic_before_ = Unauthentic();
  stamp_.nonce = comm::NewNonce();  // the trial's identity on the wire
  receiver_->Open(Receiver::Target{plan.index, stamp_.session, stamp_.nonce, trial_id, plan.clock_origin_us, recorder, database});
  return Trial(this, plan, participant, live, abort).Run();
}

}  // namespace slb::lab
