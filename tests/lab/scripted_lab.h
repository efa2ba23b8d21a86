// A lab that answers the LCM executor as `slb-lab --session` would, by script, on the executor's
// own bus: one memq:// LCM instance (comm/bus.h), whose messages reach every subscriber of it in
// the thread that handles them. The lab reacts inside the executor's Handle calls: to the
// runner's trial_start it answers lab_ready, to every runner_alive (every 20 ms of a trial) it
// publishes this trial's belt status and button, to the belt command it sets the belt, and after
// trial_end its belt status reads 0 (the stop confirmed). No thread and no clock of its own, so
// what a test asserts does not depend on the machine's load. Everything it publishes is stamped
// with the trial's session and nonce and dated on the bus clock, as the real lab's messages are.
#pragma once

#include <optional>
#include <string>

#include "comm/bus.h"
#include "comm/channels.h"
#include "comm/safe_subscribe.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "common/realtime.h"
#include "model/marker_set.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/controller_status_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"

namespace slb::lab::testing {

class ScriptedLab {
 public:
  struct Script {
    bool answers{true};        // lab_ready to a trial_start, belt status and button to every runner_alive
    bool confirms_stop{true};  // after trial_end the belt status reads 0 (else the belt runs on)
    int release_at_beat{-1};   // the button reads released from this runner_alive after treadmill_on (-1: never)
    std::string fault;         // said as a "fault" event at the first runner_alive after treadmill_on ("" = none)
    bool controller{false};    // a controller status (mode 2, active) with every runner_alive
    int silent_from_beat{-1};  // says nothing more from this runner_alive after treadmill_on (-1: never)
    bool foreign{false};       // each status also once under another session's nonces (refused)
  };

  explicit ScriptedLab(comm::Bus* bus) : bus_(bus), subs_(bus, "scripted lab") {
    subs_.Add<slb_lcm::trial_event_t>(comm::kTrialEventChannel, [this](const auto& m) { OnEvent(m); });
    subs_.Add<slb_lcm::treadmill_t>(comm::kTreadmillCommandChannel, [this](const auto& m) {
      if (m.session == stamp_.session && m.nonce == stamp_.nonce) {
        ++belt_commands;
        belt_mps = m.belt_speed;
        if (m.belt_speed != 0) running_mps_ = m.belt_speed;
      }
    });
  }

  Script script;
  /// Motion capture: `frame` of `markers` (which must outlive the lab) published with every
  /// status, dated when it is sent.
  void Mocap(const model::MarkerSet* markers, const model::MarkerFrame& frame) {
    markers_ = markers;
    frame_ = frame;
  }
  /// The frame now, whatever the trial (as the lab's wind-down after a trial still sends frames).
  void PublishFrame() {
    if (!frame_) return;
    frame_->utime_us = BusClockUs();
    const slb_lcm::mocap_frame_t m = comm::ToMessage(*frame_, *markers_);
    bus_->lcm().publish(comm::kMocapChannel, &m);
  }
  int trial_starts{0}, trial_ends{0};
  int belt_commands{0}, beats{0};  // of the trial running (reset by its trial_start)
  double belt_mps{0};  // the belt as commanded (negative = backward)

 private:
  void OnEvent(const slb_lcm::trial_event_t& m) {
    if (static_cast<comm::Sender>(m.sender) != comm::Sender::kRunner) return;  // its own echo
    const std::string kind = m.kind;
    if (kind == comm::kEventTrialStart) {
      std::string error;
      if (!comm::FromMessage(m, &error)) return;
      ++trial_starts;
      stamp_.session = m.session;
      stamp_.nonce = m.nonce;
      belt_on_ = stopping_ = fault_said_ = silent_ = false;
      running_mps_ = 0;
      beats = belt_commands = 0;
      belt_mps = 0;
      if (script.answers) Event(comm::kEventLabReady, "");
    } else if (kind == comm::kEventTreadmillOn) {
      belt_on_ = true;
    } else if (kind == comm::kEventTrialEnd) {
      ++trial_ends;
      stopping_ = true;
      if (script.answers && !silent_) Status();
    } else if (kind == comm::kEventRunnerAlive && script.answers) {
      if (belt_on_) ++beats;
      silent_ = silent_ || (script.silent_from_beat >= 0 && beats >= script.silent_from_beat);
      if (silent_) return;
      if (belt_on_ && !script.fault.empty() && !fault_said_) {
        Event(comm::kEventFault, script.fault);
        fault_said_ = true;
      }
      Status();
    }
  }

  void Event(const char* kind, const std::string& detail) {
    const slb_lcm::trial_event_t e = comm::MakeEvent(BusClockUs(), 0, kind, detail, comm::Sender::kLab, &stamp_);
    bus_->lcm().publish(comm::kTrialEventChannel, &e);
  }

  void Status() {
    slb_lcm::treadmill_t t{};
    t.utime = BusClockUs();
    t.belt_speed = !stopping_ ? belt_mps : script.confirms_stop ? 0.0 : running_mps_;
    stamp_.Apply(&t);
    bus_->lcm().publish(comm::kTreadmillStatusChannel, &t);
    if (script.foreign) {
      slb_lcm::treadmill_t other = t;
      other.session = stamp_.session + 1;
      bus_->lcm().publish(comm::kTreadmillStatusChannel, &other);
    }
    slb_lcm::button_t b{};
    b.utime = t.utime;
    b.pressed = !(script.release_at_beat >= 0 && beats >= script.release_at_beat);
    stamp_.Apply(&b);
    bus_->lcm().publish(comm::kButtonChannel, &b);
    PublishFrame();
    if (script.controller) {
      slb_lcm::controller_status_t c{};
      c.utime = t.utime;
      c.mode = 2;
      bus_->lcm().publish(comm::kControllerStatusChannel, &c);
    }
  }

  comm::Bus* bus_;
  comm::Subscriptions subs_;
  comm::Stamp stamp_;
  const model::MarkerSet* markers_{nullptr};
  std::optional<model::MarkerFrame> frame_;
  bool belt_on_{false}, stopping_{false}, fault_said_{false}, silent_{false};
  double running_mps_{0};  // the last belt command that ran it
};

}  // namespace slb::lab::testing
