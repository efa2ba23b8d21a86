#include "gen3/kortex_gen3_driver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "common/clock.h"

#include "gen3/kortex/angles.h"
#include "gen3/kortex/header.h"

namespace slb::gen3 {

namespace pb = kortex::pb;

namespace {

std::string Deg(double rad) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f deg", rad * kortex::kRadToDeg);
  return b;
}

// |a - b| of two wire angles in degrees, the short way round.
double WireStepDeg(float a, float b) {
  double d = std::fmod(std::abs(static_cast<double>(a) - static_cast<double>(b)), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

}  // namespace

KortexGen3Driver::KortexGen3Driver(const kortex::ArmConnection& connection,
                                   const kortex::Credentials& credentials, const model::ArmModel& model,
                                   const drivers::LimiterConfig& limits, const KortexDriverConfig& config)
    : drivers::ArmDriver(model, limits),
      connection_(connection),
      credentials_(credentials),
      model_(model),
      config_(config),
      budget_ms_(config.feedback_budget_ms.value_or(kFeedbackBudgetPerStaleTimeout * limits.stale_after_s * 1e3)) {}

KortexGen3Driver::~KortexGen3Driver() = default;  // the client restores single-level and closes

void KortexGen3Driver::Fail(const std::string& what) { error_ = name() + ": " + what; }

drivers::ReturnType KortexGen3Driver::DoConfigure() {
  error_.clear();
  try {
    client_ = std::make_unique<kortex::ArmClient>(connection_, credentials_);
    state_at_configure_ = client_->GetArmState();
  } catch (const kortex::TransportError& e) {
    client_.reset();
    Fail(std::string("configure: ") + e.what());
    return drivers::ReturnType::kError;
  }
  if (state_at_configure_ != pb::ARMSTATE_SERVOING_READY &&
      state_at_configure_ != pb::ARMSTATE_SERVOING_LOW_LEVEL) {
    Fail("configure: the arm is " + pb::ArmState_Name(state_at_configure_) +
         ", not SERVOING_READY (clear a fault or finish the start-up in Kinova's web app first)");
    try {
      client_->Close(/*restore_single_level=*/false);
    } catch (const kortex::TransportError&) {
    }
    client_.reset();
    return drivers::ReturnType::kError;
  }
  return drivers::ReturnType::kOk;
}

std::string KortexGen3Driver::EnterLowLevel() {
  client_->SetServoingMode(pb::LOW_LEVEL_SERVOING);
  const std::int64_t t0 = MonotonicUs();
  const auto poll = std::chrono::microseconds(static_cast<std::int64_t>(config_.servoing_poll_ms * 1e3));
  for (;;) {
    // Base.GetArmState, and the feedback's active_state that ros2_kortex streams on
    // (hardware_interface.cpp lines 879-881): either saying SERVOING_LOW_LEVEL will do.
    const pb::ArmState state = client_->GetArmState();
    const pb::ArmState cyclic =
        state == pb::ARMSTATE_SERVOING_LOW_LEVEL ? state : client_->RefreshFeedback().state;
    stats_.servoing_polls += 1;
    const double waited_ms = (MonotonicUs() - t0) * 1e-3;
    if (state == pb::ARMSTATE_SERVOING_LOW_LEVEL || cyclic == pb::ARMSTATE_SERVOING_LOW_LEVEL) {
      stats_.low_level_after_ms = waited_ms;
      break;
    }
    if (state == pb::ARMSTATE_IN_FAULT || cyclic == pb::ARMSTATE_IN_FAULT) {
      return "the arm went ARMSTATE_IN_FAULT while entering low-level servoing (clear the fault in Kinova's web app)";
    }
    if (waited_ms > config_.servoing_wait_ms) {
      char b[64];
      std::snprintf(b, sizeof b, "%.0f ms", config_.servoing_wait_ms);
      return std::string("the arm did not enter low-level servoing within ") + b +
             " of SetServoingMode(LOW_LEVEL_SERVOING): Base.GetArmState still answers " + pb::ArmState_Name(state) +
             " and its feedback " + pb::ArmState_Name(cyclic) + " after " + std::to_string(stats_.servoing_polls) +
             " polls ([driver] servoing_wait_ms in the lab config)";
    }
    std::this_thread::sleep_for(poll);
  }
  // Before streaming: every actuator in position control. A program that ran torque, velocity or
  // current control and did not set the mode back (or crashed) leaves it so, and a position stream
  // to such an actuator is not what it follows.
  for (int j = 0; j < model::kArmJoints; ++j) {
    const pb::ControlMode mode = client_->GetControlMode(j + 1);
    if (mode != pb::POSITION) {
      const std::string name = pb::ControlMode_IsValid(mode) ? pb::ControlMode_Name(mode) : std::to_string(mode);
      return "actuator J" + std::to_string(j + 1) + " (device " + std::to_string(j + 1) + ") is in " + name +
             " control mode, not POSITION: a program that used another control mode left it so; set it back to "
             "POSITION (ActuatorConfig.SetControlMode, or Kinova's web app) before low-level servoing";
    }
  }
  return "";
}

drivers::ReturnType KortexGen3Driver::DoActivate() {
  error_.clear();
  servoing_restored_ = false;
  stats_ = KortexCycleStats{};
  try {
    if (!client_)
      client_ = std::make_unique<kortex::ArmClient>(connection_, credentials_);  // after a deactivate
    std::string why = EnterLowLevel();
    kortex::ArmSample s;
    if (why.empty()) s = client_->RefreshFeedback();
    // First angles: a joint with limits has one angle in (-pi, pi]; a continuous joint starts at
    // the turn nearest its home posture.
    for (int j = 0; j < model::kArmJoints && why.empty(); ++j) {
      const bool limited = !model_.limits[j].continuous();
      state_.q[j] = kortex::UnwrapNear(s.actuator[j].position_deg, limited ? 0.0 : model_.home_rad[j]);
      state_.qd[j] = s.actuator[j].velocity_deg_s * kortex::kDegToRad;
      state_.tau[j] = s.actuator[j].torque_nm;
      sent_deg_[j] = s.actuator[j].position_deg;
      velocity_deg_s_[j] = 0.0f;
    }
    for (int j = 0; j < model::kArmJoints && why.empty(); ++j) {
      if (s.actuator[j].fault_bank_a != 0 || s.actuator[j].fault_bank_b != 0) {
        why = "actuator J" + std::to_string(j + 1) + " reports " +
              kortex::FaultBankAName(s.actuator[j].fault_bank_a);
      }
    }
    if (why.empty() && s.state == pb::ARMSTATE_IN_FAULT) why = "the arm is ARMSTATE_IN_FAULT";
    for (int k = 0; k < 3 && why.empty(); ++k) {
      const int j = model::kActiveJoints + k;
      if (config_.hold_wrist_at_measured) {
        held_rad_[k] = state_.q[j];
        continue;
      }
      held_rad_[k] = model_.held_rad[k];
      if (model_.limits[j].continuous())
        state_.q[j] = kortex::UnwrapNear(s.actuator[j].position_deg, held_rad_[k]);
      if (std::abs(state_.q[j] - held_rad_[k]) * kortex::kRadToDeg > config_.held_tolerance_deg) {
        why = "J" + std::to_string(j + 1) + " is at " + Deg(state_.q[j]) + ", held at " + Deg(held_rad_[k]) +
              " (tolerance " + Deg(config_.held_tolerance_deg * kortex::kDegToRad) +
              "): move the wrist there in single-level servoing first";
      }
    }
    if (!why.empty()) {
      client_->SetServoingMode(pb::SINGLE_LEVEL_SERVOING);
      Fail("activate: " + why);
      return drivers::ReturnType::kError;
    }
  } catch (const kortex::TransportError& e) {
    Fail(std::string("activate: ") + e.what());
    try {
      if (client_) client_->SetServoingMode(pb::SINGLE_LEVEL_SERVOING);
    } catch (const kortex::TransportError&) {
    }
    return drivers::ReturnType::kError;
  }
  outstanding_ = false;
  served_ = false;
  missed_ = 0;
  return drivers::ReturnType::kOk;
}

drivers::ReturnType KortexGen3Driver::DoDeactivate() {
  error_.clear();
  if (!client_) return drivers::ReturnType::kOk;
  drivers::ReturnType r = drivers::ReturnType::kOk;
  try {
    client_->Close(/*restore_single_level=*/true);
    servoing_restored_ = true;
  } catch (const kortex::TransportError& e) {
    Fail(std::string("deactivate: ") + e.what());
    r = drivers::ReturnType::kError;
  }
  client_.reset();
  outstanding_ = false;
  return r;
}

void KortexGen3Driver::Take(const kortex::ArmSample& s) {
  if (s.actuators < model::kArmJoints) {
    LatchFault(name() + ": the feedback has " + std::to_string(s.actuators) + " actuators, not 7");
    return;
  }
  for (int j = 0; j < model::kArmJoints; ++j) {
    const kortex::ActuatorSample& a = s.actuator[j];
    // A joint with limits inside (-pi, pi] has one angle per reading; a continuous joint is
    // followed from its previous angle.
    const bool limited = !model_.limits[j].continuous();
    state_.q[j] = kortex::UnwrapNear(a.position_deg, limited ? 0.0 : state_.q[j]);
    state_.qd[j] = a.velocity_deg_s * kortex::kDegToRad;
    state_.tau[j] = a.torque_nm;
    if ((a.fault_bank_a != 0 || a.fault_bank_b != 0) && !faulted()) {
      char bank[64];
      std::snprintf(bank, sizeof bank, " (bank A 0x%X, bank B 0x%X)", a.fault_bank_a, a.fault_bank_b);
      LatchFault(name() + ": actuator J" + std::to_string(j + 1) + " fault " +
                 kortex::FaultBankAName(a.fault_bank_a) + bank);
    }
  }
  if ((s.base_fault_bank_a != 0 || s.base_fault_bank_b != 0) && !faulted()) {
    char bank[64];
    std::snprintf(bank, sizeof bank, "0x%X / 0x%X", s.base_fault_bank_a, s.base_fault_bank_b);
    LatchFault(name() + ": the base reports faults (bank A / B " + bank + ")");
  }
  if (s.state == pb::ARMSTATE_IN_FAULT && !faulted()) LatchFault(name() + ": the arm reports ARMSTATE_IN_FAULT");
  if (s.state != pb::ARMSTATE_IN_FAULT && s.state != pb::ARMSTATE_SERVOING_LOW_LEVEL && !faulted()) {
    LatchFault(name() + ": the arm left low-level servoing (its feedback reports " + pb::ArmState_Name(s.state) + ")");
  }
}

void KortexGen3Driver::Answered(std::int64_t now_us) {
  if (missed_ > 0) stats_.longest_gap_ms = std::max(stats_.longest_gap_ms, (now_us - last_answer_us_) * 1e-3);
  missed_ = 0;
  last_answer_us_ = now_us;
  BridgeGap(false);
}

void KortexGen3Driver::Missed(std::int64_t now_us) {
  stats_.lost += 1;
  if (missed_ == 0) stats_.gaps += 1;
  missed_ += 1;
  stats_.longest_gap_cycles = std::max(stats_.longest_gap_cycles, missed_);
  const double gap_ms = (now_us - last_answer_us_) * 1e-3;
  stats_.longest_gap_ms = std::max(stats_.longest_gap_ms, gap_ms);
  BridgeGap(true);
  stats_.bridged += 1;
  if (gap_ms > budget_ms_ && !faulted()) {
    char b[160];
    std::snprintf(b, sizeof b, ": no feedback for %.0f ms (%d cycles; budget %.0f ms, [driver] feedback_budget_ms)",
                  gap_ms, missed_, budget_ms_);
    LatchFault(name() + b + ": BaseCyclic.Refresh to " +
               kortex::AddressString(connection_.address, connection_.udp_port) + " unanswered");
  }
}

drivers::ReturnType KortexGen3Driver::DoRead(std::int64_t now_us, drivers::ArmState* out) {
  if (!client_) return drivers::ReturnType::kError;
  if (!outstanding_) {  // the activation's feedback, just read
    state_.utime_us = now_us;
    stream_start_us_ = now_us;
    last_answer_us_ = now_us;
    *out = state_;
    return drivers::ReturnType::kOk;
  }
  drivers::ReturnType r = drivers::ReturnType::kOk;
  std::string error;
  switch (client_->PollFeedback(config_.feedback_wait_us, &sample_, &error)) {
    case kortex::ArmClient::Poll::kLate:
      stats_.late += 1;
      [[fallthrough]];
    case kortex::ArmClient::Poll::kFresh:
      stats_.feedback_received += 1;
      if (sample_.rtt_us >= 0) stats_.rtt_us.Add(sample_.rtt_us);
      Answered(now_us);
      served_ = true;
      Take(sample_);
      state_.utime_us = now_us;
      break;
    case kortex::ArmClient::Poll::kNotLowLevel:
      if (!served_ && (now_us - stream_start_us_) * 1e-3 <= config_.servoing_wait_ms) {
        // Not yet: the arm answers, so the link is alive; the start command is held meanwhile.
        stats_.not_yet += 1;
        last_answer_us_ = now_us;
        BridgeGap(true);
        stats_.bridged += 1;
      } else if (!faulted()) {
        stats_.lost += 1;
        LatchFault(name() + (served_ ? ": the arm left low-level servoing: " : ": the arm still refuses Refresh: ") +
                   error);
      }
      r = drivers::ReturnType::kError;
      break;
    case kortex::ArmClient::Poll::kNone:
      Missed(now_us);
      r = drivers::ReturnType::kError;
      break;
    case kortex::ArmClient::Poll::kError:
    case kortex::ArmClient::Poll::kBroken:
      stats_.lost += 1;
      if (!faulted()) LatchFault(error);
      r = drivers::ReturnType::kError;
      break;
  }
  *out = state_;
  return r;
}

drivers::ReturnType KortexGen3Driver::DoWrite(std::int64_t, const drivers::ArmCommand& safe) {
  if (!client_) return drivers::ReturnType::kError;
  const double lead_rad = config_.max_lead_deg * kortex::kDegToRad;
  bool clamped = false;
  for (int j = 0; j < model::kArmJoints; ++j) {
    const bool held = j >= model::kActiveJoints;
    double q = held ? held_rad_[j - model::kActiveJoints] : safe.q[j];
    const double v = held ? 0.0 : safe.qd[j];
    // Never further than the lead from where the joint is: a real actuator faults on a command
    // far from its measured position.
    const double lo = state_.q[j] - lead_rad, hi = state_.q[j] + lead_rad;
    if (q < lo || q > hi) {
      q = std::clamp(q, lo, hi);
      clamped = true;
    }
    const float deg = kortex::WireDegrees(q);
    // From the first frame on: sent_deg_ starts at the positions activation measured.
    stats_.max_command_step_deg = std::max(stats_.max_command_step_deg, WireStepDeg(deg, sent_deg_[j]));
    sent_deg_[j] = deg;
    velocity_deg_s_[j] = config_.send_velocity ? static_cast<float>(v * kortex::kRadToDeg) : 0.0f;
  }
  if (clamped) stats_.lead_clamped += 1;
  std::string error;
  if (!client_->SendRefresh(sent_deg_, velocity_deg_s_, &error)) {
    if (!faulted()) LatchFault(error);
    return drivers::ReturnType::kError;
  }
  outstanding_ = true;
  stats_.frames_sent += 1;
  if (!client_->Service(&error)) {
    if (!faulted()) LatchFault(error);
    return drivers::ReturnType::kError;
  }
  return drivers::ReturnType::kOk;
}

}  // namespace slb::gen3
