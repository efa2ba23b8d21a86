// Issue 9 with the real processes over LCM (SERIAL: timing). Each test reproduces a finding:
//   - the controller forwarded finite-but-absurd feedback into published commands outside the
//     joint limits (q up to 1e308): here arm status with J2 = 1e300 rad;
//   - after kill -9 of the controller the lab's arms must brake on stale commands and stop within
//     v^2 / (2 a) + (stale timeout + one cycle) x v of where they were;
//   - anyone on the group commanded the lab: spoofed belt commands, trial ends and heartbeats from
//     a process that does not know the trial's nonces, a replay, and what a sniffer still can do
//     (drive the belt within the plausible band, and lock the runner's belt commands out);
//     and the runner's silence stops the belt within 200 ms even while a spoofer "beats" for it.
// SLB_TEST_APPS_DIR=<old build>/apps runs the first two against an older build (lcm_test_bus.h).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "comm/bus_trust.h"
#include "comm/clock_exchange.h"
#include "comm/trial_wire.h"
#include "model/backpack.h"
#include "model/study.h"
#include "slb_lcm/arm_status_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
#include "tests/support/lab_key_env.h"
#include "tests/support/lcm_test_bus.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb {
namespace {

// The unauthenticated bus (no lab key: SLB_INSECURE_NO_LAB_KEY=1): what this test measures lies
// behind the MAC (tests/lab/lab_key_safety_test.cc measures the key).
const slb::testing::WithoutLabKey kWithoutLabKey;


using slb::testing::AppsDir;
using slb::testing::DoubleAt;
using slb::testing::NowUs;
using slb::testing::RawListener;
using slb::testing::Spawn;

nlohmann::json WaitJson(pid_t pid, const std::string& file) {
  EXPECT_TRUE(slb::testing::WaitSucceeded(pid)) << file;
  return slb::testing::ReadSummaryJson(file);
}
long Count(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<long>() : -1;
}

model::BackpackModel Backpack() { return model::LoadBackpack(std::string(SLB_TEST_DATA_DIR) + "/backpack.toml"); }

// arm_command_t: hash 8, utime 8, arm 2, then position[7] at byte 18 (unchanged by the trust fields).
constexpr std::size_t kCommandPosition = 18;
constexpr std::size_t kCommandHold = 18 + 3 * 56;

// The lab and the controller run a Comp trial; from 1.5 s a spoofer adds arm status for arm 0 with
// J2 at 1e300 rad (finite), twice per millisecond, for 0.6 s.
TEST(Safety, ControllerNeverCommandsFromAbsurdFeedback) {
  const std::string url = testing::SafetyUrl(11000, 0);
  const slb::testutil::TempDir tmp;  // unique: other checkouts may run these tests at the same time
  const std::string dir = tmp.File("");
  const model::BackpackModel backpack = Backpack();
  const pid_t ctl = Spawn({AppsDir() + "slb-controller/slb-controller", "--lcm-url", url, "--duration", "3.5",
                           "--summary-json"},
                          dir + "ctl_absurd.json");
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--lcm-url", url, "--duration", "3", "--condition", "Comp",
                           "--start-belt", "0.04", "--summary-json"},
                          dir + "lab_absurd.json");
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  RawListener listen(&bus);
  long commands = 0, absurd = 0;
  double max_q = 0;
  listen.On("SLB_ARM_COMMAND", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    if (rb.data_size < kCommandHold + 1) return;
    ++commands;
    bool bad = false;
    for (int j = 0; j < 7; ++j) {
      const double q = DoubleAt(rb.data, kCommandPosition + 8 * static_cast<std::size_t>(j));
      if (!std::isfinite(q) || std::abs(q) > 10.0) bad = true;
      if (std::isfinite(q)) max_q = std::max(max_q, std::abs(q));
    }
    if (bad) ++absurd;
  });
  listen.Pump(1500);
  const std::int64_t t0 = NowUs();
  long garbage = 0;
  while (NowUs() - t0 < 600000) {
    slb_lcm::arm_status_t m{};
    m.utime = NowUs();
    m.arm = 0;
    m.frame_id = static_cast<std::int32_t>(garbage);
    for (int j = 0; j < 7; ++j) m.position[j] = backpack.arms[0].home_rad[static_cast<std::size_t>(j)];
    m.position[1] = 1e300;
    m.state = 2;
    bus.publish("SLB_ARM_STATUS", &m);
    ++garbage;
    listen.Pump(0);
    usleep(500);
  }
  listen.Pump(500);
  const nlohmann::json l = WaitJson(lab, dir + "lab_absurd.json");
  const nlohmann::json c = WaitJson(ctl, dir + "ctl_absurd.json");
  std::printf("absurd arm status sent: %ld; commands heard: %ld, outside +-10 rad: %ld (max |q| %.3g rad)\n"
              "controller: %s\n",
              garbage, commands, absurd, max_q, c.dump().c_str());
  EXPECT_GT(Count(c, "active_steps"), 200) << "the controller drove the arms before the garbage";
  EXPECT_EQ(absurd, 0) << "commands outside the joint limits were published (max |q| " << max_q << " rad)";
  EXPECT_GE(Count(c, "implausible_holds"), 1) << "the controller held on the implausible feedback";
  EXPECT_GT(Count(c, "implausible_feedback"), 0);
}

struct ArmSample {
  std::int64_t utime;
  int arm;
  double q[7], qd[7];
};

TEST(Safety, ControllerKillBrakesTheLabsArms) {
  const std::string url = testing::SafetyUrl(11000, 1);
  const slb::testutil::TempDir tmp;  // unique: other checkouts may run these tests at the same time
  const std::string dir = tmp.File("");
  const model::BackpackModel backpack = Backpack();
  const pid_t ctl = Spawn({AppsDir() + "slb-controller/slb-controller", "--lcm-url", url, "--duration", "8"},
                          dir + "ctl_kill.json");
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--lcm-url", url, "--duration", "6", "--condition", "Comp",
                           "--start-belt", "0.04", "--summary-json"},
                          dir + "lab_kill.json");
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  RawListener listen(&bus);
  std::vector<ArmSample> samples;
  samples.reserve(20000);
  double speed = 0;  // the largest |qd| of the last status
  listen.On("SLB_ARM_STATUS", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    slb_lcm::arm_status_t m{};
    if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
    ArmSample s{m.utime, m.arm, {}, {}};
    speed = 0;
    for (int j = 0; j < 7; ++j) {
      s.q[j] = m.position[j];
      s.qd[j] = m.velocity[j];
      speed = std::max(speed, std::abs(s.qd[j]));
    }
    samples.push_back(s);
  });
  // Kill while the arms move (after 1.5 s, at the first status above 0.05 rad/s, else at 4 s).
  const std::int64_t start = NowUs();
  while (NowUs() - start < 4000000) {
    listen.Pump(1);
    if (NowUs() - start > 1500000 && speed > 0.05) break;
  }
  kill(ctl, SIGKILL);
  const std::int64_t t_kill = NowUs();
  int status = 0;
  waitpid(ctl, &status, 0);
  listen.Pump(900);
  const nlohmann::json l = WaitJson(lab, dir + "lab_kill.json");
  ASSERT_GT(Count(l, "arm_commands_received"), 500) << "the controller drove the arms before the kill";

  const double stale_s = 0.020, cycle_s = 0.001, jitter_s = 0.005;  // LimiterConfig::stale_after_s
  double worst_ratio = 0, fastest = 0;
  for (int a = 0; a < 2; ++a) {
    const model::ArmModel& arm = backpack.arms[static_cast<std::size_t>(a)];
    const ArmSample* at_kill = nullptr;
    const ArmSample* last = nullptr;
    for (const ArmSample& s : samples) {
      if (s.arm != a) continue;
      if (s.utime <= t_kill) at_kill = &s;
      last = &s;
    }
    ASSERT_NE(at_kill, nullptr);
    ASSERT_NE(last, nullptr);
    for (int j = 0; j < 7; ++j) {
      const double v0 = std::abs(at_kill->qd[j]);
      const double acc = arm.limits[static_cast<std::size_t>(j)].acceleration_radps2;
      const double t_coast = stale_s + cycle_s + jitter_s;
      const double bound = v0 * t_coast + v0 * v0 / (2 * acc) + 2e-3;
      // Where the joint came to rest and when it stopped moving (|qd| < 1e-3 from then on).
      std::int64_t t_rest = at_kill->utime;
      for (const ArmSample& s : samples) {
        if (s.arm == a && s.utime > t_kill && std::abs(s.qd[j]) >= 1e-3) t_rest = s.utime;
      }
      const double d = std::abs(last->q[j] - at_kill->q[j]);
      const double stop_s = (t_rest - t_kill) * 1e-6;
      std::printf("arm %d J%d: v %.4f rad/s at the kill, travel %.5f rad (bound v^2/2a + v t %.5f), at rest after %.3f s\n",
                  a, j + 1, v0, d, bound, stop_s);
      EXPECT_LE(d, bound) << "arm " << a << " J" << j + 1;
      EXPECT_LE(stop_s, t_coast + v0 / acc + 0.05) << "arm " << a << " J" << j + 1;
      EXPECT_LT(std::abs(last->qd[j]), 1e-3) << "arm " << a << " J" << j + 1 << " still moves";
      worst_ratio = std::max(worst_ratio, d / bound);
      fastest = std::max(fastest, v0);
    }
  }
  std::printf("fastest joint at the kill %.4f rad/s; worst travel / bound %.3f\n", fastest, worst_ratio);
  EXPECT_GT(fastest, 0.01) << "the arms were moving when the controller died";
}

// The test plays the session runner (it knows the nonces) and the spoofers (they do not, or they
// sniffed them) against slb-lab --session.
class LabUnderSpoofing : public ::testing::Test {
 protected:
  void SetUp() override {
    url_ = testing::SafetyUrl(11000, 2);
    lab_ = Spawn({AppsDir() + "slb-lab/slb-lab", "--session", "--lcm-url", url_, "--duration", "0", "--summary-json"},
                 dir_ + "lab_spoof.json");
    bus_ = std::make_unique<lcm::LCM>(url_);
    listen_ = std::make_unique<RawListener>(bus_.get());
    listen_->On("SLB_TREADMILL_STATUS", [this](const lcm::ReceiveBuffer& rb, std::int64_t) {
      slb_lcm::treadmill_t m{};
      if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (m.nonce == runner_.nonce && m.nonce != 0) {
        belt_ = m.belt_speed;
        ++trial_status_;
        max_belt_ = std::max(max_belt_, std::abs(m.belt_speed));
      }
    });
    listen_->On("SLB_TRIAL_EVENT", [this](const lcm::ReceiveBuffer& rb, std::int64_t arrival) {
      slb_lcm::trial_event_t m{};
      if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (m.sender != static_cast<std::int8_t>(comm::Sender::kLab) || m.nonce != runner_.nonce) return;
      if (m.kind == comm::kEventLabReady) ready_ = true;
      if (m.kind == comm::kEventFault && fault_us_ == 0) {
        fault_us_ = arrival;
        fault_ = m.detail;
      }
    });
    // The test plays the runner: it answers the lab's clock requests (comm/clock_exchange.h), so the
    // lab knows its clock and takes the trial.
    listen_->On("SLB_CLOCK", [this](const lcm::ReceiveBuffer& rb, std::int64_t arrival) {
      slb_lcm::clock_sync_t request, answer;
      if (request.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (comm::ClockAnswerTo(request, arrival, NowUs(), &answer)) bus_->publish("SLB_CLOCK", &answer);
    });
    runner_.session = comm::NewNonce();
    listen_->Pump(700);
  }
  void TearDown() override {
    kill(lab_, SIGTERM);
    summary_ = WaitJson(lab_, dir_ + "lab_spoof.json");
    std::printf("lab: refused %s, implausible belt commands %ld, runner-silent stops %ld\n",
                summary_.value("refused", nlohmann::json::object()).dump().c_str(),
                Count(summary_, "implausible_belt_commands"), Count(summary_, "runner_silent_stops"));
    EXPECT_EQ(Count(summary_, "runner_silent_stops"), 1);
    EXPECT_GE(Count(summary_, "implausible_belt_commands"), 1);
  }
  // The runner's own messages.
  void Event(const char* kind) {
    const slb_lcm::trial_event_t e = comm::MakeEvent(NowUs(), 0, kind, "", comm::Sender::kRunner, &runner_);
    bus_->publish("SLB_TRIAL_EVENT", &e);
    last_valid_us_ = NowUs();
  }
  slb_lcm::treadmill_t Belt(double v, comm::Stamp* stamp) {
    slb_lcm::treadmill_t t{};
    t.utime = NowUs();
    t.belt_speed = v;
    stamp->Apply(&t);
    return t;
  }
  // Handles LCM for `ms`, the runner beating every 20 ms when `beat`, `each` called every 10 ms.
  void Run(int ms, bool beat, const std::function<void()>& each = nullptr) {
    const std::int64_t until = NowUs() + ms * 1000LL;
    std::int64_t last_beat = 0, last_each = 0;
    while (NowUs() < until) {
      if (beat && NowUs() - last_beat >= comm::kRunnerAlivePeriodUs) {
        Event(comm::kEventRunnerAlive);
        last_beat = NowUs();
      }
      if (each && NowUs() - last_each >= 10000) {
        each();
        last_each = NowUs();
      }
      listen_->Pump(1);
    }
  }

  slb::testutil::TempDir tmp_;  // unique: other checkouts may run these tests at the same time
  std::string dir_ = tmp_.File(""), url_;
  pid_t lab_{0};
  std::unique_ptr<lcm::LCM> bus_;
  std::unique_ptr<RawListener> listen_;
  comm::Stamp runner_;
  bool ready_{false};
  double belt_{0}, max_belt_{0};
  long trial_status_{0};
  std::int64_t fault_us_{0}, last_valid_us_{0};
  std::string fault_;
  nlohmann::json summary_;
};

TEST_F(LabUnderSpoofing, TakesOnlyTheRunningTrialsCommandsAndStopsTheBeltWhenTheRunnerFallsSilent) {
  comm::TrialStart start;
  start.task = model::Task::kFrontalBow;
  start.condition = model::Condition::kNoComp;
  start.participant = "P01";
  start.height_m = 1.74;
  start.mass_kg = 73.7;
  start.max_duration_s = 20;
  runner_.nonce = comm::NewNonce();
  start.session = runner_.session;
  start.nonce = runner_.nonce;
  const slb_lcm::trial_event_t announce = comm::ToMessage(NowUs(), start, &runner_);
  bus_->publish("SLB_TRIAL_EVENT", &announce);
  last_valid_us_ = NowUs();
  for (int i = 0; i < 300 && !ready_; ++i) Run(10, true);
  ASSERT_TRUE(ready_) << "no lab_ready for the trial";

  // 1. Spoofers without the nonces: belt commands unstamped and with made-up nonces, a trial_end
  //    and a trial_start of another session. The belt stays at rest and the trial goes on.
  comm::Stamp nobody, stranger{comm::NewNonce(), comm::NewNonce(), 1000000};
  Run(400, true, [&] {
    slb_lcm::treadmill_t a = Belt(-0.465, &nobody), b = Belt(-0.465, &stranger);
    bus_->publish("SLB_TREADMILL_COMMAND", &a);
    bus_->publish("SLB_TREADMILL_COMMAND", &b);
    const slb_lcm::trial_event_t end = comm::MakeEvent(NowUs(), 0, comm::kEventTrialEnd, "button_release",
                                                       comm::Sender::kRunner, &stranger);
    bus_->publish("SLB_TRIAL_EVENT", &end);
    comm::TrialStart other = start;
    other.session = stranger.session;
    other.nonce = stranger.nonce;
    const slb_lcm::trial_event_t hijack = comm::ToMessage(NowUs(), other, &stranger);
    bus_->publish("SLB_TRIAL_EVENT", &hijack);
  });
  const long status_before = trial_status_;
  Run(100, true);
  EXPECT_LT(max_belt_, 0.003) << "a spoofer without the nonce moved the belt";
  EXPECT_GT(trial_status_, status_before + 5) << "the spoofed trial_end / trial_start ended the trial";

  // 2. The runner's own belt command is taken.
  slb_lcm::treadmill_t on = Belt(-0.04, &runner_);
  bus_->publish("SLB_TREADMILL_COMMAND", &on);
  Run(600, true);
  EXPECT_NEAR(belt_, -0.04, 0.004) << "the runner's command was not taken";

  // 3. A replay (the runner's message, speed changed, same sequence number) is refused.
  Run(300, true, [&] {
    slb_lcm::treadmill_t replay = on;
    replay.belt_speed = -0.3;
    replay.utime = NowUs();
    bus_->publish("SLB_TREADMILL_COMMAND", &replay);
  });
  EXPECT_NEAR(belt_, -0.04, 0.004) << "a replayed command was taken";

  // 4. A sniffer (it read the session and the nonce off the bus) with a higher sequence number:
  //    taken within the plausible band (this is what isolation must prevent); 1e6 m/s is refused.
  comm::Stamp sniffer{runner_.session, runner_.nonce, runner_.seq + 1000};
  slb_lcm::treadmill_t absurd = Belt(-1e6, &sniffer), sniffed = Belt(-0.1, &sniffer);
  bus_->publish("SLB_TREADMILL_COMMAND", &absurd);
  bus_->publish("SLB_TREADMILL_COMMAND", &sniffed);
  Run(50, true);
  // ... and, its sequence number being ahead, the runner's own next command is refused.
  slb_lcm::treadmill_t back = Belt(-0.04, &runner_);
  bus_->publish("SLB_TREADMILL_COMMAND", &back);
  Run(400, true);
  const double sniffed_belt = belt_;
  EXPECT_LT(sniffed_belt, -0.06) << "expected: the sniffed nonce is not a key";
  EXPECT_GT(sniffed_belt, -0.11);

  // 5. The runner falls silent while a spoofer keeps "beating" with a made-up nonce: the lab stops
  //    the belt within 200 ms of the runner's last valid message.
  Run(0, false);
  const std::int64_t silent_from = last_valid_us_;
  Run(2000, false, [&] {
    const slb_lcm::trial_event_t beat =
        comm::MakeEvent(NowUs(), 0, comm::kEventRunnerAlive, "", comm::Sender::kRunner, &stranger);
    bus_->publish("SLB_TRIAL_EVENT", &beat);
  });
  ASSERT_NE(fault_us_, 0) << "the lab did not stop the belt when the runner fell silent";
  const double latency_ms = (fault_us_ - silent_from) * 1e-3;
  std::printf("lab's stop after the runner's last valid message: %.1f ms (%s)\n"
              "belt: %.3f m/s taken from a sniffer; %.4f m/s 2 s after the silence began\n",
              latency_ms, fault_.c_str(), sniffed_belt, belt_);
  EXPECT_LE(latency_ms, 200.0);
  EXPECT_GE(latency_ms, comm::kRunnerSilenceUs * 1e-3 - 5);
  EXPECT_NEAR(belt_, 0.0, 0.003) << "the belt did not come to rest";
}

}  // namespace
}  // namespace slb
