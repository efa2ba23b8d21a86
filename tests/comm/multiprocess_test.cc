// The real processes over LCM: slb-lab and slb-controller on private URLs, a short frontal bow.
// One lab runs Comp with the controller, another (on its own URL) NoComp with the arms held.
// Checks: motion capture reaches the controller at ~100 Hz and arm status at ~1 kHz per arm, the
// controller counts its overruns and drives the arms, and the arms held give a larger CoM-SUP.
// A second run freezes the lab process (SIGSTOP, the publisher stopped) for 300 ms: the controller
// holds on its watchdogs and, once the lab has caught up with the wall clock, drives the arms again.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "slb_lcm/mocap_frame_t.hpp"
#include "slb_lcm/trial_event_t.hpp"

#include "tests/support/lab_key_env.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace {

// Every process this test starts signs and verifies with a fresh lab key (SLB_LAB_KEY).
const slb::testing::LabKeyForTests kLabKey;


const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

// The type hashes LCM puts in front of every message (the first 8 bytes of an encoding).
std::int64_t HashOf(const std::vector<std::uint8_t>& encoded) {
  std::int64_t h = 0;
  for (int i = 0; i < 8; ++i) h = (h << 8) | encoded[static_cast<std::size_t>(i)];
  return h;
}
template <typename Msg>
std::int64_t TypeHash() {
  Msg m{};
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return HashOf(b);
}
std::int64_t slb_lcm_hash_of_trial_event() { return TypeHash<slb_lcm::trial_event_t>(); }
std::int64_t slb_lcm_hash_of_mocap_frame() { return TypeHash<slb_lcm::mocap_frame_t>(); }

using slb::testing::Spawn;

nlohmann::json WaitJson(pid_t pid, const std::string& file) {
  EXPECT_TRUE(slb::testing::WaitSucceeded(pid)) << file;
  return slb::testing::ReadSummaryJson(file);
}

std::string PrivateUrl(int offset) {
  const int port = 7000 + static_cast<int>(getpid() % 1000) * 2 + offset;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

TEST(MultiProcess, LabAndControllerOverLcm) {
  const std::string url_comp = PrivateUrl(0);
  const std::string url_held = PrivateUrl(1);
  const slb::testutil::TempDir tmp;  // unique: other checkouts may run these tests at the same time
  const std::string dir = tmp.File("");
  const pid_t ctl = Spawn({kApps + "slb-controller/slb-controller", "--lcm-url", url_comp, "--duration", "6.5",
                           "--summary-json"},
                          dir + "ctl.json");
  usleep(300000);
  const pid_t lab = Spawn({kApps + "slb-lab/slb-lab", "--lcm-url", url_comp, "--duration", "6", "--condition", "Comp",
                           "--start-belt", "0.04", "--summary-json"},
                          dir + "lab_comp.json");
  const pid_t held = Spawn({kApps + "slb-lab/slb-lab", "--lcm-url", url_held, "--duration", "6", "--condition",
                            "NoComp", "--start-belt", "0.04", "--summary-json"},
                           dir + "lab_held.json");
  const nlohmann::json lab_comp = WaitJson(lab, dir + "lab_comp.json");
  const nlohmann::json lab_held = WaitJson(held, dir + "lab_held.json");
  const nlohmann::json c = WaitJson(ctl, dir + "ctl.json");
  std::printf("controller: %s\nlab (Comp): %s\nlab (NoComp): %s\n", c.dump().c_str(), lab_comp.dump().c_str(),
              lab_held.dump().c_str());

  EXPECT_NEAR(c["mocap_hz"].get<double>(), 100.0, 15.0);
  EXPECT_NEAR(c["arm_status_hz_per_arm"].get<double>(), 1000.0, 150.0);
  EXPECT_TRUE(c.contains("overruns"));
  EXPECT_GT(c["active_steps"].get<long>(), 3000);
  EXPECT_GT(lab_comp["arm_commands_received"].get<long>(), 6000);
  EXPECT_EQ(lab_comp["arm_commands_rejected"].get<long>(), 0);
  EXPECT_LT(lab_comp["mean_com_sup_model_m"].get<double>(), lab_held["mean_com_sup_model_m"].get<double>());
}

TEST(MultiProcess, ControllerHoldsWhileTheLabIsFrozenAndResumesAfter) {
  const std::string url = PrivateUrl(0);
  const slb::testutil::TempDir tmp;  // unique: other checkouts may run these tests at the same time
  const std::string dir = tmp.File("");
  const pid_t ctl = Spawn({kApps + "slb-controller/slb-controller", "--lcm-url", url, "--duration", "6.5",
                           "--summary-json"},
                          dir + "ctl_freeze.json");
  usleep(300000);
  // The lab outlives the controller, so every hold the controller counts is from the freeze (and
  // the first few steps before the estimator has seen the whole body).
  const pid_t lab = Spawn({kApps + "slb-lab/slb-lab", "--lcm-url", url, "--duration", "7", "--condition", "Comp",
                           "--start-belt", "0.04", "--summary-json"},
                          dir + "lab_freeze.json");
  usleep(2500000);
  kill(lab, SIGSTOP);
  usleep(300000);
  kill(lab, SIGCONT);
  const nlohmann::json l = WaitJson(lab, dir + "lab_freeze.json");
  const nlohmann::json c = WaitJson(ctl, dir + "ctl_freeze.json");
  std::printf("controller: %s\nlab: %s\n", c.dump().c_str(), l.dump().c_str());

  // 300 ms without any message: arm feedback is stale after 10 ms, motion capture after 100 ms.
  EXPECT_GE(c["hold_reasons"]["arm_stale"].get<long>(), 250);
  EXPECT_LE(c["hold_reasons"]["arm_stale"].get<long>(), 600);
  EXPECT_GE(c["hold_reasons"]["mocap_stale"].get<long>(), 150);
  EXPECT_LE(c["hold_reasons"]["mocap_stale"].get<long>(), 500);
  EXPECT_EQ(c["hold_reasons"]["qp_failed"].get<long>(), 0);
  // The lab simulated every millisecond (it caught up rather than skipping) and the controller
  // drove the arms again afterwards.
  EXPECT_GE(l["overruns"].get<long>(), 1);
  EXPECT_DOUBLE_EQ(l["seconds"].get<double>(), 7.0);
  EXPECT_GT(c["active_steps"].get<long>(), 3000);
  EXPECT_GT(l["arm_commands_received"].get<long>(), 6000);
}

// Packets that killed both processes (issue 9): a trial event whose kind has length 0 and
// a motion-capture frame with num_markers = -1, with truncated and garbage packets on every
// channel the processes subscribe to. Both keep running, count what they refused (with the lab key:
// as unsigned, by channel) and finish the trial normally.
TEST(MultiProcess, HostilePacketsAreDroppedNotFatal) {
  const std::string url = PrivateUrl(0);
  const slb::testutil::TempDir tmp;  // unique: other checkouts may run these tests at the same time
  const std::string dir = tmp.File("");
  const pid_t ctl = Spawn({kApps + "slb-controller/slb-controller", "--lcm-url", url, "--duration", "3.5",
                           "--summary-json"},
                          dir + "ctl_hostile.json");
  const pid_t lab = Spawn({kApps + "slb-lab/slb-lab", "--lcm-url", url, "--duration", "3", "--condition", "Comp",
                           "--start-belt", "0.04", "--summary-json"},
                          dir + "lab_hostile.json");
  usleep(1000000);
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  // Hash of trial_event_t, utime, trial, sender, session, nonce, seq, kind length 0, one byte:
  // lcm-gen's decoder throws (31 bytes before the trust fields).
  std::vector<std::uint8_t> event(8 + 8 + 4 + 1 + 24 + 4 + 1, 0);
  const std::int64_t hash = slb_lcm_hash_of_trial_event();
  for (int i = 0; i < 8; ++i) event[i] = static_cast<std::uint8_t>(hash >> (56 - 8 * i));
  std::vector<std::uint8_t> mocap(8 + 8 + 8 + 2, 0);
  const std::int64_t mhash = slb_lcm_hash_of_mocap_frame();
  for (int i = 0; i < 8; ++i) mocap[i] = static_cast<std::uint8_t>(mhash >> (56 - 8 * i));
  mocap[24] = 0xff;  // num_markers = -1
  mocap[25] = 0xff;
  const std::uint8_t junk[5] = {0xde, 0xad, 0xbe, 0xef, 0x00};
  int sent = 0;
  for (int round = 0; round < 20; ++round) {
    bus.publish("SLB_TRIAL_EVENT", event.data(), static_cast<unsigned>(event.size()));
    bus.publish("SLB_MOCAP", mocap.data(), static_cast<unsigned>(mocap.size()));
    for (const char* ch : {"SLB_ARM_STATUS", "SLB_ARM_COMMAND", "SLB_TREADMILL_COMMAND", "SLB_TRIAL_EVENT"}) {
      bus.publish(ch, junk, sizeof(junk));
    }
    sent += 6;
    usleep(20000);
  }
  const nlohmann::json l = WaitJson(lab, dir + "lab_hostile.json");
  const nlohmann::json c = WaitJson(ctl, dir + "ctl_hostile.json");
  std::printf("hostile packets sent: %d\ncontroller: %s\nlab: %s\n", sent, c.dump().c_str(), l.dump().c_str());
  // The processes hold the lab key and the packets carry no MAC: each is refused as unsigned
  // before a byte of it is decoded. The controller subscribes to events, mocap and arm status:
  // 20 x (event + mocap + 2 junk); the lab to events, arm and treadmill commands: 20 x (event + 3 junk).
  EXPECT_EQ(c["auth"]["refused"].get<long>(), 80) << c["auth"];
  EXPECT_EQ(l["auth"]["refused"].get<long>(), 80) << l["auth"];
  EXPECT_EQ(c["auth"]["refused_by_channel"]["SLB_TRIAL_EVENT"]["unsigned"].get<long>(), 40);
  EXPECT_EQ(c["auth"]["refused_by_channel"]["SLB_MOCAP"]["unsigned"].get<long>(), 20);
  EXPECT_EQ(l["auth"]["refused_by_channel"]["SLB_TREADMILL_COMMAND"]["unsigned"].get<long>(), 20);
  EXPECT_EQ(c["dropped_messages"].get<long>(), 0);  // none reached a decoder
  EXPECT_EQ(l["dropped_messages"].get<long>(), 0);
  EXPECT_DOUBLE_EQ(l["seconds"].get<double>(), 3.0);
  EXPECT_GT(c["active_steps"].get<long>(), 1000) << "the controller kept driving the arms";
}

}  // namespace
