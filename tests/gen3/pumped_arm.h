// A virtual Gen3 pumped by the test's own thread, for tests that must not depend on how the
// machine schedules threads: the arm steps once per cycle on a simulated clock, and the endpoint
// serves the socket right after the client wrote to it, so the answer is there at the next read. Blocking
// set-up calls (sessions, servoing mode, the wait for low-level servoing) run on a helper thread
// while this thread pumps, the simulated clock and the arm following the steady clock meanwhile
// (the endpoint's transition into low-level servoing takes its time in both). Loopback delivers a
// datagram by the time sendto returns, almost always; Tick waits for it to be sure.
#pragma once

#include <chrono>
#include <filesystem>
#include <future>
#include <thread>

#include "gen3/kortex_endpoint.h"

namespace slb::testing {

inline model::ArmModel Gen3Model() {
  model::ArmModel m = model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml");
  m.held_rad = {0.0, 0.0, 0.0};
  return m;
}

class PumpedArm {
 public:
  PumpedArm(const std::string& address, const model::FullJoints& q0, std::string password = "pw")
      : PumpedArm(q0, Config(address, password)) {}
  /// With an endpoint configured by the test (Config(address) and then its changes).
  PumpedArm(const model::FullJoints& q0, const gen3::KortexEndpointConfig& config)
      : model_(Gen3Model()), arm_(model_, sim::ArmSimConfig{}, 1e-3), endpoint_(Init(&arm_, q0), model_, config) {}

  static gen3::KortexEndpointConfig Config(const std::string& address, const std::string& password = "pw") {
    gen3::KortexEndpointConfig c;
    c.address = address;
    c.tcp_port = 0;
    c.udp_port = 0;
    c.username = "admin";
    c.password = password;
    return c;
  }

  /// Runs `call` on a helper thread while pumping the endpoint here; returns its result. The
  /// simulated clock advances with the steady clock meanwhile, the arm stepping once per ms.
  template <typename F>
  auto WhilePumping(F call) {
    auto done = std::async(std::launch::async, call);
    auto last = std::chrono::steady_clock::now();
    while (done.wait_for(std::chrono::microseconds(0)) != std::future_status::ready) {
      endpoint_.Pump(now_us_);
      std::vector<pollfd> fds;
      endpoint_.AppendPollFds(&fds);
      timespec ts{0, 200'000};
      ppoll(fds.data(), fds.size(), &ts, nullptr);
      for (const auto t = std::chrono::steady_clock::now(); t - last >= std::chrono::milliseconds(1);
           last += std::chrono::milliseconds(1)) {
        arm_.Step(model::Pose::Identity());
        now_us_ += 1000;
      }
    }
    return done.get();
  }
  /// Serves what the client sent (waiting up to 5 ms for it to arrive when `expect_traffic`),
  /// then advances the arm and the clock by one millisecond.
  void Tick(bool expect_traffic = true) {
    if (expect_traffic) {
      std::vector<pollfd> fds;
      endpoint_.AppendPollFds(&fds);
      timespec ts{0, 5'000'000};
      ppoll(fds.data(), fds.size(), &ts, nullptr);
    }
    endpoint_.Pump(now_us_);
    arm_.Step(model::Pose::Identity());
    now_us_ += 1000;
  }

  std::int64_t now_us() const { return now_us_; }
  const model::ArmModel& model() const { return model_; }
  sim::Gen3Arm& arm() { return arm_; }
  gen3::KortexEndpoint& endpoint() { return endpoint_; }

 private:
  static sim::Gen3Arm* Init(sim::Gen3Arm* arm, const model::FullJoints& q0) {
    arm->Reset(q0);
    return arm;
  }
  model::ArmModel model_;
  sim::Gen3Arm arm_;
  gen3::KortexEndpoint endpoint_;
  std::int64_t now_us_{1'000'000};
};

}  // namespace slb::testing
