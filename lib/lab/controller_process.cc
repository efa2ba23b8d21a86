#include "lab/controller_process.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <optional>
#include <vector>

#include "comm/bus.h"
#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/clock_exchange.h"
#include "comm/plausible.h"
#include "comm/publisher.h"
#include "comm/safe_subscribe.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/realtime.h"
#include "gen3/kortex_lab.h"
#include "lab/controller_step.h"
#include "model/anthropometrics.h"
#include "model/model_files.h"
#include "model/study.h"
#include "model/system_model.h"
#include "slb_lcm/controller_status_t.hpp"
#include "slb_lcm/trial_event_t.hpp"

namespace slb::lab {

namespace {

// What the process says on stderr, always as "slb-controller: ...".
void Say(const char* format, ...) __attribute__((format(printf, 1, 2)));
void Say(const char* format, ...) {
  std::fputs("slb-controller: ", stderr);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputc('\n', stderr);
}

// Feedback outside its device's limits + margin (comm/plausible.h) or dated more than 1 s from
// this machine's clock is not used: it is counted, and the first reason since the trial began is
// kept; the loop then holds the arms and faults the trial with it.
struct Implausible {
  long count{0};
  std::string first;  // "" = none since the trial began
  void Note(const std::string& what) {
    ++count;
    if (first.empty()) first = what;
  }
};

// Motion capture as heard on the bus: the latest plausible frame.
struct MocapInbox {
  const model::MarkerSet* markers{nullptr};
  Implausible* implausible{nullptr};
  comm::PlausibleBounds bounds;
  model::MarkerFrame frame, incoming;
  bool new_frame{false};
  long frames{0}, rejected{0};
  std::string why;
  void OnMocap(const slb_lcm::mocap_frame_t& msg) {
    if (!comm::FromMessage(msg, *markers, &incoming)) {
      ++rejected;
      return;
    }
    if (!comm::PlausibleTime(msg.utime, BusClockUs())) {
      implausible->Note("motion capture: time stamp " + std::to_string(msg.utime) +
                        " us more than 1 s from this machine's clock");
      return;
    }
    if (!comm::PlausibleMarkers(incoming, bounds, &why)) {
      implausible->Note("motion capture: " + why);
      return;
    }
    std::swap(frame, incoming);
    new_frame = true;
    ++frames;
  }
};

// Where the process is in the runner's session (or the one trial).
struct Phase {
  int trial{-1};
  std::optional<model::Condition> condition;  // of the trial running; nothing between trials
  bool drive{false};                          // the controller drives the arms (Comp)
  bool worn() const { return condition && model::WearsBackpack(*condition); }
};

// The controller's commands of one step, per arm: `hold` where the command failed the last check
// before the arms (outside the joint limits + margin), which then brake to a hold instead.
struct ArmCommands {
  std::array<drivers::ArmCommand, model::kMaxArms> command{};
  std::array<bool, model::kMaxArms> hold{};
};

// SLB_ARM_COMMAND, stamped with the running trial's session and nonce: what the lab's arms take,
// and the record of what the controller commanded whatever drives the arms.
class CommandPublisher {
 public:
  CommandPublisher(comm::Bus* bus, comm::Stamp* stamp)
      : pub_(bus, comm::kArmCommandChannel, slb_lcm::arm_command_t{}), stamp_(stamp) {}
  /// The controller's command of arm a (a hold when `hold`), counted as sent.
  void Command(int a, std::int64_t now_us, const drivers::ArmCommand& command, bool hold) {
    slb_lcm::arm_command_t m = comm::ToMessage(a, hold ? drivers::ArmCommand{} : command, hold);
    m.utime = now_us;
    stamp_->Apply(&m);
    pub_.Publish(m);
    ++sent_;
  }
  /// An explicit braking hold of arm a (not the controller's command: not counted).
  void Hold(int a, std::int64_t now_us) {
    drivers::ArmCommand c;
    c.utime_us = now_us;
    slb_lcm::arm_command_t m = comm::ToMessage(a, c, true);
    stamp_->Apply(&m);
    pub_.Publish(m);
  }
  long sent() const { return sent_; }

 private:
  comm::FixedPublisher<slb_lcm::arm_command_t> pub_;
  comm::Stamp* stamp_;
  long sent_{0};
};

// ---- The arms behind one interface (ros2_control's hardware interface: the loop reads, updates and
// writes without knowing the backend) ----------------------------------------------------------------

class ArmsIo {
 public:
  virtual ~ArmsIo() = default;
  /// Before the loop: configure and activate the arms (throws slb::Error naming the arm and call).
  virtual void Start() {}
  /// A trial the controller drives begins: feedback heard before it is not used.
  virtual void Rearm() {}
  /// read: the arms' feedback as of `now_us` (an implausible one noted). True when every arm has
  /// feedback to step the controller on.
  virtual bool Read(std::int64_t now_us, const Phase& phase) = 0;
  virtual const drivers::ArmState& state(int a) const = 0;
  /// write: the controller's commands.
  virtual void Write(std::int64_t now_us, const ArmCommands& commands) = 0;
  /// write when the controller does not drive the arms; `fault_hold`: within the hold after a fault.
  virtual void Idle(std::int64_t now_us, const Phase& phase, bool fault_hold) = 0;
  /// The first fault the arms latched, naming the arm ("" when none; never cleared).
  virtual const std::string& fault() const = 0;
  /// After the loop: the arms braked to rest and deactivated.
  virtual void Stop() {}
  /// The arms' part of the summary (arm status messages, the Kortex figures).
  virtual void Fill(ControllerProcessSummary* summary) const = 0;
};

// The lab's arms over LCM: their status heard on SLB_ARM_STATUS, commands published on
// SLB_ARM_COMMAND. Between trials nothing is sent: the lab's drivers brake on stale commands; after
// a fault the hold is explicit (hold commands for its 0.5 s).
class LcmArms final : public ArmsIo {
 public:
  LcmArms(comm::Subscriptions* subs, const model::BackpackModel& backpack, int num_arms, Implausible* implausible,
          CommandPublisher* commands)
      : backpack_(backpack), num_arms_(num_arms), implausible_(implausible), commands_(commands) {
    subs->Add<slb_lcm::arm_status_t>(comm::kArmStatusChannel, [this](const auto& m) { OnStatus(m); });
  }
  void Rearm() override { have_.fill(false); }
  bool Read(std::int64_t, const Phase&) override {
    return std::all_of(have_.begin(), have_.begin() + num_arms_, [](bool b) { return b; });
  }
  const drivers::ArmState& state(int a) const override { return arms_[static_cast<std::size_t>(a)]; }
  void Write(std::int64_t now_us, const ArmCommands& c) override {
    for (int a = 0; a < num_arms_; ++a) {
      commands_->Command(a, now_us, c.command[static_cast<std::size_t>(a)], c.hold[static_cast<std::size_t>(a)]);
    }
  }
  void Idle(std::int64_t now_us, const Phase&, bool fault_hold) override {
    if (!fault_hold) return;
    for (int a = 0; a < num_arms_; ++a) commands_->Hold(a, now_us);
  }
  const std::string& fault() const override { return no_fault_; }
  void Fill(ControllerProcessSummary* s) const override {
    s->arm_status_messages = received_;
    s->rejected_messages += rejected_;
  }

 private:
  void OnStatus(const slb_lcm::arm_status_t& msg) {
    if (!comm::FromMessage(msg, num_arms_, &in_)) {
      ++rejected_;
      return;
    }
    const auto a = static_cast<std::size_t>(msg.arm);
    if (!comm::PlausibleTime(msg.utime, BusClockUs())) {
      implausible_->Note("arm status: time stamp " + std::to_string(msg.utime) +
                         " us more than 1 s from this machine's clock");
      return;
    }
    if (!comm::PlausibleArm(in_, backpack_.arms[a], bounds_, &why_)) {
      implausible_->Note("arm status of arm " + std::to_string(a) + ": " + why_);
      return;
    }
    arms_[a] = in_;
    have_[a] = true;
    ++received_;
  }

  const model::BackpackModel& backpack_;
  int num_arms_;
  Implausible* implausible_;
  CommandPublisher* commands_;
  comm::PlausibleBounds bounds_;
  std::array<drivers::ArmState, model::kMaxArms> arms_{};
  std::array<bool, model::kMaxArms> have_{};
  drivers::ArmState in_;
  long received_{0}, rejected_{0};
  std::string why_;
  const std::string no_fault_;
};

// The Gen3 arms driven here over Kortex (--arm-backend kortex): one Read and one Write per arm per
// cycle through gen3::KortexArms. Publishes what the lab publishes for simulated arms,
// SLB_ARM_STATUS (the drivers' fresh feedback, while a trial wears the backpack), and the
// controller's commands on SLB_ARM_COMMAND as their record. Outside Comp the drivers hold: NoComp
// at the home posture, otherwise the limiter's braking hold.
class KortexArmsIo final : public ArmsIo {
 public:
  KortexArmsIo(comm::Bus* bus, const std::filesystem::path& lab_config, const model::BackpackModel& backpack,
               Implausible* implausible, CommandPublisher* commands, std::size_t capacity)
      : lab_(gen3::LoadKortexLab(lab_config)),
        arms_(lab_, backpack, drivers::LimiterConfig{}),
        backpack_(backpack),
        implausible_(implausible),
        commands_(commands),
        status_pub_(bus, comm::kArmStatusChannel, slb_lcm::arm_status_t{}) {
    if (!lab_.warning.empty()) Say("warning: %s", lab_.warning.c_str());
    cycle_us_.reserve(capacity);
  }
  void Start() override {
    arms_.Start();
    started_us_ = BusClockUs();
  }
  bool Read(std::int64_t now_us, const Phase& phase) override {
    read_us_ = now_us;
    arms_.Read(now_us);
    for (int a = 0; a < arms_.num_arms() && phase.worn(); ++a) {
      if (!arms_.fresh(a)) continue;
      const std::int8_t state = arms_.driver(a).faulted() ? 3 : 2;
      status_pub_.Publish(comm::ToMessage(a, frame_id_, arms_.state(a), state));
      ++status_msgs_;
    }
    ++frame_id_;
    // The drivers' own feedback gets the check the lab's arm status gets on arrival.
    for (int a = 0; a < arms_.num_arms() && phase.drive; ++a) {
      if (!comm::PlausibleArm(arms_.state(a), backpack_.arms[static_cast<std::size_t>(a)], bounds_, &why_)) {
        implausible_->Note("Kortex feedback of arm " + std::to_string(a) + ": " + why_);
      }
    }
    return true;
  }
  const drivers::ArmState& state(int a) const override { return arms_.state(a); }
  void Write(std::int64_t now_us, const ArmCommands& c) override {
    for (int a = 0; a < arms_.num_arms(); ++a) {
      const auto i = static_cast<std::size_t>(a);
      if (c.hold[i]) {
        arms_.Hold(a, now_us);
      } else {
        arms_.Write(a, now_us, c.command[i]);
      }
      commands_->Command(a, now_us, c.command[i], c.hold[i]);
    }
    if (cycle_us_.size() < cycle_us_.capacity()) cycle_us_.push_back(static_cast<float>(BusClockUs() - read_us_));
  }
  void Idle(std::int64_t now_us, const Phase& phase, bool) override {
    const bool home = phase.worn() && !phase.drive;
    for (int a = 0; a < arms_.num_arms(); ++a) {
      if (!home) {
        arms_.Hold(a, now_us);
        continue;
      }
      drivers::ArmCommand c;
      c.utime_us = now_us;
      const model::ArmModel& m = backpack_.arms[static_cast<std::size_t>(a)];
      for (int j = 0; j < model::kArmJoints; ++j) c.q[j] = m.home_rad[j];
      arms_.Write(a, now_us, c);
    }
  }
  const std::string& fault() const override { return arms_.fault(); }
  void Stop() override {
    stopped_us_ = BusClockUs();  // the end of the 1 kHz loop (the braking stop is not counted)
    for (int a = 0; a < arms_.num_arms(); ++a) answers_.push_back(arms_.driver(a).stats().feedback_received);
    const std::string errors = arms_.Stop([] { return BusClockUs(); });
    stop_s_ = (BusClockUs() - stopped_us_) * 1e-6;
    if (!errors.empty()) Say("%s", errors.c_str());
  }
  // refresh_per_s counts the Refreshes answered from Start to the end of the 1 kHz loop.
  void Fill(ControllerProcessSummary* s) const override {
    KortexControllerSummary out;
    out.active_s = std::max(1e-6, (stopped_us_ - started_us_) * 1e-6);
    out.stop_s = stop_s_;
    for (int a = 0; a < arms_.num_arms(); ++a) {
      const gen3::KortexGen3Driver& d = arms_.driver(a);
      const gen3::KortexCycleStats& n = d.stats();
      const std::uint64_t answers = a < static_cast<int>(answers_.size()) ? answers_[static_cast<std::size_t>(a)] : 0;
      out.arms.push_back({d.name(), static_cast<double>(answers) / out.active_s, n.frames_sent, n.feedback_received,
                          n.lost, n.late, n.longest_gap_cycles, n.gaps, n.longest_gap_ms, n.bridged,
                          n.lead_clamped, n.rtt_us.Percentile(0.5),
                          n.rtt_us.Percentile(0.99), n.rtt_us.max(), d.fault(), d.servoing_restored()});
    }
    out.fault = arms_.fault();
    out.arm_status_messages = status_msgs_;
    out.cycle_us = TimingSummary::Of(cycle_us_);
    s->kortex = std::move(out);
    s->arm_status_messages = status_msgs_;
  }

 private:
  gen3::KortexLab lab_;
  gen3::KortexArms arms_;
  const model::BackpackModel& backpack_;
  Implausible* implausible_;
  CommandPublisher* commands_;
  comm::FixedPublisher<slb_lcm::arm_status_t> status_pub_;
  comm::PlausibleBounds bounds_;
  std::string why_;
  std::int32_t frame_id_{0};
  long status_msgs_{0};
  std::int64_t read_us_{0}, started_us_{0}, stopped_us_{0};
  double stop_s_{0};
  std::vector<std::uint64_t> answers_;  // Refresh answers of the 1 kHz loop, per arm
  std::vector<float> cycle_us_;         // Read + step + Write of the driven cycles, wall
};

// ---- The process ------------------------------------------------------------------------------

// The URL, refused when its ttl lets the lab's packets leave the machine (comm::CheckLcmUrl).
std::string CheckedUrl(const ControllerProcessOptions& o) {
  const std::string url = o.bus.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : o.bus.lcm_url;
  const std::string ttl_warning = comm::CheckLcmUrl(url, o.bus.allow_lcm_ttl);
  if (!ttl_warning.empty()) Say("%s", ttl_warning.c_str());
  return url;
}

// The controller process's steps: set up (models, bus, arms), enter real time, the 1 kHz loop
// (read -> update -> write), stop the arms, summarise.
class ControllerProcess {
 public:
  explicit ControllerProcess(const ControllerProcessOptions& o);
  ControllerProcessSummary Run();

 private:
  void EnterRealtime();
  void Loop();
  // One cycle of the loop.
  void ReadSession();
  // In a session, live only on the runner's timeline (comm/clock_exchange.h); one-trial mode has no
  // runner, and its own clock is the only one.
  bool ClockLive() const { return !o_.session || comm::ClockUsable(clock_); }
  void SayIdle();
  void CheckHolds(std::int64_t now_us);
  void ReportArmFault(std::int64_t now_us);
  void Update(std::int64_t now_us);
  void Write(std::int64_t now_us, bool stepped);
  void StartTrial(const comm::TrialStart& start);
  void FaultTrial(const std::string& what, std::int64_t now_us);
  ControllerProcessSummary Summary(double seconds) const;

  ControllerProcessOptions o_;
  std::filesystem::path dir_;
  model::ModelFiles files_;
  const model::AnthropometricTable& table_{files_.anthropometrics};
  const model::MarkerSet& markers_{files_.markers};
  const model::BackpackModel& backpack_{files_.backpack};
  model::SystemModel sys_;
  control::ControllerConfig cfg_;
  ControllerStep controller_;
  std::size_t capacity_;  // step timings kept (at most 10 min of steps when running until a signal)
  comm::Bus bus_;
  comm::Stamp stamp_;  // the running trial's session and nonce, on every command and event
  Implausible implausible_;
  MocapInbox mocap_;
  comm::TrialEventInbox events_{"slb-controller"};
  comm::ClockClient clock_;  // this clock to the runner's, asked continuously (comm/clock_exchange.h)
  slb_lcm::clock_sync_t clock_request_;
  comm::Subscriptions subs_;
  // The 1 kHz loop's messages are fixed-size: encoded into buffers sized here, never allocated.
  CommandPublisher commands_;
  comm::FixedPublisher<slb_lcm::controller_status_t> status_pub_;
  std::unique_ptr<ArmsIo> arms_;
  Phase phase_;
  long trials_{0};
  int signal_in_trial_{0};  // the stop signal that ended the loop during a trial
  // Faults that hold the arms: the runner's silence, implausible feedback, an implausible own command.
  std::int64_t hold_until_us_{0};
  long silent_holds_{0}, implausible_holds_{0}, commands_refused_{0}, clock_holds_{0};
  // A driving trial waits this long for a usable clock before it is refused.
  static constexpr std::int64_t kClockWaitUs = 2000000;
  std::int64_t clock_wait_until_us_{0};
  bool ready_sent_{false};  // controller_ready published for this trial
  std::vector<double> silent_hold_ms_;  // from the runner's last valid message to the hold
  slb_lcm::trial_event_t fault_event_;  // said again every 100 ms of the hold (a lost packet is not lost news)
  std::int64_t fault_sent_us_{0};
  std::int64_t idle_said_us_{0};        // the last controller_idle beacon (this machine's clock)
  int arm_fault_trial_{-1};             // the trial the arms' fault was reported to
  bool arm_fault_said_{false};
  control::ControllerInputs inputs_;
  ArmCommands out_;
  std::string command_why_;
  const control::ControllerStatus* status_{nullptr};  // of the last step
  const comm::PlausibleBounds bounds_;
  std::vector<float> step_us_;
  DeadlineLoop* loop_{nullptr};  // the 1 kHz loop, while it runs
  std::int64_t overruns_{0};
  std::string realtime_;  // why SCHED_FIFO was not granted ("" = granted)
};

ControllerProcess::ControllerProcess(const ControllerProcessOptions& o)
    : o_(o),
      dir_(o.data_dir.empty() ? DataDir() : o.data_dir),
      files_(model::ModelFiles::Load(dir_)),
      sys_(model::PaperModel(table_, o.height_m, o.mass_kg, backpack_)),
      cfg_(control::ControllerConfig::Load(dir_)),
      capacity_(static_cast<std::size_t>((o.duration_s > 0 ? o.duration_s : 600.0) * 1000) + 16),
      bus_(CheckedUrl(o), comm::ResolveLabKey(o.bus.lab_key)),
      subs_(&bus_, "slb-controller"),
      commands_(&bus_, &stamp_),
      status_pub_(&bus_, comm::kControllerStatusChannel, slb_lcm::controller_status_t{}) {
  OverrideHorizon(o.horizon, &cfg_.mpc);
  controller_.Setup(sys_, markers_, cfg_);
  if (o.arm_backend == ArmBackend::kKortex) {
    arms_ = std::make_unique<KortexArmsIo>(&bus_, o.lab_config.empty() ? gen3::DefaultKortexLabConfig(dir_) : o.lab_config,
                                           backpack_, &implausible_, &commands_, capacity_);
  }
  mocap_.markers = &markers_;
  mocap_.implausible = &implausible_;
  mocap_.frame = model::MarkerFrame(markers_.size());
  mocap_.incoming = model::MarkerFrame(markers_.size());
  subs_.Add<slb_lcm::mocap_frame_t>(comm::kMocapChannel, [this](const auto& m) { mocap_.OnMocap(m); });
  if (!arms_) arms_ = std::make_unique<LcmArms>(&subs_, backpack_, sys_.num_arms(), &implausible_, &commands_);
  subs_.Add<slb_lcm::trial_event_t>(comm::kTrialEventChannel, [this](const auto& m) { events_.OnEvent(m); });
  subs_.Add<slb_lcm::clock_sync_t>(comm::kClockChannel, [this](const auto& m) {
    clock_.OnMessage(m, LocalBusClockUs() - bus_.arrival_age_us());  // t4: the kernel's receive time
    comm::UseForBusClock(clock_);  // every stamp and check of this process on the runner's timeline
  });
  if (!o.session) {  // one-trial mode drives the arms from the start (from the first arm status over LCM)
    phase_.condition = model::Condition::kComp;
    phase_.drive = true;
  }
  step_us_.reserve(capacity_);
}

ControllerProcessSummary ControllerProcess::Run() {
  EnterRealtime();
  arms_->Start();  // configure and activate before the first trial
  const std::int64_t t0 = BusClockUs();
  Loop();
  arms_->Stop();  // Kortex: brake to rest, single-level servoing, sessions closed
  return Summary((BusClockUs() - t0) * 1e-6);
}

void ControllerProcess::EnterRealtime() {
  InstallStopHandlers();
  realtime_ = TryRealtime(o_.rt_priority);
  if (!realtime_.empty()) Say("warning: %s; running with normal scheduling (overruns are counted)", realtime_.c_str());
}

void ControllerProcess::Loop() {
  DeadlineLoop loop(std::chrono::microseconds(1000));
  loop_ = &loop;
  const std::int64_t t0 = BusClockUs();
  while (!StopRequested() && (o_.duration_s <= 0 || BusClockUs() - t0 < o_.duration_s * 1e6)) {
    bus_.HandleReady();  // read: the bus (motion capture, the runner's events; the lab's arms over LCM)
    if (clock_.Due(LocalBusClockUs(), &clock_request_)) bus_.Publish(comm::kClockChannel, clock_request_);
    ReadSession();
    SayIdle();
    const std::int64_t now = BusClockUs();
    CheckHolds(now);
    const bool ready = arms_->Read(now, phase_);  // read: the arms
    ReportArmFault(now);
    const bool stepped = phase_.drive && ready && ClockLive();
    if (stepped) Update(now);  // update: the controller step
    Write(now, stepped);       // write: the arms, the controller's status
    loop.Wait();
  }
  if (o_.session && StopRequested() && phase_.condition) {
    signal_in_trial_ = LastStopSignal();
    Say("stopped by signal %d during trial %d: the arms hold (%s); exiting", signal_in_trial_,
        phase_.trial + 1,
        o_.arm_backend == ArmBackend::kKortex ? "braked to rest over Kortex"
                                              : "the lab's drivers brake on the stale commands");
  }
  overruns_ = loop.overruns();
  loop_ = nullptr;
}

// Between the runner's trials, once a second: controller_idle (comm/trial_wire.h) with what this
// process knows of its clock, so the runner's preflight finds a missing controller before a Comp
// trial's countdown. Signed by the bus like every message; intervals on this machine's clock (the
// bus clock steps when its offset is first known).
void ControllerProcess::SayIdle() {
  if (!o_.session || phase_.condition) return;
  const std::int64_t local = LocalBusClockUs();
  if (idle_said_us_ != 0 && local - idle_said_us_ < 1000000) return;
  idle_said_us_ = local;
  const slb_lcm::trial_event_t e =
      comm::MakeEvent(BusClockUs(), -1, comm::kEventControllerIdle, comm::ClockWords(clock_, local),
                      comm::Sender::kController, &stamp_);
  bus_.Publish(comm::kTrialEventChannel, e);
}

// The runner's trial_start re-arms the process, whatever its index; its trial_end (or a trial the
// process ended itself) leaves the arms to the hold.
void ControllerProcess::ReadSession() {
  if (!o_.session) return;
  if (events_.pending_start) {
    const comm::TrialStart start = *events_.pending_start;
    events_.pending_start.reset();
    StartTrial(start);
  }
  if (phase_.condition && !events_.running()) {
    Say("trial %d ended: the arms hold", phase_.trial + 1);
    phase_.condition.reset();
    phase_.drive = false;
  }
}

void ControllerProcess::StartTrial(const comm::TrialStart& start) {
  phase_.trial = start.trial;
  stamp_.session = start.session;
  stamp_.nonce = start.nonce;
  implausible_.first.clear();
  hold_until_us_ = 0;
  arm_fault_trial_ = -1;
  phase_.condition = start.condition;
  phase_.drive = model::ControllerOn(start.condition);
  // One line per trial, numbered as the runner's prompt numbers it (1-based protocol index).
  Say("trial %d (%s %s, participant %s): %s", start.trial + 1,
      std::string(model::TaskName(start.task)).c_str(),
      std::string(model::ConditionName(start.condition)).c_str(), start.participant.c_str(),
      phase_.drive ? "the controller drives the arms" : "no controller in this condition, the arms hold");
  if (!phase_.drive) return;
  // Not live without the runner's timeline (comm/clock_exchange.h): it holds until its clock is
  // usable, for at most kClockWaitUs (the runner answers while it waits for the controller).
  clock_wait_until_us_ = BusClockUs() + kClockWaitUs;
  ready_sent_ = false;
  // Set up for this participant (allocates: between trials only).
  sys_.human = model::ComputeHumanSegments(table_, start.height_m, start.mass_kg);
  controller_.Setup(sys_, markers_, cfg_);
  arms_->Rearm();
  mocap_.new_frame = false;
  ++trials_;
}

void ControllerProcess::CheckHolds(std::int64_t now_us) {
  if (o_.session && phase_.condition && events_.RunnerSilent(now_us)) {
    silent_hold_ms_.push_back((now_us - events_.last_runner_us) * 1e-3);
    FaultTrial("the session runner went silent (no valid message for " +
                   std::to_string((now_us - events_.last_runner_us) / 1000) + " ms)",
               now_us);
    events_.ended = true;
    ++silent_holds_;
  }
  if (phase_.drive && !ClockLive() && now_us >= clock_wait_until_us_) {
    FaultTrial(comm::ClockWords(clock_, LocalBusClockUs()) + " (more than " +
                   std::to_string(static_cast<int>(comm::kMaxClockUncertaintyUs)) +
                   " us): not live, its stamps cannot be put on the runner's timeline",
               now_us);
    ++clock_holds_;
  }
  if (phase_.drive && !implausible_.first.empty()) {
    FaultTrial(implausible_.first, now_us);
    ++implausible_holds_;
  }
}

// Holds the arms for 0.5 s (the lab's arms: explicit hold commands) and ends the trial with a
// "fault" event saying why.
void ControllerProcess::FaultTrial(const std::string& what, std::int64_t now_us) {
  Say("%s; the arms hold", what.c_str());
  fault_event_ = slb_lcm::trial_event_t{};
  if (o_.session && phase_.trial >= 0) {
    fault_event_ = comm::MakeEvent(now_us, phase_.trial, comm::kEventFault, "slb-controller: " + what + "; the arms hold",
                                   comm::Sender::kController, &stamp_);
    bus_.Publish(comm::kTrialEventChannel, fault_event_);
    fault_sent_us_ = now_us;
  }
  phase_.condition.reset();
  phase_.drive = false;
  hold_until_us_ = now_us + 500000;
}

// A fault the arms latched ends the trial running ("fault" naming the arm, once per trial); every
// later trial is refused the same way (restart the process once the cause is cleared).
void ControllerProcess::ReportArmFault(std::int64_t now_us) {
  const std::string& fault = arms_->fault();
  if (fault.empty()) return;
  if (!arm_fault_said_) {
    const std::string when = phase_.condition ? "in trial " + std::to_string(phase_.trial) : "between trials";
    Say("%s (%s); the arms hold (restart slb-controller once the cause is cleared)", fault.c_str(), when.c_str());
    arm_fault_said_ = true;
  }
  if (phase_.trial < 0 || !phase_.condition || arm_fault_trial_ == phase_.trial) return;
  const slb_lcm::trial_event_t e = comm::MakeEvent(now_us, phase_.trial, comm::kEventFault,
                                                   "slb-controller: " + fault + "; the arms hold",
                                                   comm::Sender::kController, &stamp_);
  bus_.Publish(comm::kTrialEventChannel, e);
  arm_fault_trial_ = phase_.trial;
}

// The controller step on the latest feedback; its commands in out_, each checked against the
// joint limits + margin (a command outside them is never sent: that arm holds).
void ControllerProcess::Update(std::int64_t now_us) {
  inputs_.now_us = now_us;
  inputs_.mocap = mocap_.new_frame ? &mocap_.frame : nullptr;
  mocap_.new_frame = false;
  const int n = sys_.num_arms();
  for (int a = 0; a < n; ++a) {
    const drivers::ArmState& s = arms_->state(a);
    inputs_.arms[a] = control::ArmFeedbackIn{s.utime_us, s.q, s.qd};
  }
  const control::ControllerOutput& result = controller_.Step(inputs_);
  if (step_us_.size() < step_us_.capacity()) step_us_.push_back(static_cast<float>(result.status.step_us));
  for (int a = 0; a < n; ++a) {
    const auto i = static_cast<std::size_t>(a);
    out_.command[i] = controller_.Command(a, now_us);
    out_.hold[i] = !comm::PlausibleCommand(out_.command[i], backpack_.arms[i], bounds_, &command_why_);
    if (out_.hold[i]) {
      ++commands_refused_;
      if (implausible_.first.empty()) implausible_.first = "its own arm command: " + command_why_;
    }
  }
  status_ = &result.status;
}

void ControllerProcess::Write(std::int64_t now_us, bool stepped) {
  if (stepped && !ready_sent_ && o_.session && phase_.trial >= 0) {  // the clock it drives by, for the trial's record
    bus_.Publish(comm::kTrialEventChannel,
                 comm::MakeEvent(now_us, phase_.trial, comm::kEventControllerReady,
                                 comm::ClockWords(clock_, LocalBusClockUs()), comm::Sender::kController, &stamp_));
    ready_sent_ = true;
  }
  if (stepped) {
    arms_->Write(now_us, out_);
    status_pub_.Publish(comm::ToMessage(controller_.counts().steps, *status_, static_cast<int>(loop_->overruns())));
    return;
  }
  const bool fault_hold = now_us < hold_until_us_;
  if (fault_hold && fault_event_.nonce != 0 && now_us - fault_sent_us_ >= 100000) {
    bus_.Publish(comm::kTrialEventChannel, fault_event_);
    fault_sent_us_ = now_us;
  }
  arms_->Idle(now_us, phase_, fault_hold);
}

ControllerProcessSummary ControllerProcess::Summary(double seconds) const {
  ControllerProcessSummary s;
  s.seconds = seconds;
  s.trials = trials_;
  s.bad_events = events_.bad_events;
  s.refused = events_.refused;
  s.implausible_feedback = implausible_.count;
  s.implausible_holds = implausible_holds_;
  s.clock_holds = clock_holds_;
  s.commands_refused = commands_refused_;
  s.runner_silent_holds = silent_holds_;
  s.silent_hold_ms = silent_hold_ms_;
  s.dropped_messages = subs_.dropped();
  s.datagrams = bus_.datagrams();
  s.auth = comm::ToJson(bus_.auth());
  s.clock = comm::ToJson(clock_, LocalBusClockUs());
  s.steps = controller_.counts();
  s.overruns = overruns_;
  s.mocap_frames = mocap_.frames;
  s.rejected_messages = mocap_.rejected;
  s.arm_commands_sent = commands_.sent();
  arms_->Fill(&s);
  s.mocap_hz = mocap_.frames / seconds;
  s.arm_status_hz_per_arm = s.arm_status_messages / seconds / std::max(1, sys_.num_arms());
  s.step_us = TimingSummary::Of(step_us_);
  s.realtime = realtime_.empty();
  s.arm_backend = o_.arm_backend;
  s.signal_in_trial = signal_in_trial_;
  return s;
}

}  // namespace

ControllerProcessSummary RunControllerProcess(const ControllerProcessOptions& options) {
  if (options.bus.test_clock_offset_us != 0 || options.bus.test_clock_drift_ppm != 0) {
    SetBusClockSkewForTest(options.bus.test_clock_offset_us, options.bus.test_clock_drift_ppm);
  }
  return ControllerProcess(options).Run();
}

}  // namespace slb::lab
