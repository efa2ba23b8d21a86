// `slb gen3 probe | hold | jog` against a virtual arm on loopback: the JSON keys, the counts of a
// hold, a 60 ms quiet arm bridged (the gap counted, no jump, servoing restored) and a longer one
// faulted, a probe that sends nothing that moves, a jog that moves one joint smoothly, stops on a
// key and refuses a target past the limits, and bad input with clear errors.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "gen3/kortex/angles.h"
#include "gen3/kortex/header.h"
#include "gen3/kortex/rpc_client.h"
#include "gen3/kortex_endpoint.h"
#include "tests/support/subprocess.h"

namespace slb::gen3 {
namespace {

namespace fs = std::filesystem;
const std::string kSlb = SLB_BINARY_DIR "/apps/slb/slb";

model::ArmModel Gen3() { return model::LoadArmModel(fs::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml"); }

class Lab {
 public:
  // A lab config with its credentials file in a temporary folder.
  explicit Lab(int budget_ms) {
    dir_ = fs::temp_directory_path() /
           ("slb_gen3_cli_" + std::to_string(::getpid()) + "_" + std::to_string(budget_ms) + "_" +
            std::to_string(counter_++));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "cred.toml") << "username = \"admin\"\npassword = \"pw\"\n";
    fs::permissions(dir_ / "cred.toml", fs::perms::owner_read | fs::perms::owner_write);
    std::ofstream(dir_ / "lab.toml") << "credentials = \"cred.toml\"\n[driver]\nfeedback_budget_ms = " << budget_ms
                                     << "\n[[arm]]\nmount = \"left\"\naddress = \"127.0.0.99\"\n";
  }
  ~Lab() { fs::remove_all(dir_); }
  std::string config() const { return (dir_ / "lab.toml").string(); }

 private:
  static inline int counter_ = 0;
  fs::path dir_;
};

gen3::KortexEndpointConfig Endpoint(const std::string& address) {
  gen3::KortexEndpointConfig c;
  c.address = address;
  c.tcp_port = 0;
  c.udp_port = 0;
  c.username = "admin";
  c.password = "pw";
  return c;
}

std::string ArmArgs(const gen3::KortexArmServer& arm, const std::string& address, const Lab& lab) {
  return " --address " + address + " --tcp-port " + std::to_string(arm.tcp_port()) + " --udp-port " +
         std::to_string(arm.udp_port()) + " --json --lab-config " + lab.config();
}

std::string HoldArgs(const gen3::KortexArmServer& arm, const std::string& address, double seconds,
                     const Lab& lab) {
  return kSlb + " gen3 hold" + ArmArgs(arm, address, lab) + " --seconds " + std::to_string(seconds);
}

std::set<std::string> Keys(const nlohmann::json& j) {
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  return keys;
}

// Sets actuator `device`'s control mode over the wire, as another program would.
void SetControlMode(const gen3::KortexArmServer& arm, const std::string& address, int device,
                    kortex::pb::ControlMode mode) {
  kortex::RpcClient tcp(kortex::Transport::kTcp, address, arm.tcp_port(), {});
  kortex::pb::CreateSessionInfo login;
  login.set_username("admin");
  login.set_password("pw");
  login.set_session_inactivity_timeout(60000);
  login.set_connection_inactivity_timeout(2000);
  tcp.CreateSession(login);
  kortex::pb::ControlModeInformation m;
  m.set_control_mode(mode);
  tcp.Call(kortex::uid::kSetControlMode, m, nullptr, static_cast<std::uint32_t>(device));
  tcp.CloseSession();
}

nlohmann::json LastJsonLine(const std::string& out) {
  std::size_t start = out.rfind("\n{");
  start = start == std::string::npos ? out.find('{') : start + 1;
  if (start == std::string::npos) return nlohmann::json();
  return nlohmann::json::parse(out.substr(start, out.find('\n', start) - start), nullptr, false);
}

TEST(Gen3Cli, HoldReportsTheIssuesKeys) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.2, -0.3, 0.1;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.71"));
  const Lab lab(/*budget_ms=*/200);  // a loaded test machine must not fault the hold
  const testing::CommandResult r = testing::RunCommand(HoldArgs(arm, "127.0.0.71", 0.5, lab));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(Keys(j), (std::set<std::string>{"address", "arm_state_before", "servoing_restored", "fault",
                                            "frames_sent", "feedback_received", "lost", "late", "gaps", "not_yet",
                                            "low_level_after_ms", "rtt_us", "max_command_step_deg", "step_capped",
                                            "lead_clamped", "deadlines_missed"}));
  EXPECT_EQ(Keys(j["rtt_us"]), (std::set<std::string>{"p50", "p99", "max"}));
  EXPECT_EQ(Keys(j["gaps"]),
            (std::set<std::string>{"count", "longest_ms", "longest_cycles", "bridged_cycles", "budget_ms"}));
  EXPECT_EQ(j["gaps"]["budget_ms"].get<double>(), 200.0);
  EXPECT_GE(j["low_level_after_ms"].get<double>(), 45.0) << "the virtual arm's 50 ms transition";
  EXPECT_EQ(j["fault"], "");
  EXPECT_EQ(j["address"], "127.0.0.71");
  EXPECT_EQ(j["arm_state_before"], "ARMSTATE_SERVOING_READY");
  EXPECT_TRUE(j["servoing_restored"].get<bool>());
  // 500 cycles, plus the braking stop that deactivate sends.
  EXPECT_EQ(j["frames_sent"].get<int>(), 501);
  // Every cycle but the first (which reads the activation's feedback) waits for one answer.
  EXPECT_EQ(j["feedback_received"].get<int>() + j["lost"].get<int>() + j["not_yet"].get<int>(), 499);
  EXPECT_GT(j["feedback_received"].get<int>(), 250);
  EXPECT_GT(j["rtt_us"]["p50"].get<int>(), 0);
  EXPECT_LE(j["rtt_us"]["p50"].get<int>(), j["rtt_us"]["max"].get<int>());
  EXPECT_LT(j["max_command_step_deg"].get<double>(), 1e-3) << "a hold: the same position every cycle";
  const gen3::KortexArmServer::Snapshot s = arm.snapshot();
  EXPECT_EQ(s.mode, kortex::pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(s.state, kortex::pb::ARMSTATE_SERVOING_READY);
  EXPECT_EQ(s.open_sessions, 0u);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(s.q[k], q0[k], 1e-4) << "J" << k + 1 << " held where it was";
}

// 60 ms without an answer, inside the 200 ms budget: bridged and reported, no fault, exit 0.
TEST(Gen3Cli, BridgesAQuietArm) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.72"));
  const Lab lab(/*budget_ms=*/200);
  testing::CommandResult r;
  std::thread hold([&] { r = testing::RunCommand(HoldArgs(arm, "127.0.0.72", 1.5, lab)); });
  // Silence the arm for 60 ms once the hold has been running for a while.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (arm.snapshot().counts.refreshes < 200 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  arm.Silence(60'000);
  hold.join();
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(r.exit_code, 0) << "the gap was bridged: " << r.out;
  EXPECT_GE(j["gaps"]["count"].get<int>(), 1);
  EXPECT_GE(j["gaps"]["longest_ms"].get<double>(), 55.0) << "the 60 ms silence";
  EXPECT_LT(j["gaps"]["longest_ms"].get<double>(), 200.0);
  EXPECT_GE(j["lost"].get<int>(), 30) << "about 60 ms of missed answers";
  EXPECT_GT(j["feedback_received"].get<int>(), 500) << "answers came back after the silence";
  EXPECT_LT(j["max_command_step_deg"].get<double>(), 1e-3) << "no jump after";
  EXPECT_TRUE(j["servoing_restored"].get<bool>());
  const gen3::KortexArmServer::Snapshot s = arm.snapshot();
  EXPECT_EQ(s.state, kortex::pb::ARMSTATE_SERVOING_READY) << "the arm itself never faulted";
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(s.q[k], q0[k], 1e-4);
}

// 150 ms without an answer against a 20 ms budget: the driver faults (the arm holds), the hold
// goes on to its end, restores single-level servoing and exits 1 with the reason.
TEST(Gen3Cli, FaultsPastTheBudget) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.75"));
  const Lab lab(/*budget_ms=*/20);
  testing::CommandResult r;
  std::thread hold([&] { r = testing::RunCommand(HoldArgs(arm, "127.0.0.75", 1.5, lab)); });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (arm.snapshot().counts.refreshes < 200 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  arm.Silence(150'000);
  hold.join();
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("Gen3 at 127.0.0.75: no feedback for"), std::string::npos) << r.out;
  EXPECT_NE(j["fault"].get<std::string>().find("budget 20 ms"), std::string::npos) << j.dump();
  EXPECT_LT(j["max_command_step_deg"].get<double>(), 1e-3) << "no jump";
  EXPECT_TRUE(j["servoing_restored"].get<bool>());
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(arm.snapshot().q[k], q0[k], 1e-4);
}

// The probe reports what the arm answers and sends nothing that moves it: no SetServoingMode, no
// Refresh, no ClearFaults, no SetControlMode; an actuator left in torque control is a finding.
TEST(Gen3Cli, ProbeIsReadOnly) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.2, -0.3, 0.1;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.76"));
  SetControlMode(arm, "127.0.0.76", 3, kortex::pb::TORQUE);
  const Lab lab(100);
  testing::CommandResult r = testing::RunCommand(kSlb + " gen3 probe" + ArmArgs(arm, "127.0.0.76", lab));
  EXPECT_EQ(r.exit_code, 1) << "not ready: " << r.out;
  nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_EQ(Keys(j), (std::set<std::string>{"address", "wire", "arm_state", "servoing_mode", "actuator_count",
                                            "firmware", "feedback_state", "feedback_actuators", "base_fault_bank_a",
                                            "base_fault_bank_b", "joints", "unanswered", "findings", "ready"}));
  EXPECT_EQ(j["wire"]["tcp_length_byte_order"], "big");
  EXPECT_EQ(j["arm_state"], "ARMSTATE_SERVOING_READY");
  EXPECT_EQ(j["servoing_mode"], "SINGLE_LEVEL_SERVOING");
  EXPECT_EQ(j["actuator_count"], 7);
  EXPECT_EQ(j["firmware"]["main_bundle_version"], "slbalance virtual Gen3");
  ASSERT_EQ(j["joints"].size(), 7u);
  EXPECT_EQ(j["joints"][2]["control_mode"], "TORQUE");
  EXPECT_EQ(j["joints"][3]["control_mode"], "POSITION");
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(j["joints"][k]["q_rad"].get<double>(), q0[k], 1e-5) << "J" << k + 1;
  ASSERT_EQ(j["findings"].size(), 1u) << j.dump();
  EXPECT_NE(j["findings"][0].get<std::string>().find("J3 is in TORQUE control mode"), std::string::npos);
  EXPECT_FALSE(j["ready"].get<bool>());
  SetControlMode(arm, "127.0.0.76", 3, kortex::pb::POSITION);
  r = testing::RunCommand(kSlb + " gen3 probe" + ArmArgs(arm, "127.0.0.76", lab));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  j = LastJsonLine(r.out);
  EXPECT_TRUE(j["ready"].get<bool>()) << r.out;
  const gen3::KortexArmServer::Snapshot s = arm.snapshot();
  EXPECT_EQ(s.counts.Calls(kortex::uid::kSetServoingMode), 0u);
  EXPECT_EQ(s.counts.Calls(kortex::uid::kRefresh), 0u);
  EXPECT_EQ(s.counts.Calls(kortex::uid::kClearFaults), 0u);
  EXPECT_EQ(s.counts.Calls(kortex::uid::kSetControlMode), 2u) << "the test's own two";
  EXPECT_EQ(s.counts.Calls(kortex::uid::kRefreshFeedback), 2u);
  EXPECT_EQ(s.open_sessions, 0u);
  EXPECT_EQ(s.mode, kortex::pb::SINGLE_LEVEL_SERVOING);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(s.q[k], q0[k], 1e-6) << "J" << k + 1 << " never moved";
  // An arm that does not report its firmware is still ready: the firmware is reported if it is.
  gen3::KortexEndpointConfig quiet = Endpoint("127.0.0.82");
  quiet.firmware_bundle = "";
  gen3::KortexArmServer older(Gen3(), sim::ArmSimConfig{}, q0, quiet);
  r = testing::RunCommand(kSlb + " gen3 probe" + ArmArgs(older, "127.0.0.82", lab));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  j = LastJsonLine(r.out);
  EXPECT_TRUE(j["ready"].get<bool>()) << r.out;
  EXPECT_NE(j["firmware"]["error"].get<std::string>().find("UNSUPPORTED_METHOD"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb + " gen3 probe --address 127.0.0.82 --tcp-port " + std::to_string(older.tcp_port()) +
                          " --udp-port " + std::to_string(older.udp_port()) + " --lab-config " + lab.config());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("firmware not reported: "), std::string::npos) << "the text form: " << r.out;
  EXPECT_NE(r.out.find("ready for `slb gen3 hold`"), std::string::npos) << r.out;
  // Nobody at the address: the error names it and what to check.
  r = testing::RunCommand(kSlb + " gen3 probe --address 127.0.0.77 --tcp-port 1 --lab-config " + lab.config());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("127.0.0.77:1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tcp_port"), std::string::npos) << r.out;
}

// One joint, 10 deg at up to 0.3 rad/s on the smooth profile, then the hold: it gets there, the
// others do not move, no step is above the cap, the speed never above the request.
TEST(Gen3Cli, JogMovesOneJointSmoothlyAndHolds) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.2, -0.3, 0.1;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.78"));
  const Lab lab(200);
  const testing::CommandResult r = testing::RunCommand(
      kSlb + " gen3 jog" + ArmArgs(arm, "127.0.0.78", lab) + " --joint 4 --degrees 10 --speed 0.3 --hold 0.5");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  const double D = 10.0 * kortex::kDegToRad;
  EXPECT_NEAR(j["to_rad"].get<double>(), q0[3] + D, 1e-5);
  // T = max(pi D / (2 x 0.3), pi sqrt(D / (2 x 0.9 x 1.56))) = max(0.9138, 0.7832) s: the speed
  // bounds it, and the peak speed is the 0.3 asked.
  EXPECT_NEAR(j["duration_s"].get<double>(), M_PI * D / (2 * 0.3), 1e-9);
  EXPECT_NEAR(j["peak_speed_radps"].get<double>(), 0.3, 1e-12);
  EXPECT_TRUE(j["completed"].get<bool>());
  EXPECT_FALSE(j["stopped"].get<bool>());
  EXPECT_NEAR(j["reached_rad"].get<double>(), q0[3] + D, 2e-3);
  EXPECT_LE(j["peak_measured_speed_radps"].get<double>(), j["peak_speed_radps"].get<double>() * 1.1 + 0.01);
  EXPECT_LE(j["max_command_step_deg"].get<double>(), 1.3963 * 1.1e-3 * kortex::kRadToDeg + 1e-4);
  EXPECT_TRUE(j["servoing_restored"].get<bool>());
  const gen3::KortexArmServer::Snapshot s = arm.snapshot();
  EXPECT_NEAR(s.q[3], q0[3] + D, 2e-3) << "J4 got there";
  for (int k : {0, 1, 2, 4, 5, 6}) EXPECT_NEAR(s.q[k], q0[k], 1e-3) << "J" << k + 1 << " held";
  EXPECT_EQ(s.mode, kortex::pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(s.state, kortex::pb::ARMSTATE_SERVOING_READY);
}

// A key during a long slow move stops it: the joint brakes to rest short of the target and is held.
TEST(Gen3Cli, JogStopsOnAKey) {
  model::FullJoints q0;
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.79"));
  const Lab lab(200);
  // 25 deg at 0.1 rad/s: T = pi 0.436 / 0.2 = 6.9 s; the key comes after about a second.
  const testing::CommandResult r = testing::RunCommand("(sleep 1.5; echo x) | " + kSlb + " gen3 jog" +
                                                       ArmArgs(arm, "127.0.0.79", lab) +
                                                       " --joint 1 --degrees 25 --speed 0.1 --hold 0.3");
  EXPECT_EQ(r.exit_code, 1) << "stopped, not completed: " << r.out;
  const nlohmann::json j = LastJsonLine(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_TRUE(j["stopped"].get<bool>());
  EXPECT_FALSE(j["completed"].get<bool>());
  EXPECT_EQ(j["fault"], "");
  const double reached = j["reached_rad"].get<double>();
  EXPECT_GT(reached, q0[0] + 0.005) << "it had moved";
  EXPECT_LT(reached, q0[0] + 25.0 * kortex::kDegToRad - 0.1) << "far short of the target";
  EXPECT_TRUE(j["servoing_restored"].get<bool>());
  const gen3::KortexArmServer::Snapshot s1 = arm.snapshot();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_NEAR(arm.snapshot().q[0], s1.q[0], 1e-6) << "at rest";
}

// A target past the joint's limit less the margin is refused before anything moves.
TEST(Gen3Cli, JogRefusesATargetPastTheLimits) {
  model::FullJoints q0;
  q0 << 0.3, 2.1, -0.4, 1.2, 0.0, 0.0, 0.0;
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.80"));
  const Lab lab(200);
  testing::CommandResult r = testing::RunCommand(kSlb + " gen3 jog" + ArmArgs(arm, "127.0.0.80", lab) +
                                                 " --joint 2 --degrees 10 --speed 0.1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("J2 would go from 2.100 rad to 2.275 rad, outside its limits -2.240 rad .. 2.240 rad"),
            std::string::npos)
      << r.out;
  for (int k = 0; k < 7; ++k) EXPECT_NEAR(arm.snapshot().q[k], q0[k], 1e-6) << "nothing moved";
  EXPECT_EQ(arm.snapshot().mode, kortex::pb::SINGLE_LEVEL_SERVOING);
  r = testing::RunCommand(kSlb + " gen3 jog --address 127.0.0.80 --joint 5 --degrees 5 --speed 0.1 --lab-config " +
                          lab.config());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--joint"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb + " gen3 jog --address 127.0.0.80 --joint 4 --degrees 5 --speed 0.8 --lab-config " +
                          lab.config());
  EXPECT_EQ(r.exit_code, 2) << "above the study's 0.5 rad/s: " << r.out;
  EXPECT_NE(r.out.find("--speed"), std::string::npos) << r.out;
}

// --realtime is taken or refused with the reason; never silently ignored.
TEST(Gen3Cli, RealtimeIsTakenOrRefused) {
  model::FullJoints q0 = model::FullJoints::Zero();
  gen3::KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Endpoint("127.0.0.81"));
  const Lab lab(200);
  const testing::CommandResult r =
      testing::RunCommand(kSlb + " gen3 hold" + ArmArgs(arm, "127.0.0.81", lab) + " --seconds 0.2 --realtime");
  if (r.exit_code == 2) {
    EXPECT_NE(r.out.find("--realtime: real-time priority (SCHED_FIFO 80) not permitted"), std::string::npos) << r.out;
  } else {
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_TRUE(LastJsonLine(r.out)["servoing_restored"].get<bool>()) << r.out;
  }
}

TEST(Gen3Cli, BadInputExitsNonZeroWithTheReason) {
  const Lab lab(3);
  testing::CommandResult r =
      testing::RunCommand(kSlb + " gen3 hold --seconds 1 --lab-config " + lab.config());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("missing --address IP"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb + " gen3 hold --address 127.0.0.73 --seconds 0 --lab-config " + lab.config());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--seconds"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb + " gen3 hold --address 127.0.0.73 --seconds 1 --tcp-port 70000 --lab-config " +
                          lab.config());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--tcp-port"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("70000"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb + " gen3 hold --help");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("--lab-config FILE"), std::string::npos) << r.out;
  r = testing::RunCommand(kSlb +
                          " gen3 hold --address 127.0.0.73 --seconds 1 --lab-config /nonexistent/lab.toml");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/lab.toml"), std::string::npos) << r.out;
  // Nobody at the address: the error names it and the call; nothing is printed as JSON.
  r = testing::RunCommand(
      kSlb + " gen3 hold --address 127.0.0.73 --tcp-port 1 --seconds 1 --json --lab-config " + lab.config());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("Gen3 at 127.0.0.73: configure: 127.0.0.73:1: TCP connect"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find('{'), std::string::npos) << r.out;
}

}  // namespace
}  // namespace slb::gen3
