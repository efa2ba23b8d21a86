#include "lab/lcm_trial.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/plausible.h"
#include "common/realtime.h"
#include "comm/bus.h"
#include "comm/safe_subscribe.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "control/status_codes.h"
#include "lab/wire_record.h"
#include "lab/stop_rules.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/numbers.h"
#include "model/body_pose.h"
#include "model/system_model.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"

namespace slb::lab {

// Everything heard on the bus, and the recording of it while a trial runs. The handlers run on
// the runner's thread inside lcm.handleTimeout(), so the database lookups (marker ids) are safe.
//
// What is believed (issue 9): the lab's trial events, belt status and button only with this trial's
// session and nonce; every stream only when plausible (comm/plausible.h: within its device's limits
// + margin, time stamp within 1 s of this machine's clock). Anything else is refused before it is
// recorded, counted (`foreign`, `implausible`) and not taken as a sign of the lab's life. Only the
// lab's stamped streams (belt status and button, 100 Hz, this trial's nonces) are signs of its life:
// motion capture, plates and arm status carry no nonce, so a spoofer could keep a dead lab alive.
struct LcmTrialExecutor::Receiver {
  const model::MarkerSet* markers{nullptr};
  const model::BackpackModel* backpack{nullptr};
  int num_arms{0};
  comm::PlausibleBounds bounds;
  // The trial being run.
  int trial_index{-1};
  std::int64_t session{0}, nonce{0};
  std::int64_t trial_id{0};
  store::Recorder* recorder{nullptr};
  store::Database* database{nullptr};
  bool recording{false};
  std::int64_t t0_us{0};  // wall clock of the belt command: the trial clock's zero
  double commanded_mps{0};
  std::map<std::string, std::int64_t> marker_ids;  // by name, looked up as names first appear
  std::vector<store::MocapSample> mocap_rows;
  // What was heard (wall clock of arrival, µs).
  bool lab_ready{false};
  std::string lab_fault;
  std::int64_t last_lab_us{0}, last_controller_us{0};
  std::int64_t heard_idle_us{0};  // the last lab_idle event (between trials)
  HealthMeter health;              // what this trial recorded, for the live line
  std::array<double, model::kMaxPlates> plate_fz{};
  int controller_mode{-1};
  double controller_com_sup{std::numeric_limits<double>::quiet_NaN()};
  bool button_pressed{true}, button_seen{false}, foot_lift{false};
  double belt_mps{0};
  model::MarkerFrame frame;
  bool have_frame{false};
  std::array<model::FullJoints, model::kMaxArms> arm_q{};
  long rejected{0}, foreign{0}, implausible{0};
  std::string first_implausible;
  // The belt's stop, confirmed by this trial's treadmill status after `stop_us`.
  std::int64_t stop_us{0};
  bool belt_stopped{false};

  // A row the recorder may take: dated near now, else counted and refused.
  bool Plausible(std::int64_t utime, const char* what, bool ok, const std::string& why) {
    if (ok && comm::PlausibleTime(utime, BusClockUs())) return true;
    ++implausible;
    if (first_implausible.empty()) {
      first_implausible = std::string(what) + ": " + (ok ? "time stamp " + std::to_string(utime) + " us more than 1 s off" : why);
    }
    return false;
  }
  bool Ours(std::int64_t msg_session, std::int64_t msg_nonce) {
    if (msg_session == session && msg_nonce == nonce && nonce != 0) return true;
    ++foreign;
    return false;
  }

  void StartTrial(int index) {
    marker_ids.clear();
    trial_index = index;
    recording = false;
    lab_ready = false;
    lab_fault.clear();
    last_lab_us = last_controller_us = 0;
    controller_mode = -1;
    controller_com_sup = std::numeric_limits<double>::quiet_NaN();
    button_pressed = true;
    button_seen = foot_lift = false;
    belt_mps = 0;
    have_frame = false;
    for (auto& q : arm_q) q.setZero();
    t0_us = 0;  // the belt of this trial has not started: its stop needs no confirmation
    stop_us = 0;
    belt_stopped = false;
    rejected = foreign = implausible = 0;
    first_implausible.clear();
    health = HealthMeter();
    plate_fz.fill(0.0);
  }
  std::int64_t origin_us{0};  // the trial's start on the session clock
  std::int64_t TrialTime(std::int64_t utime) const { return origin_us + (utime - t0_us); }

  void OnEvent(const slb_lcm::trial_event_t& msg) {
    const auto sender = static_cast<comm::Sender>(msg.sender);
    if (sender != comm::Sender::kLab && sender != comm::Sender::kController) return;  // our own echo, others
    if (msg.kind == comm::kEventLabIdle) {  // the idle lab's beacon: the preflight's answer
      if (sender == comm::Sender::kLab) heard_idle_us = BusClockUs();
      return;
    }
    if (!Ours(msg.session, msg.nonce) || !comm::PlausibleTime(msg.utime, BusClockUs())) return;
    if (msg.kind == comm::kEventLabReady && sender == comm::Sender::kLab) lab_ready = true;
    if (msg.kind == comm::kEventFault && lab_fault.empty()) lab_fault = msg.detail;
  }
  void OnMocap(const slb_lcm::mocap_frame_t& msg) {
    std::string why;
    if (!comm::FromMessage(msg, *markers, &frame)) {
      have_frame = false;
      ++rejected;
      return;
    }
    have_frame = Plausible(msg.utime, "motion capture", comm::PlausibleMarkers(frame, bounds, &why), why);
    if (!have_frame) return;
    if (!recording) return;
    auto id = [this](const std::string& name) {
      auto it = marker_ids.find(name);
      if (it == marker_ids.end()) it = marker_ids.emplace(name, database->MarkerId(name)).first;
      return it->second;
    };
    if (ToSamples(msg, trial_id, TrialTime(msg.utime), id, &mocap_rows)) {
      for (const auto& row : mocap_rows) recorder->Push(row);
      health.Frame(frame);
    }
  }
  void OnPlate(const slb_lcm::force_plate_t& msg) {
    model::PlateReading r;
    if (!comm::FromMessage(msg, &r) || msg.plate < 0 || msg.plate >= model::kMaxPlates) {
      ++rejected;
      return;
    }
    std::string why;
    if (!Plausible(msg.utime, "force plate", comm::PlausiblePlate(r, bounds, &why), why)) return;
    store::ForcePlateSample row;
    if (recording && ToSample(msg, trial_id, TrialTime(msg.utime), &row)) {
      recorder->Push(row);
      plate_fz[static_cast<std::size_t>(msg.plate)] = r.force_n.z();
      double fz = 0;
      for (const double f : plate_fz) fz += f;
      health.Plates(fz);
    }
  }
  void OnTreadmill(const slb_lcm::treadmill_t& msg) {
    if (!Ours(msg.session, msg.nonce)) return;
    std::string why;
    if (!Plausible(msg.utime, "treadmill status", comm::PlausibleBelt(msg.belt_speed, bounds, &why), why)) return;
    last_lab_us = BusClockUs();
    belt_mps = msg.belt_speed;
    if (stop_us != 0 && msg.utime > stop_us && std::abs(msg.belt_speed) < 0.005) belt_stopped = true;
    store::TreadmillSample row;
    if (recording && ToSample(msg, -commanded_mps, trial_id, TrialTime(msg.utime), &row)) recorder->Push(row);
  }
  void OnButton(const slb_lcm::button_t& msg) {
    if (!Ours(msg.session, msg.nonce) || !Plausible(msg.utime, "button", true, "")) return;
    last_lab_us = BusClockUs();
    if (!recording) return;  // the stop rules watch the trial only
    button_seen = true;
    button_pressed = msg.pressed;
    foot_lift = foot_lift || msg.foot_lift;
    store::ButtonSample row;
    if (ToSample(msg, trial_id, TrialTime(msg.utime), &row)) recorder->Push(row);
  }
  void OnArmStatus(const slb_lcm::arm_status_t& msg) {
    drivers::ArmState st;
    if (!comm::FromMessage(msg, num_arms, &st)) {
      ++rejected;
      return;
    }
    std::string why;
    const model::ArmModel& arm = backpack->arms[static_cast<std::size_t>(msg.arm)];
    if (!Plausible(msg.utime, "arm status", comm::PlausibleArm(st, arm, bounds, &why), why)) return;
    arm_q[msg.arm] = st.q;
    store::ArmStatusSample row;
    if (recording && ToSample(msg, trial_id, TrialTime(msg.utime), &row)) recorder->Push(row);
  }
  void OnArmCommand(const slb_lcm::arm_command_t& msg) {
    drivers::ArmCommand c;
    bool hold = false;
    if (!comm::FromMessage(msg, num_arms, &c, &hold)) {
      ++rejected;
      return;
    }
    if (!Ours(msg.session, msg.nonce)) return;
    std::string why;
    const model::ArmModel& arm = backpack->arms[static_cast<std::size_t>(msg.arm)];
    if (!Plausible(msg.utime, "arm command", hold || comm::PlausibleCommand(c, arm, bounds, &why), why)) return;
    store::ArmCommandSample row;
    if (recording && ToSample(msg, trial_id, TrialTime(msg.utime), &row)) recorder->Push(row);
  }
  void OnController(const slb_lcm::controller_status_t& msg) {
    const bool ok = msg.mode >= 0 && msg.mode <= 3 && std::isfinite(msg.com_sup_distance) &&
                    std::abs(msg.com_sup_distance) < 10.0;
    if (!Plausible(msg.utime, "controller status", ok, "mode or CoM-SUP distance out of range")) return;
    last_controller_us = BusClockUs();
    controller_mode = msg.mode;
    controller_com_sup = msg.com_sup_distance;
    store::ControllerSample row;
    if (recording && ToSample(msg, trial_id, TrialTime(msg.utime), &row)) recorder->Push(row);
  }

};

LcmTrialExecutor::LcmTrialExecutor(const LcmTrialOptions& options)
    : LcmTrialExecutor(options, nullptr) {}

LcmTrialExecutor::LcmTrialExecutor(const LcmTrialOptions& options, comm::Bus* bus)
    : options_(options), receiver_(std::make_unique<Receiver>()) {
  if (bus == nullptr) {
    own_bus_ = std::make_unique<comm::Bus>(options_.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : options_.lcm_url);
  }
  bus_ = bus != nullptr ? bus : own_bus_.get();
  const std::string ttl_warning = comm::CheckLcmUrl(bus_->url(), options_.allow_lcm_ttl);
  if (!ttl_warning.empty()) std::fprintf(stderr, "slb session run: %s\n", ttl_warning.c_str());
  stamp_.session = comm::NewNonce();
  const std::filesystem::path dir = options_.data_dir.empty() ? DataDir() : options_.data_dir;
  markers_ = model::LoadMarkerSet(dir / "markersets/muve.toml");
  backpack_ = model::LoadBackpack(dir / "backpack.toml");
  anthropometrics_ = model::LoadAnthropometricTable(dir / "anthropometrics/winter.toml");
  Receiver* r = receiver_.get();
  r->markers = &markers_;
  r->backpack = &backpack_;
  r->num_arms = static_cast<int>(backpack_.arms.size());
  r->frame = model::MarkerFrame(markers_.size());
  subs_ = std::make_unique<comm::Subscriptions>(bus_, "slb session run");
  subs_->Add<slb_lcm::trial_event_t>(comm::kTrialEventChannel, [r](const auto& m) { r->OnEvent(m); });
  subs_->Add<slb_lcm::mocap_frame_t>(comm::kMocapChannel, [r](const auto& m) { r->OnMocap(m); });
  subs_->Add<slb_lcm::force_plate_t>(comm::kForcePlateChannel, [r](const auto& m) { r->OnPlate(m); });
  subs_->Add<slb_lcm::treadmill_t>(comm::kTreadmillStatusChannel, [r](const auto& m) { r->OnTreadmill(m); });
  subs_->Add<slb_lcm::button_t>(comm::kButtonChannel, [r](const auto& m) { r->OnButton(m); });
  subs_->Add<slb_lcm::arm_status_t>(comm::kArmStatusChannel, [r](const auto& m) { r->OnArmStatus(m); });
  subs_->Add<slb_lcm::arm_command_t>(comm::kArmCommandChannel, [r](const auto& m) { r->OnArmCommand(m); });
  subs_->Add<slb_lcm::controller_status_t>(comm::kControllerStatusChannel, [r](const auto& m) { r->OnController(m); });
}

LcmTrialExecutor::~LcmTrialExecutor() = default;

std::string LcmTrialExecutor::Preflight() {
  const std::int64_t asked = BusClockUs();
  while (BusClockUs() - asked < options_.preflight_s * 1e6) {
    if (receiver_->heard_idle_us >= asked) return "";
    bus_->Handle(50);
  }
  return "no lab answered within " + FormatNumber(options_.preflight_s) + " s on " +
         (options_.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : options_.lcm_url) +
         " (no lab_idle on " + comm::kTrialEventChannel + "): start `slb-lab --session` (and, for Comp, "
         "`slb-controller --session`) on that URL, or the real lab's bridges";
}

TrialOutcome LcmTrialExecutor::Run(const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
                                   store::Database* database, store::Recorder* recorder,
                                   const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) {
  TrialOutcome outcome;
  Receiver& r = *receiver_;
  // What queued up since the last trial (its belt's wind-down, heard during the rest) is not this
  // trial's: handled with no trial open, and forgotten.
  r.recording = false;
  r.nonce = 0;
  while (bus_->HandleReady() > 0) {
  }
  const std::uint64_t dropped_before = subs_->dropped();  // the counts are the executor's: this trial's share
  const std::uint64_t refused_before = bus_->datagrams().refused();
  r.StartTrial(plan.index);
  stamp_.nonce = comm::NewNonce();  // the trial's identity on the wire
  r.session = stamp_.session;
  r.nonce = stamp_.nonce;
  r.trial_id = trial_id;
  r.origin_us = plan.clock_origin_us;
  r.recorder = recorder;
  r.database = database;
  const bool comp = model::ControllerOn(plan.condition);
  auto publish_event = [&](const char* kind, const std::string& detail) {
    const slb_lcm::trial_event_t e =
        comm::MakeEvent(BusClockUs(), plan.index, kind, detail, comm::Sender::kRunner, &stamp_);
    bus_->lcm().publish(comm::kTrialEventChannel, &e);
  };
  auto command_belt = [&](double speed_mps) {
    slb_lcm::treadmill_t t{};
    t.utime = BusClockUs();
    t.belt_speed = speed_mps;
    stamp_.Apply(&t);
    bus_->lcm().publish(comm::kTreadmillCommandChannel, &t);
  };
  // LCM for `ms`, with the runner's heartbeat (runner_alive) every kRunnerAlivePeriodUs: while it
  // beats, the lab keeps the belt and the controller the arms.
  std::int64_t last_alive = 0;
  auto pump = [&](int ms) {
    const std::int64_t now = BusClockUs();
    if (now - last_alive >= comm::kRunnerAlivePeriodUs) {
      publish_event(comm::kEventRunnerAlive, "");
      last_alive = now;
    }
    bus_->Handle(ms);
  };
  // The stop: belt off and trial_end (on which the lab stops the belt itself and winds the trial
  // down), trial_end repeated every 20 ms until this trial's treadmill status confirms the belt at
  // rest (|v| < 5 mm/s after the stop), for at most 2 s; a belt never started needs no confirmation.
  std::string stop_note;
  auto stop_trial = [&](model::StopReason reason) {
    r.stop_us = BusClockUs();
    r.belt_stopped = false;
    command_belt(0.0);
    publish_event(comm::kEventTrialEnd, std::string(model::StopReasonName(reason)));
    if (r.t0_us == 0) return;
    std::int64_t last_sent = BusClockUs();
    while (!r.belt_stopped && BusClockUs() - r.stop_us < 2000000) {
      if (BusClockUs() - last_sent >= 20000) {
        publish_event(comm::kEventTrialEnd, std::string(model::StopReasonName(reason)));
        last_sent = BusClockUs();
      }
      pump(5);
    }
    if (!r.belt_stopped) stop_note = "the treadmill did not confirm the belt's stop within 2 s";
  };
  // Ends the trial before its stop rules could: belt off, trial_end with the reason.
  auto end_early = [&](model::StopReason reason, const std::string& why) {
    r.recording = false;
    stop_trial(reason);
    outcome.reason = reason;
    outcome.detail = why + (stop_note.empty() ? "" : "; " + stop_note);
    return outcome;
  };
  auto fault = [&](const std::string& why) { return end_early(model::StopReason::kFault, why); };
  const std::string where = " on " + (options_.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : options_.lcm_url);
  try {
    // 1. Announce the trial; the lab puts the participant on the belt and answers lab_ready.
    comm::TrialStart start;
    start.trial = plan.index;
    start.task = plan.task;
    start.condition = plan.condition;
    start.participant = participant.id;
    start.height_m = participant.height_m;
    start.mass_kg = participant.mass_kg;
    start.seed = options_.seed;
    start.max_duration_s = plan.max_duration_s;
    start.session = stamp_.session;
    start.nonce = stamp_.nonce;
    const slb_lcm::trial_event_t announce = comm::ToMessage(BusClockUs(), start, &stamp_);
    bus_->lcm().publish(comm::kTrialEventChannel, &announce);
    const std::int64_t asked = BusClockUs();
    last_alive = asked;
    while (!r.lab_ready && r.lab_fault.empty()) {
      if (BusClockUs() - asked > options_.lab_timeout_s * 1e6) {
        return fault("no lab answered the trial start within " + std::to_string(options_.lab_timeout_s) + " s" + where +
                     " (is `slb-lab --session` running on that URL?)");
      }
      if (abort != nullptr && abort->load()) {
        return end_early(model::StopReason::kOperatorAbort, "");
      }
      pump(10);
    }
    if (!r.lab_fault.empty()) return fault("the lab refused the trial: " + r.lab_fault);
    // 2. Comp: the controller must be up and active (it needs a few motion-capture frames).
    if (comp) {
      while (r.controller_mode != static_cast<int>(control::ControllerMode::kActive)) {
        if (!r.lab_fault.empty()) return fault(r.lab_fault);
        if (BusClockUs() - asked > (options_.lab_timeout_s + options_.controller_timeout_s) * 1e6) {
          return fault(std::string("the controller did not become active") + where +
                       (r.controller_mode < 0 ? " (no controller status: is `slb-controller --session` running?)"
                                              : " (it holds: stale inputs or rejected solutions)"));
        }
        pump(10);
      }
    }
    // 3. Belt on: the trial clock starts.
    r.t0_us = BusClockUs();
    r.commanded_mps = plan.treadmill_speed_mps;
    r.recording = true;
    command_belt(-plan.treadmill_speed_mps);
    publish_event(comm::kEventTreadmillOn, "");
    const auto silence_us = static_cast<std::int64_t>(options_.silence_s * 1e6);
    r.last_lab_us = r.last_controller_us = r.t0_us;

    // The live line's CoM-SUP: the controller's estimate in Comp, else the model on the last frame.
    const model::SystemModel system =
        model::PaperModel(anthropometrics_, participant.height_m, participant.mass_kg,
                          model::WearsBackpack(plan.condition) ? std::optional<model::BackpackModel>(backpack_) : std::nullopt);
    model::BodyPose body;
    model::SystemData data;
    std::int64_t next_live = 0;
    outcome.reason = model::StopReason::kTimeout;
    std::int64_t t = 0;
    while (true) {
      pump(2);
      const std::int64_t now = BusClockUs();
      t = now - r.t0_us;
      const std::optional<model::StopReason> stop = StopNow(
          plan, StopSignals{t, r.foot_lift, r.button_seen && !r.button_pressed, abort != nullptr && abort->load()});
      if (stop) {
        outcome.reason = *stop;
        break;
      }
      if (!r.lab_fault.empty()) {  // a lab process's "fault" event (e.g. the arms' drivers)
        outcome.duration_s = t * 1e-6;
        return fault(r.lab_fault);
      }
      if (now - r.last_lab_us > silence_us) {
        outcome.duration_s = t * 1e-6;
        return fault("the lab stopped publishing (nothing for " + std::to_string(options_.silence_s) + " s)" + where);
      }
      if (comp && now - r.last_controller_us > silence_us) {
        outcome.duration_s = t * 1e-6;
        return fault("the controller stopped publishing its status (nothing for " + std::to_string(options_.silence_s) +
                     " s)" + where);
      }
      if (live && t >= next_live) {
        next_live += 100000;
        double com_sup = r.controller_com_sup;
        if (!comp) {
          com_sup = std::numeric_limits<double>::quiet_NaN();
          if (r.have_frame) {
            model::EstimateBodyPose(markers_, backpack_.in_trunk, r.frame, &body);
            if (body.hips_valid && body.trunk_valid) {
              model::ComputeSystem(system, body, r.arm_q, &data);
              com_sup = (model::Horizontal(data.com) - body.sup).norm();
            }
          }
        }
        const std::string state =
            comp ? (r.controller_mode == static_cast<int>(control::ControllerMode::kActive) ? "active" : "safe-hold")
                 : (model::WearsBackpack(plan.condition) ? "hold" : "off");
        LiveStatus status{t * 1e-6, r.belt_mps, r.button_pressed, com_sup, state};
        r.health.Fill(t, &status);
        live(status);
      }
    }
    // 4. Belt off (confirmed), trial over.
    r.recording = false;
    stop_trial(outcome.reason);
    outcome.duration_s = t * 1e-6;
    std::vector<std::string> notes;
    const std::uint64_t bad = static_cast<std::uint64_t>(r.rejected) + subs_->dropped() - dropped_before;
    if (bad > 0) notes.push_back(std::to_string(bad) + " malformed message(s) ignored");
    const std::uint64_t refused = bus_->datagrams().refused() - refused_before;
    if (refused > 0) notes.push_back(std::to_string(refused) + " broken LCM datagram(s) refused");
    if (r.implausible > 0) {
      notes.push_back(std::to_string(r.implausible) + " implausible message(s) refused, not recorded (first: " +
                      r.first_implausible + ")");
    }
    if (r.foreign > 0) notes.push_back(std::to_string(r.foreign) + " message(s) of another session or trial refused");
    if (!stop_note.empty()) notes.push_back(stop_note);
    for (const std::string& n : notes) outcome.detail += (outcome.detail.empty() ? "" : "; ") + n;
  } catch (const std::exception& e) {
    r.recording = false;
    return fault(std::string("lcm trial: ") + e.what());
  }
  return outcome;
}

}  // namespace slb::lab
