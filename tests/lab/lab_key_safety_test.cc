// What a process on the bus can do without the lab key (issue 23), with the real processes over
// LCM (SERIAL: timing). Each scenario runs twice: without a key (--insecure-no-lab-key: the
// finding, as the bus was before the key) and with one (--lab-key: refused and counted per channel
// and reason in the process's summary). The attacker holds no key; it reads the bus (LCM's types
// still decode with the MAC's trailer behind them), so it knows the session and trial nonces and
// the sequence numbers, and it can replay what it captured byte for byte.
//   - the rogue trial: a trial_start of its own session to an idle lab;
//   - the absent controller: arm commands to a lab whose controller is not running;
//   - the spoofed motion capture: plausible frames to a controller;
//   - the re-stamped heartbeat: runner_alive with the sniffed nonces after the runner fell silent.
// With the key, captured signed messages replayed are refused too (replayed).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comm/bus.h"
#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/clock_exchange.h"
#include "comm/lab_key.h"
#include "comm/translate.h"
#include "comm/trial_wire.h"
#include "model/backpack.h"
#include "model/marker_set.h"
#include "model/study.h"
#include "slb_lcm/arm_command_t.hpp"
#include "slb_lcm/mocap_frame_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
#include "tests/lab/standing_frame.h"
#include "tests/support/lcm_test_bus.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb {
namespace {

using slb::testing::AppsDir;
using slb::testing::NowUs;
using slb::testing::RawListener;
using slb::testing::Spawn;

long Refused(const nlohmann::json& summary, const char* channel, const char* reason) {
  const nlohmann::json by =
      summary.value("auth", nlohmann::json::object()).value("refused_by_channel", nlohmann::json::object());
  return by.value(channel, nlohmann::json::object()).value(reason, 0L);
}

// One scenario's lab: the key (or none), the private URL, the attacker's raw LCM (what it hears,
// what it sends) and the key holder's own bus (the runner's or the lab's part played by the test).
class LabKeySafety : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    keyed_ = GetParam();
    url_ = testing::SafetyUrl(13000, 0);
    key_file_ = dir_.File("lab.key");
    comm::WriteNewLabKey(key_file_);
    if (keyed_) key_ = comm::ReadLabKey(key_file_);
    own_ = std::make_unique<comm::Bus>(url_, key_);
    attacker_ = std::make_unique<lcm::LCM>(url_);
    ASSERT_TRUE(attacker_->good());
    listen_ = std::make_unique<RawListener>(attacker_.get());
    // The test plays the runner: it answers the processes' clock requests (comm/clock_exchange.h),
    // signed when it holds the key, so they know their clock and take trials.
    listen_->On(comm::kClockChannel, [this](const lcm::ReceiveBuffer& rb, std::int64_t arrival) {
      slb_lcm::clock_sync_t request, answer;
      if (request.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (comm::ClockAnswerTo(request, arrival, NowUs(), &answer)) own_->Publish(comm::kClockChannel, answer);
    });
  }
  void TearDown() override {
    // A test that stopped early leaves none of its processes behind: each child still running
    // (waitpid: 0, so not reaped and ours) is killed and reaped.
    for (const pid_t pid : started_) {
      if (waitpid(pid, nullptr, WNOHANG) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
  }
  std::vector<std::string> KeyArgs() const {
    return keyed_ ? std::vector<std::string>{"--lab-key", key_file_}
                  : std::vector<std::string>{"--insecure-no-lab-key"};
  }
  pid_t Start(std::vector<std::string> argv, const std::string& out) {
    for (const std::string& a : KeyArgs()) argv.push_back(a);
    argv.push_back("--lcm-url");
    argv.push_back(url_);
    argv.push_back("--summary-json");
    const pid_t pid = Spawn(argv, dir_.File(out));
    started_.push_back(pid);
    return pid;
  }
  nlohmann::json Stop(pid_t pid, const std::string& out) {
    kill(pid, SIGTERM);
    // 0 between trials; 128 + 15 when the signal ended a running trial (the process held and said so).
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, 0), pid) << out;
    EXPECT_TRUE(WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 128 + SIGTERM))
        << out << ": status " << status;
    const nlohmann::json j = slb::testing::ReadSummaryJson(dir_.File(out));
    std::printf("%s %s: auth %s\n", keyed_ ? "with the key" : "without a key", out.c_str(),
                j.value("auth", nlohmann::json()).dump().c_str());
    return j;
  }
  // Handles the attacker's LCM for `ms`, `each` called every `period_ms`.
  void Run(int ms, int period_ms = 10, const std::function<void()>& each = nullptr) {
    const std::int64_t until = NowUs() + ms * 1000LL;
    std::int64_t last = 0;
    while (NowUs() < until) {
      if (each && NowUs() - last >= period_ms * 1000LL) {
        each();
        last = NowUs();
      }
      listen_->Pump(1);
    }
  }
  comm::TrialStart NoCompTrial(comm::Stamp* stamp) const {
    comm::TrialStart start;
    start.task = model::Task::kFrontalBow;
    start.condition = model::Condition::kNoComp;
    start.participant = "P01";
    start.height_m = 1.74;
    start.mass_kg = 73.7;
    start.max_duration_s = 20;
    start.session = stamp->session;
    start.nonce = stamp->nonce;
    return start;
  }
  // The lab's events, as anyone on the bus reads them.
  void WatchLab() {
    listen_->On(comm::kTrialEventChannel, [this](const lcm::ReceiveBuffer& rb, std::int64_t arrival) {
      slb_lcm::trial_event_t m{};
      if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (m.sender == static_cast<std::int8_t>(comm::Sender::kRunner)) {
        captured_.emplace_back(static_cast<const std::uint8_t*>(rb.data),
                               static_cast<const std::uint8_t*>(rb.data) + rb.data_size);
        if (m.seq > sniffed_.seq) sniffed_ = comm::Stamp{m.session, m.nonce, m.seq};  // the newest seen
        return;
      }
      if (m.sender != static_cast<std::int8_t>(comm::Sender::kLab)) return;
      if (m.kind == comm::kEventLabReady) ready_nonces_.push_back(m.nonce);
      if (m.kind == comm::kEventFault && fault_us_ == 0) fault_us_ = arrival;
    });
  }
  bool Ready(std::int64_t nonce) const {
    return std::find(ready_nonces_.begin(), ready_nonces_.end(), nonce) != ready_nonces_.end();
  }
  void Replay(const std::vector<std::uint8_t>& bytes, const char* channel) {
    attacker_->publish(channel, bytes.data(), static_cast<unsigned>(bytes.size()));
  }

  testutil::TempDir dir_;
  bool keyed_{false};
  std::string url_, key_file_;
  std::optional<comm::LabKey> key_;
  std::unique_ptr<comm::Bus> own_;
  std::unique_ptr<lcm::LCM> attacker_;
  std::unique_ptr<RawListener> listen_;
  std::vector<std::vector<std::uint8_t>> captured_;  // the runner's trial events, as sent
  comm::Stamp sniffed_;
  std::vector<std::int64_t> ready_nonces_;
  std::int64_t fault_us_{0};
  std::vector<pid_t> started_;
};

// The rogue trial: a trial_start of the attacker's own session to the idle lab.
TEST_P(LabKeySafety, ARogueTrialStartIsRefusedWithTheKey) {
  WatchLab();
  const pid_t lab = Start({AppsDir() + "slb-lab/slb-lab", "--session", "--duration", "0"}, "lab_rogue.json");
  Run(700);
  comm::Stamp rogue{comm::NewNonce(), comm::NewNonce(), 0};
  const slb_lcm::trial_event_t start = comm::ToMessage(NowUs(), NoCompTrial(&rogue), &rogue);
  attacker_->publish(comm::kTrialEventChannel, &start);
  Run(1000);
  const bool rogue_taken = Ready(rogue.nonce);
  // With the key: the runner's own (signed) trial starts and ends; its trial_start, replayed
  // byte for byte once the trial is over, is refused.
  comm::Stamp runner{comm::NewNonce(), comm::NewNonce(), 0};
  if (keyed_) {
    captured_.clear();  // the rogue's own trial_start
    own_->Publish(comm::kTrialEventChannel, comm::ToMessage(NowUs(), NoCompTrial(&runner), &runner));
    Run(1000, 20, [&] {
      own_->Publish(comm::kTrialEventChannel,
                    comm::MakeEvent(NowUs(), 0, comm::kEventRunnerAlive, "", comm::Sender::kRunner, &runner));
    });
    ASSERT_TRUE(Ready(runner.nonce)) << "the key holder's trial did not start";
    own_->Publish(comm::kTrialEventChannel, comm::MakeEvent(NowUs(), 0, comm::kEventTrialEnd, "time_limit",
                                                            comm::Sender::kRunner, &runner));
    Run(600);
    ready_nonces_.clear();
    ASSERT_FALSE(captured_.empty());
    Replay(captured_.front(), comm::kTrialEventChannel);  // the signed trial_start
    Run(1000);
    EXPECT_FALSE(Ready(runner.nonce)) << "the replayed trial_start started a trial";
  }
  const nlohmann::json s = Stop(lab, "lab_rogue.json");
  if (!keyed_) {
    EXPECT_TRUE(rogue_taken)
        << "expected without a key: the lab takes a trial_start from anyone between trials";
    return;
  }
  EXPECT_FALSE(rogue_taken) << "the rogue trial started";
  EXPECT_EQ(s.value("trials", -1L), 1) << "only the key holder's trial";
  EXPECT_GE(Refused(s, comm::kTrialEventChannel, "unsigned"), 1);
  EXPECT_GE(Refused(s, comm::kTrialEventChannel, "replayed"), 1);
}

// The absent controller: the attacker commands the arms of a lab whose controller is not running
// (one-trial mode, which takes unstamped commands: the nonces are no obstacle to a sniffer).
TEST_P(LabKeySafety, ArmCommandsFromAnyoneButAKeyHolderAreRefused) {
  const pid_t lab =
      Start({AppsDir() + "slb-lab/slb-lab", "--duration", "2.5", "--condition", "Comp"}, "lab_arms.json");
  // From the lab's first arm status (a loaded machine starts it late): its arms listen from then.
  bool arms_up = false;
  listen_->On(comm::kArmStatusChannel, [&arms_up](const lcm::ReceiveBuffer&, std::int64_t) { arms_up = true; });
  for (int i = 0; i < 500 && !arms_up; ++i) Run(10);
  ASSERT_TRUE(arms_up) << "the lab published no arm status within 5 s";
  long sent = 0;
  Run(1200, 2, [&] {
    for (int arm = 0; arm < 2; ++arm) {
      drivers::ArmCommand c;
      c.utime_us = NowUs();
      const slb_lcm::arm_command_t m = comm::ToMessage(arm, c, false);
      attacker_->publish(comm::kArmCommandChannel, &m);
      ++sent;
    }
  });
  EXPECT_TRUE(slb::testing::WaitSucceeded(lab));
  const nlohmann::json s = slb::testing::ReadSummaryJson(dir_.File("lab_arms.json"));
  std::printf("%s: %ld arm commands sent, %ld taken, auth %s\n", keyed_ ? "with the key" : "without a key",
              sent, s.value("arm_commands_received", -1L), s.value("auth", nlohmann::json()).dump().c_str());
  if (!keyed_) {
    EXPECT_GT(s.value("arm_commands_received", 0L), sent / 2) << "expected without a key: the arms take them (summary " << s.dump() << ")";
    return;
  }
  EXPECT_EQ(s.value("arm_commands_received", -1L), 0) << "an arm command without the key was taken";
  EXPECT_GE(Refused(s, comm::kArmCommandChannel, "unsigned"), sent / 2);
}

// The spoofed motion capture: plausible frames of a standing participant to the controller; with
// the key, the key holder's frames are taken and, replayed, refused.
TEST_P(LabKeySafety, MotionCaptureFromAnyoneButAKeyHolderIsRefused) {
  const model::MarkerSet markers =
      model::LoadMarkerSet(std::string(SLB_TEST_DATA_DIR) + "/markersets/muve.toml");
  const model::BackpackModel backpack =
      model::LoadBackpack(std::string(SLB_TEST_DATA_DIR) + "/backpack.toml");
  std::vector<std::vector<std::uint8_t>> captured;
  listen_->On(comm::kMocapChannel, [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    const auto* p = static_cast<const std::uint8_t*>(rb.data);
    captured.emplace_back(p, p + rb.data_size);
  });
  const pid_t ctl =
      Start({AppsDir() + "slb-controller/slb-controller", "--duration", "3.5"}, "ctl_mocap.json");
  Run(700);
  const auto frame = [&] {
    model::MarkerFrame f = lab::testing::StandingFrame(markers, backpack, model::Vec3(0, 0, 0.95), 0.05);
    f.utime_us = NowUs();
    return comm::ToMessage(f, markers);
  };
  long spoofed = 0, own = 0;
  Run(1000, 10, [&] {
    const slb_lcm::mocap_frame_t m = frame();
    attacker_->publish(comm::kMocapChannel, &m);
    ++spoofed;
  });
  captured.clear();
  if (keyed_) {
    Run(500, 10, [&] {
      own_->Publish(comm::kMocapChannel, frame());
      ++own;
    });
    Run(50);
    const std::vector<std::vector<std::uint8_t>> replay = captured;
    for (const auto& bytes : replay) {
      Replay(bytes, comm::kMocapChannel);
      usleep(2000);
    }
    Run(200);
  }
  EXPECT_TRUE(slb::testing::WaitSucceeded(ctl));
  const nlohmann::json s = slb::testing::ReadSummaryJson(dir_.File("ctl_mocap.json"));
  std::printf("%s: %ld spoofed frames, %ld own; the controller took %ld; auth %s\n",
              keyed_ ? "with the key" : "without a key", spoofed, own, s.value("mocap_frames", -1L),
              s.value("auth", nlohmann::json()).dump().c_str());
  if (!keyed_) {
    EXPECT_GT(s.value("mocap_frames", 0L), spoofed / 2)
        << "expected without a key: spoofed frames are acted on";
    return;
  }
  EXPECT_GT(s.value("mocap_frames", 0L), own / 2) << "the key holder's frames were not taken";
  EXPECT_LE(s.value("mocap_frames", 0L), own) << "a spoofed or replayed frame was taken";
  EXPECT_GE(Refused(s, comm::kMocapChannel, "unsigned"), spoofed / 2);
  EXPECT_GE(Refused(s, comm::kMocapChannel, "replayed"), own / 2);
}

// The re-stamped heartbeat: the runner (the test, a key holder) starts a trial and falls silent;
// the attacker beats for it with the nonces and a sequence number read off the bus, and replays
// the runner's captured heartbeats.
TEST_P(LabKeySafety, ARestampedHeartbeatDoesNotKeepADeadRunnerAlive) {
  WatchLab();
  const pid_t lab = Start({AppsDir() + "slb-lab/slb-lab", "--session", "--duration", "0"}, "lab_beat.json");
  Run(700);
  comm::Stamp runner{comm::NewNonce(), comm::NewNonce(), 0};
  own_->Publish(comm::kTrialEventChannel, comm::ToMessage(NowUs(), NoCompTrial(&runner), &runner));
  Run(800, 20, [&] {
    own_->Publish(comm::kTrialEventChannel,
                  comm::MakeEvent(NowUs(), 0, comm::kEventRunnerAlive, "", comm::Sender::kRunner, &runner));
  });
  ASSERT_TRUE(Ready(runner.nonce)) << "the runner's trial did not start";
  const std::int64_t silent_from = NowUs();
  std::size_t replayed = 1;  // the runner's heartbeats (not its trial_start, which is captured first)
  Run(1500, 20, [&] {
    comm::Stamp forged = sniffed_;
    forged.seq += 1000;
    const slb_lcm::trial_event_t beat =
        comm::MakeEvent(NowUs(), 0, comm::kEventRunnerAlive, "", comm::Sender::kRunner, &forged);
    attacker_->publish(comm::kTrialEventChannel, &beat);
    if (replayed < captured_.size()) Replay(captured_[replayed++], comm::kTrialEventChannel);
  });
  const nlohmann::json s = Stop(lab, "lab_beat.json");
  const double stop_ms = fault_us_ != 0 ? (fault_us_ - silent_from) * 1e-3 : -1;
  std::printf("%s: the lab's stop %.1f ms after the runner's last beat; runner-silent stops %ld\n",
              keyed_ ? "with the key" : "without a key", stop_ms, s.value("runner_silent_stops", -1L));
  if (!keyed_) {
    EXPECT_EQ(s.value("runner_silent_stops", -1L), 0)
        << "expected without a key: the forged beat keeps it alive";
    return;
  }
  EXPECT_EQ(s.value("runner_silent_stops", -1L), 1);
  ASSERT_NE(fault_us_, 0) << "the lab did not stop the belt when the runner fell silent";
  EXPECT_LE(stop_ms, 200.0 + comm::kRunnerAlivePeriodUs * 1e-3);
  EXPECT_GE(Refused(s, comm::kTrialEventChannel, "unsigned"), 30);
  EXPECT_GE(Refused(s, comm::kTrialEventChannel, "replayed"), 10);
}

INSTANTIATE_TEST_SUITE_P(KeyOrNot, LabKeySafety, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? "WithTheLabKey" : "WithoutAKey";
                         });

}  // namespace
}  // namespace slb
