#include "lab/lab_process.h"

#include <arpa/inet.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/clock_exchange.h"
#include "comm/plausible.h"
#include "comm/publisher.h"
#include "comm/bus.h"
#include "comm/safe_subscribe.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/realtime.h"
#include "gen3/kortex/arm_config.h"
#include "lab/controller_process.h"
#include "lab/kortex_rack.h"
#include "lab/lab_step.h"
#include "lab/virtual_trial.h"
#include "model/system_model.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"

namespace slb::lab {
namespace {

// What the lab hears: the arms' latest commands, the belt command, the runner's events. In session
// mode commands are taken only for the running trial (comm/bus_trust.h: the session and trial
// nonces, sequence numbers, time stamps); one-trial mode has no runner and takes unstamped ones.
struct Inbox {
  bool session{false};
  int num_arms{0};
  std::vector<drivers::ArmCommand> commands;
  std::vector<bool> have_command;
  std::vector<comm::SequenceGate> arm_seq;
  double belt_command{0};
  long arm_commands{0}, rejected{0}, implausible_belt{0};
  comm::TrialEventInbox events{"slb-lab"};
  comm::Stamp stamp;  // the lab's own events and status: the running trial's session and nonce
  comm::PlausibleBounds bounds;
  comm::ClockClient clock;  // this clock to the runner's, asked continuously (comm/clock_exchange.h)

  // A clock request when one is due.
  void AskClock(comm::Bus* bus) {
    slb_lcm::clock_sync_t m;
    if (clock.Due(LocalBusClockUs(), &m)) bus->Publish(comm::kClockChannel, m);
  }

  void ResetForTrial(int arms, double belt_mps) {
    num_arms = arms;
    commands.assign(static_cast<std::size_t>(arms), drivers::ArmCommand{});
    have_command.assign(static_cast<std::size_t>(arms), false);
    arm_seq.assign(static_cast<std::size_t>(arms), comm::SequenceGate{});
    belt_command = belt_mps;
  }
  // Unstamped (one-trial mode) or for the running trial (session mode).
  bool Trusted(std::int64_t msg_session, std::int64_t msg_nonce, std::int64_t seq, std::int64_t utime,
               comm::SequenceGate* arm_gate) {
    if (!session) return msg_session == 0 && msg_nonce == 0;
    return arm_gate != nullptr ? events.AcceptControllerCommand(msg_session, msg_nonce, seq, utime, arm_gate)
                               : events.AcceptRunnerCommand(msg_session, msg_nonce, seq, utime);
  }
  void OnArm(const slb_lcm::arm_command_t& msg) {
    drivers::ArmCommand c;
    bool hold = false;
    if (!comm::FromMessage(msg, num_arms, &c, &hold) ||
        !Trusted(msg.session, msg.nonce, msg.seq, msg.utime, &arm_seq[static_cast<std::size_t>(msg.arm)])) {
      ++rejected;
      return;
    }
    ++arm_commands;
    if (hold) c.utime_us = 0;  // an explicit hold: let the limiter brake to rest
    commands[static_cast<std::size_t>(msg.arm)] = c;
    have_command[static_cast<std::size_t>(msg.arm)] = true;
  }
  void OnTreadmill(const slb_lcm::treadmill_t& msg) {
    if (!Trusted(msg.session, msg.nonce, msg.seq, msg.utime, nullptr)) return;
    if (!comm::PlausibleBelt(msg.belt_speed, bounds, nullptr)) {
      ++implausible_belt;
      return;
    }
    belt_command = std::abs(msg.belt_speed);  // negative = backward
  }
};

struct Counters {
  long mocap{0}, plate_msgs{0}, status_msgs{0}, n{0}, overruns{0};
  double com_sup_model{0}, com_sup_phys{0};
  std::string stop{"none"};
  long runner_silent_stops{0};
  std::vector<double> silent_belt_stop_ms;  // from the runner's last valid message to the belt at rest
  double stop_s{0}, seconds{0};
  double setup_ms_max{0};  // the longest trial set-up (the lab step's construction)
  int signal_in_trial{0};  // the stop signal that ended a session's trial (0: none)
};

// ---- Kortex arms (--arms kortex) ---------------------------------------------------------------

// The rack of Kortex arms at the lab config's addresses, or at `addresses` (one per backpack arm,
// in its order) when given.
std::unique_ptr<KortexArmRack> MakeKortexRack(const LabProcessOptions& o, const sim::LabResources& res,
                                                   const std::filesystem::path& data_dir) {
  const std::filesystem::path file = o.lab_config.empty() ? data_dir / "lab/gen3_arms_virtual.toml" : o.lab_config;
  kortex::LabArms arms = kortex::LoadLabArms(file);
  std::string warning;
  const kortex::Credentials credentials = kortex::LoadCredentials(arms.credentials_file, &warning);
  if (!warning.empty()) std::fprintf(stderr, "slb-lab: warning: %s\n", warning.c_str());
  if (!o.kortex_addresses.empty()) {
    if (o.kortex_addresses.size() != res.backpack.arms.size()) {
      throw Error("--kortex-address: " + std::to_string(o.kortex_addresses.size()) + " address(es) for " +
                  std::to_string(res.backpack.arms.size()) + " arms (one per backpack arm, in its order)");
    }
    for (std::size_t a = 0; a < o.kortex_addresses.size(); ++a) {
      const std::string& address = o.kortex_addresses[a];
      in_addr probe{};
      if (inet_pton(AF_INET, address.c_str(), &probe) != 1) {
        throw Error("--kortex-address: '" + address + "' is not an IPv4 address");
      }
      const std::string& mount = res.backpack.arms[a].mount_name;
      bool found = false;
      for (kortex::ArmConnection& c : arms.arms) {
        if (c.mount == mount) {
          c.address = address;
          found = true;
        }
      }
      if (!found) {  // the lab config's settings for this mount
        kortex::ArmConnection c = arms.defaults;
        c.mount = mount;
        c.address = address;
        arms.arms.push_back(c);
      }
    }
  }
  return std::make_unique<KortexArmRack>(res.backpack, res.arm_inertias, res.config.arms, arms, credentials);
}

// Until the loop's next tick; with Kortex arms, serving their endpoints meanwhile (a Refresh is
// answered as it arrives). WaitAndPump stops kPumpMarginUs before the tick so that the loop's
// own wait, not a late pump, decides whether the tick is late.
void WaitForTick(DeadlineLoop* loop, KortexArmRack* rack) {
  constexpr std::int64_t kPumpMarginUs = 50;
  if (rack != nullptr) {
    const std::int64_t to_tick_us = (loop->ticks() + 1) * 1000 - loop->ElapsedUs();
    rack->WaitAndPump(MonotonicUs() + to_tick_us - kPumpMarginUs);
  }
  loop->WaitCatchUp();
}

std::vector<KortexEndpointSummary> RackSummary(const KortexArmRack& rack) {
  std::vector<KortexEndpointSummary> arms;
  for (int a = 0; a < rack.num_arms(); ++a) {
    const gen3::KortexEndpoint& e = rack.endpoint(a);
    const gen3::KortexEndpointCounts& n = e.counts();
    arms.push_back({e.address(), n.refreshes, n.feedbacks, n.error_frames, n.dropped, n.faults, n.sessions_opened,
                    kortex::pb::ArmState_Name(e.arm_state())});
  }
  return arms;
}

// ---- One trial -------------------------------------------------------------------------------

// One trial at 1 kHz until `limit_s` of simulated time, a stop request, or the runner's trial_end
// for `session_trial` (>= 0 in session mode; a new trial_start also ends it). With `rack`, the
// trial's arms are served over Kortex (no arm commands taken, no arm status published). Each tick:
// the runner's events (the end), the lab step with the commands heard, what the devices measured
// published, the summary's figures.
class LabTrialRun {
 public:
  LabTrialRun(comm::Bus* bus, Inbox* inbox, const sim::LabResources& res, const sim::LabTrial& trial, double limit_s,
              int session_trial, KortexArmRack* rack, Counters* counters)
      : bus_(*bus), h_(*inbox), limit_s_(limit_s), session_trial_(session_trial),
        rack_(rack), c_(*counters), setup0_us_(BusClockUs()), step_(res, trial, LabStepOptions{rack}),
        markers_(res.markers),
        // What the paper's model says of this body, for the summary.
        paper_model_(model::PaperModel(res.anthropometrics, trial.participant.height_m, trial.participant.mass_kg,
                                       model::WearsBackpack(trial.condition)
                                           ? std::optional<model::BackpackModel>(res.backpack)
                                           : std::nullopt)),
        status_pub_(bus, comm::kArmStatusChannel, slb_lcm::arm_status_t{}) {
    c_.setup_ms_max = std::max(c_.setup_ms_max, (BusClockUs() - setup0_us_) * 1e-3);
    // One-trial mode keeps the start belt; a session trial waits for the runner's belt command.
    h_.ResetForTrial(step_.num_arms(), session() ? 0.0 : h_.belt_command);
  }

  void Run() {
    wall0_us_ = BusClockUs();
    step_.SetDriverClock(wall0_us_);
    if (session()) Event(wall0_us_, comm::kEventLabReady, comm::ClockWords(h_.clock, LocalBusClockUs()));
    DeadlineLoop loop(std::chrono::microseconds(1000));
    while (limit_s_ <= 0 || step_.lab().now_us() < limit_s_ * 1e6) {
      if (StopRequested()) {
        if (!session()) break;
        // A session trial stopped by a signal winds down as after a trial_end: the belt stops and
        // its status goes on until it is at rest, so the runner sees the stop confirmed.
        if (stopping_since_us_ == 0 && !h_.events.ended) {  // not already winding down after a trial_end
          stopping_since_us_ = BusClockUs();
          interrupted_ = true;
          end_ = "stopped by signal " + std::to_string(LastStopSignal());
        }
      }
      bus_.HandleReady();
      h_.AskClock(&bus_);
      if (session() && h_.events.pending_start) {  // the runner moved on
        end_ = "the runner started its next trial";
        break;
      }
      if (session() && Ended()) {
        if (end_.empty()) end_ = silent_ ? "the session runner went silent" : "the runner's trial_end";
        break;
      }
      const LabTick& tick = Step();
      Publish(tick);
      Tally(tick);
      WaitForTick(&loop, rack_);
    }
    if (end_.empty()) end_ = StopRequested() ? "stopped by a signal" : "the time limit";
    step_.Finish();
    c_.overruns += loop.overruns();
    c_.seconds += step_.lab().now_us() * 1e-6;
  }
  /// How the trial ended ("the runner's trial_end", "stopped by signal 15", ...).
  const std::string& end() const { return end_; }
  /// A stop signal came while the trial ran (not during the wind-down after the runner's end).
  bool interrupted() const { return interrupted_; }

 private:
  bool session() const { return session_trial_ >= 0; }

  // The end: on the runner's trial_end, or when its heartbeat goes silent, the belt is stopped here
  // and the trial ends once the belt is at rest (or 3 s later); meanwhile the trial's status goes
  // on, so the runner sees the stop confirmed. True when the trial is over.
  bool Ended() {
    if (stopping_since_us_ == 0 && h_.events.ended) stopping_since_us_ = BusClockUs();
    if (stopping_since_us_ == 0 && h_.events.RunnerSilent(BusClockUs())) Silence();
    if (stopping_since_us_ == 0) return false;
    h_.belt_command = 0;
    const std::int64_t now_us = BusClockUs();
    if (silent_ && now_us - fault_sent_us_ >= 100000) {
      bus_.Publish(comm::kTrialEventChannel, silence_fault_);
      fault_sent_us_ = now_us;
    }
    // At rest, the trial's status goes on for 100 ms (the runner confirms the stop from it).
    if (at_rest_us_ == 0 && std::abs(step_.lab().treadmill().speed_mps()) < 1e-4) {
      at_rest_us_ = now_us;
      if (silent_) c_.silent_belt_stop_ms.push_back((now_us - stopping_since_us_) * 1e-3);
    }
    if ((at_rest_us_ != 0 && now_us - at_rest_us_ > 100000) || now_us - stopping_since_us_ > 3000000) {
      h_.events.ended = true;  // ended here after a silence: a new session may start the next trial
      return true;
    }
    return false;
  }

  // The runner went silent: the belt stops, and "fault" says why every 100 ms of the wind-down
  // (a lost packet is not lost news).
  void Silence() {
    stopping_since_us_ = h_.events.last_runner_us;
    silent_ = true;
    const std::int64_t now_us = BusClockUs();
    const std::string why = "slb-lab: the session runner went silent (no valid message for " +
                            std::to_string((now_us - stopping_since_us_) / 1000) + " ms); belt stopped";
    std::fprintf(stderr, "%s\n", why.c_str());
    silence_fault_ = comm::MakeEvent(now_us, session_trial_, comm::kEventFault, why, comm::Sender::kLab, &h_.stamp);
    ++c_.runner_silent_stops;
  }

  // The lab's millisecond, with the belt and the arms as last commanded; the arms' status.
  const LabTick& Step() {
    step_.CommandBelt(h_.belt_command);
    const LabTick& tick = step_.Step();
    for (int a = 0; a < step_.num_arms() && rack_ == nullptr; ++a) {
      const auto i = static_cast<std::size_t>(a);
      if (h_.have_command[i]) step_.Command(a, h_.commands[i]);
      status_pub_.Publish(comm::ToMessage(a, frame_id_, tick.arms[a], 2));
      ++c_.status_msgs;
    }
    ++frame_id_;
    return tick;
  }

  // What the devices measured this tick, on the wall clock: motion capture, plates, belt, button,
  // and the stop events (once each).
  void Publish(const LabTick& tick) {
    const std::int64_t now = wall0_us_ + tick.now_us;
    if (tick.new_frame) {
      model::MarkerFrame frame = tick.frame;
      frame.utime_us += wall0_us_;
      const slb_lcm::mocap_frame_t m = comm::ToMessage(frame, markers_);
      bus_.Publish(comm::kMocapChannel, m);
      ++c_.mocap;
    }
    if (tick.new_plates) {
      for (int p = 0; p < sim::kNumPlates; ++p) {
        const slb_lcm::force_plate_t m = comm::ToMessage(wall0_us_ + tick.plates_utime_us, p, tick.plates[p]);
        bus_.Publish(comm::kForcePlateChannel, m);
        ++c_.plate_msgs;
      }
      slb_lcm::treadmill_t t{};
      t.utime = now;
      t.belt_speed = tick.belt_measured_mps;
      t.belt_position = -step_.lab().treadmill().displacement_m();
      h_.stamp.Apply(&t);
      bus_.Publish(comm::kTreadmillStatusChannel, t);
      slb_lcm::button_t b{};
      b.utime = now;
      b.pressed = tick.button_pressed;
      b.foot_lift = tick.foot_lifted;
      h_.stamp.Apply(&b);
      bus_.Publish(comm::kButtonChannel, b);
    }
    if (session() && tick.button_released && !said_release_) {
      said_release_ = true;
      Event(now, comm::kEventButtonRelease, "");
    }
    if (session() && tick.foot_lifted && !said_lift_) {
      said_lift_ = true;
      Event(now, comm::kEventFootLift, "");
    }
  }

  // The summary's figures: the first stop rule that fired, and CoM-SUP while the belt runs before
  // it, by the paper's model on the body's true segments and by the simulator's true CoM.
  void Tally(const LabTick& tick) {
    if (c_.stop == "none") {
      if (tick.foot_lifted) c_.stop = "foot_lift";
      if (tick.button_released) c_.stop = "button_release";
      if (c_.stop != "none") c_.stop_s = tick.now_us * 1e-6;
    }
    if (c_.stop != "none" || h_.belt_command <= 0) return;
    const sim::BodyState& body = step_.lab().body();
    std::array<model::FullJoints, model::kMaxArms> q{};
    for (int a = 0; a < step_.num_arms(); ++a) q[a] = step_.lab().arm(a).true_q();
    model::SystemData d;
    model::ComputeSystem(paper_model_, body.hip_left, body.hip_right, body.trunk, q, &d);
    const model::Vec2 sup = model::Horizontal(body.trunk.translation());
    c_.com_sup_model += (model::Horizontal(d.com) - sup).norm();
    c_.com_sup_phys += (model::Horizontal(body.com) - sup).norm();
    ++c_.n;
  }

  void Event(std::int64_t utime, const char* kind, const std::string& detail) {
    const slb_lcm::trial_event_t e = comm::MakeEvent(utime, session_trial_, kind, detail, comm::Sender::kLab, &h_.stamp);
    bus_.Publish(comm::kTrialEventChannel, e);
  }

  comm::Bus& bus_;
  Inbox& h_;
  const double limit_s_;
  const int session_trial_;
  KortexArmRack* rack_;
  Counters& c_;
  const std::int64_t setup0_us_;
  LabStep step_;
  const model::MarkerSet& markers_;
  const model::SystemModel paper_model_;
  comm::FixedPublisher<slb_lcm::arm_status_t> status_pub_;
  std::int64_t wall0_us_{0};
  std::int64_t stopping_since_us_{0}, at_rest_us_{0}, fault_sent_us_{0};
  bool silent_{false};
  bool interrupted_{false};
  std::string end_;
  slb_lcm::trial_event_t silence_fault_;
  std::int32_t frame_id_{0};
  bool said_release_{false}, said_lift_{false};
};

// ---- The process --------------------------------------------------------------------------------

// The lab process's steps: set up (the lab's resources, the Kortex rack, the bus), enter real time,
// one trial or the session (idle between the runner's trials), summarise.
class LabProcess {
 public:
  explicit LabProcess(const LabProcessOptions& o)
      : o_(o),
        data_dir_(o.data_dir.empty() ? DataDir() : o.data_dir),
        res_(sim::LabResources::Load(data_dir_)),
        rack_(o.kortex_arms ? MakeKortexRack(o, res_, data_dir_) : nullptr),
        bus_(CheckedUrl(o), comm::ResolveLabKey(o.bus.lab_key)),
        subs_(&bus_, "slb-lab") {
    h_.session = o.session;
    if (!rack_) subs_.Add<slb_lcm::arm_command_t>(comm::kArmCommandChannel, [this](const auto& m) { h_.OnArm(m); });
    subs_.Add<slb_lcm::treadmill_t>(comm::kTreadmillCommandChannel, [this](const auto& m) { h_.OnTreadmill(m); });
    subs_.Add<slb_lcm::trial_event_t>(comm::kTrialEventChannel, [this](const auto& m) { h_.events.OnEvent(m); });
    subs_.Add<slb_lcm::clock_sync_t>(comm::kClockChannel, [this](const auto& m) {
      const std::int64_t arrival = LocalBusClockUs() - bus_.arrival_age_us();  // t4: the kernel's receive time
      const long before = h_.clock.answers();
      h_.clock.OnMessage(m, arrival);
      comm::UseForBusClock(h_.clock);  // every stamp and check of this process on the runner's timeline
      // With a test's clock skew, the estimate's error against the injected truth, per answer.
      const double truth = TestSkewTrueOffsetUs(arrival);
      if (h_.clock.answers() > before && comm::ClockUsable(h_.clock) && !std::isnan(truth) &&
          clock_errors_us_.size() < clock_errors_us_.capacity()) {
        clock_errors_us_.push_back(static_cast<float>(std::abs(h_.clock.sync().OffsetAt(arrival) - truth)));
      }
    });
    if (o.bus.test_clock_offset_us != 0 || o.bus.test_clock_drift_ppm != 0) clock_errors_us_.reserve(1 << 16);
    if (o.start_belt_mps) h_.belt_command = *o.start_belt_mps;
  }

  LabProcessSummary Run() {
    InstallStopHandlers();
    realtime_ = TryRealtime(70);
    if (!realtime_.empty()) {
      std::fprintf(stderr, "slb-lab: warning: %s; running with normal scheduling (overruns are counted)\n",
                   realtime_.c_str());
    }
    if (o_.session) {
      Session();
    } else {
      const sim::LabTrial one =
          VirtualTrial(res_, o_.task, o_.condition, o_.participant, o_.height_m, o_.mass_kg, o_.seed, 0);
      LabTrialRun(&bus_, &h_, res_, one, o_.duration_s, -1, rack_.get(), &c_).Run();
      trials_ = 1;
    }
    return Summary();
  }

 private:
  // The URL, refused when its ttl lets the lab's packets leave the machine (comm::CheckLcmUrl).
  static std::string CheckedUrl(const LabProcessOptions& o) {
    const std::string url = o.bus.lcm_url.empty() ? std::string(comm::kDefaultLcmUrl) : o.bus.lcm_url;
    const std::string ttl_warning = comm::CheckLcmUrl(url, o.bus.allow_lcm_ttl);
    if (!ttl_warning.empty()) std::fprintf(stderr, "slb-lab: %s\n", ttl_warning.c_str());
    return url;
  }

  // The lab of `slb session run --lab lcm`: idle (lab_idle once a second; with Kortex arms the
  // parked arms step at 1 kHz) until the runner's trial_start, then that trial.
  void Session() {
    // Intervals on this machine's clock: the bus clock steps when its offset to the runner's is
    // first known (by seconds across machines), the stamps on the wire are on the bus clock.
    const std::int64_t t0 = LocalBusClockUs();
    std::int64_t last_idle = 0;
    std::optional<DeadlineLoop> idle;  // with Kortex arms: the parked arms' 1 kHz between trials
    while (!StopRequested() && (o_.duration_s <= 0 || LocalBusClockUs() - t0 < o_.duration_s * 1e6)) {
      if (h_.events.pending_start) {
        const comm::TrialStart start = *h_.events.pending_start;
        h_.events.pending_start.reset();
        Trial(start);
        last_idle = 0;
        idle.reset();
        continue;
      }
      h_.AskClock(&bus_);
      const std::int64_t local = LocalBusClockUs();
      if (local - last_idle >= 1000000) {
        const slb_lcm::trial_event_t e = comm::MakeEvent(BusClockUs(), -1, comm::kEventLabIdle,
                                                         comm::ClockWords(h_.clock, local), comm::Sender::kLab, &h_.stamp);
        bus_.Publish(comm::kTrialEventChannel, e);
        last_idle = local;
      }
      if (rack_) {
        if (!idle) idle.emplace(std::chrono::microseconds(1000));
        bus_.HandleReady();
        rack_->StepParked();
        WaitForTick(&*idle, rack_.get());
      } else {
        bus_.Handle(50);
      }
    }
  }

  // The runner's trial: its participant on the belt (the same virtual participant and trial
  // variation as the in-process lab) until the runner ends it; should the runner vanish, the lab
  // ends it 10 s after the time limit.
  void Trial(const comm::TrialStart& start) {
    h_.stamp.session = start.session;
    h_.stamp.nonce = start.nonce;
    if (!comm::ClockUsable(h_.clock)) {  // not live: its stamps cannot be put on the runner's timeline
      const std::string why = "slb-lab: " + comm::ClockWords(h_.clock, LocalBusClockUs()) + " (more than " +
                              std::to_string(static_cast<int>(comm::kMaxClockUncertaintyUs)) + " us): trial refused";
      std::fprintf(stderr, "%s\n", why.c_str());
      bus_.Publish(comm::kTrialEventChannel,
                   comm::MakeEvent(BusClockUs(), start.trial, comm::kEventFault, why, comm::Sender::kLab, &h_.stamp));
      h_.stamp.nonce = 0;
      return;
    }
    const sim::LabTrial trial = VirtualTrial(res_, start.task, start.condition, start.participant, start.height_m,
                                             start.mass_kg, start.seed, start.trial);
    c_.stop = "none";
    // One line per trial, numbered as the runner's prompt numbers it (1-based protocol index).
    std::fprintf(stderr, "slb-lab: trial %d (%s %s, participant %s): on the belt\n", start.trial + 1,
                 std::string(model::TaskName(start.task)).c_str(),
                 std::string(model::ConditionName(start.condition)).c_str(), start.participant.c_str());
    LabTrialRun run(&bus_, &h_, res_, trial, start.max_duration_s + 10.0, start.trial, rack_.get(), &c_);
    run.Run();
    if (run.interrupted()) {
      c_.signal_in_trial = LastStopSignal();
      std::fprintf(stderr, "slb-lab: trial %d %s: the belt stopped, the arms hold; exiting\n",
                   start.trial + 1, run.end().c_str());
    } else {
      std::fprintf(stderr, "slb-lab: trial %d ended (%s%s): the belt stopped\n", start.trial + 1,
                   run.end().c_str(), c_.stop == "none" ? "" : (", stop rule " + c_.stop).c_str());
    }
    if (h_.events.nonce == start.nonce) {  // not when the runner's next trial_start ended it
      h_.events.ended = true;
      h_.stamp.nonce = 0;
    }
    ++trials_;
  }

  LabProcessSummary Summary() const {
    LabProcessSummary s;
    s.seconds = c_.seconds;
    s.trials = trials_;
    s.mocap_frames = c_.mocap;
    s.plate_messages = c_.plate_msgs;
    s.arm_status_messages = c_.status_msgs;
    s.arm_commands_received = h_.arm_commands;
    s.arm_commands_rejected = h_.rejected;
    s.bad_events = h_.events.bad_events;
    s.refused = h_.events.refused;
    s.implausible_belt_commands = h_.implausible_belt;
    s.runner_silent_stops = c_.runner_silent_stops;
    s.silent_belt_stop_ms = c_.silent_belt_stop_ms;
    s.dropped_messages = subs_.dropped();
    s.datagrams = bus_.datagrams();
    s.auth = comm::ToJson(bus_.auth());
    s.clock = comm::ToJson(h_.clock, LocalBusClockUs());
    if (!clock_errors_us_.empty()) s.clock["test_error_us"] = TimingSummary::Of(clock_errors_us_).ToJson();
    s.overruns = c_.overruns;
    s.trial_setup_ms_max = c_.setup_ms_max;
    s.stop = c_.stop;
    s.stop_s = c_.stop_s;
    s.signal_in_trial = c_.signal_in_trial;
    s.mean_com_sup_model_m = c_.n ? c_.com_sup_model / static_cast<double>(c_.n) : 0.0;
    s.mean_com_sup_physics_m = c_.n ? c_.com_sup_phys / static_cast<double>(c_.n) : 0.0;
    s.realtime = realtime_.empty();
    s.kortex_arms = rack_ != nullptr;
    if (rack_) s.kortex_endpoints = RackSummary(*rack_);
    return s;
  }

  const LabProcessOptions o_;
  const std::filesystem::path data_dir_;
  const sim::LabResources res_;
  const std::unique_ptr<KortexArmRack> rack_;
  comm::Bus bus_;
  Inbox h_;
  comm::Subscriptions subs_;
  Counters c_;
  long trials_{0};
  std::string realtime_;  // why SCHED_FIFO was not granted ("" = granted)
  std::vector<float> clock_errors_us_;  // tests with a clock skew: |estimate − truth| per answer
};

}  // namespace

LabProcessSummary RunLabProcess(const LabProcessOptions& o) {
  if (o.bus.test_clock_offset_us != 0 || o.bus.test_clock_drift_ppm != 0) {
    SetBusClockSkewForTest(o.bus.test_clock_offset_us, o.bus.test_clock_drift_ppm);
  }
  return LabProcess(o).Run();
}

nlohmann::json LabProcessSummary::ToJson() const {
  nlohmann::json j{{"seconds", seconds},
                   {"trials", trials},
                   {"mocap_frames", mocap_frames},
                   {"plate_messages", plate_messages},
                   {"arm_status_messages", arm_status_messages},
                   {"arm_commands_received", arm_commands_received},
                   {"arm_commands_rejected", arm_commands_rejected},
                   {"bad_events", bad_events},
                   {"refused", comm::ToJson(refused)},
                   {"implausible_belt_commands", implausible_belt_commands},
                   {"runner_silent_stops", runner_silent_stops},
                   {"silent_belt_stop_ms", silent_belt_stop_ms},
                   {"dropped_messages", dropped_messages},
                   {"datagrams", comm::ToJson(datagrams)},
                   {"auth", auth},
                   {"clock", clock},
                   {"overruns", overruns},
                   {"trial_setup_ms_max", trial_setup_ms_max},
                   {"stop", stop},
                   {"stop_s", stop_s},
                   {"mean_com_sup_model_m", mean_com_sup_model_m},
                   {"mean_com_sup_physics_m", mean_com_sup_physics_m},
                   {"realtime", realtime},
                   {"arms", ArmBackendName(kortex_arms ? ArmBackend::kKortex : ArmBackend::kSim)}};
  if (kortex_arms) {
    nlohmann::json arms = nlohmann::json::array();
    for (const KortexEndpointSummary& e : kortex_endpoints) {
      arms.push_back({{"address", e.address},
                      {"refreshes", e.refreshes},
                      {"feedbacks", e.feedbacks},
                      {"error_frames", e.error_frames},
                      {"dropped", e.dropped},
                      {"faults", e.faults},
                      {"sessions_opened", e.sessions_opened},
                      {"arm_state", e.arm_state}});
    }
    j["kortex_arms"] = arms;
  }
  return j;
}

}  // namespace slb::lab
