// LONG (label "long", 10 s; exclude with `ctest -LE long`): two virtual arms on loopback, each
// driven by its own KortexGen3Driver on its own thread at 1 kHz for 10 s, as the controller does
// for the paper's two arms: each arm answers at least 950 Refreshes per second.
//
// The threads run under SCHED_FIFO when the system allows it (slb-controller asks for it too):
// under normal scheduling on a loaded 2-core machine the pacing threads miss 1-3 % of their
// deadlines (measured: load 8.5, 941-984 answers/s), which is the machine, not the protocol.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <thread>

#include "gen3/kortex_endpoint.h"
#include "kortex_paced.h"

namespace slb::gen3 {
namespace {

TEST(KortexRate, TwoArmsAtLeast950RefreshesPerSecondOver10s) {
  // Threads inherit the creating thread's policy: set it here, before the arms' threads start.
  sched_param fifo{};
  fifo.sched_priority = 10;
  const bool realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) == 0;
  std::printf("scheduling: %s\n", realtime ? "SCHED_FIFO 10" : "normal (SCHED_FIFO not permitted)");
  model::ArmModel model = model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml");
  model::FullJoints q0;
  q0 << -1.2, 0.7, 1.1, 1.4, 0.0, 0.0, 0.0;
  struct Arm {
    std::unique_ptr<gen3::KortexArmServer> server;
    std::unique_ptr<KortexGen3Driver> driver;
    testing::PacedRun run;
  };
  std::vector<Arm> arms(2);
  for (int a = 0; a < 2; ++a) {
    gen3::KortexEndpointConfig e;
    e.address = "127.0.0." + std::to_string(51 + a);
    e.tcp_port = 0;
    e.udp_port = 0;
    e.username = "admin";
    e.password = "pw";
    arms[a].server = std::make_unique<gen3::KortexArmServer>(model, sim::ArmSimConfig{}, q0, e);
    kortex::ArmConnection c;
    c.address = e.address;
    c.tcp_port = arms[a].server->tcp_port();
    c.udp_port = arms[a].server->udp_port();
    // The rate is the question here, not the fault budget: a virtual arm starved of the CPU for
    // 3 ms on a loaded machine must not turn into a latched fault that ends the test's meaning.
    KortexDriverConfig config;
    config.feedback_budget_ms = 1000.0;
    arms[a].driver = std::make_unique<KortexGen3Driver>(c, kortex::Credentials{"admin", "pw", {}}, model,
                                                        drivers::LimiterConfig{}, config);
    ASSERT_EQ(arms[a].driver->Configure(), drivers::ReturnType::kOk) << arms[a].driver->error();
    ASSERT_EQ(arms[a].driver->Activate(), drivers::ReturnType::kOk) << arms[a].driver->error();
  }
  std::vector<std::thread> threads;
  for (Arm& arm : arms)
    threads.emplace_back([&arm] { arm.run = testing::RunPacedHold(arm.driver.get(), 10'000); });
  for (std::thread& t : threads) t.join();
  for (Arm& arm : arms) {
    const KortexCycleStats& s = arm.driver->stats();
    const double rate = static_cast<double>(s.feedback_received) / arm.run.seconds;
    std::printf(
        "%s: %.1f Refresh/s answered over %.2f s; %llu sent, %llu lost, %d overruns; RTT p50 %lld p99 %lld "
        "max %lld us\n",
        arm.driver->name().c_str(), rate, arm.run.seconds, static_cast<unsigned long long>(s.frames_sent),
        static_cast<unsigned long long>(s.lost), arm.run.overruns,
        static_cast<long long>(s.rtt_us.Percentile(0.5)), static_cast<long long>(s.rtt_us.Percentile(0.99)),
        static_cast<long long>(s.rtt_us.max()));
    EXPECT_GE(rate, 950.0) << arm.driver->name();
    EXPECT_EQ(arm.driver->Deactivate(), drivers::ReturnType::kOk);
  }
  arms.clear();  // the arms' threads end before the policy is restored
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
}

}  // namespace
}  // namespace slb::gen3
