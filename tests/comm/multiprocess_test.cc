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

#include "tests/subprocess.h"

namespace {

const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

using slb::testing::Spawn;

nlohmann::json WaitJson(pid_t pid, const std::string& file) {
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << file;
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

std::string PrivateUrl(int offset) {
  const int port = 7000 + static_cast<int>(getpid() % 1000) * 2 + offset;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

TEST(MultiProcess, LabAndControllerOverLcm) {
  const std::string url_comp = PrivateUrl(0);
  const std::string url_held = PrivateUrl(1);
  const std::string dir = testing::TempDir();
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
  const std::string dir = testing::TempDir();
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

}  // namespace
