// FixedPublisher sends on LCM without a single malloc per message (the 1 kHz loops use it), signed
// with the lab key or not, where lcm-cpp's own publish(&msg) allocates; the bytes arrive and decode
// to the message sent.
#include <gtest/gtest.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <optional>
#include <string>

#include "comm/publisher.h"
#include "slb_lcm/arm_command_t.hpp"
#include "slb_lcm/controller_status_t.hpp"
#include "tests/support/alloc_counter.h"

namespace slb::comm {
namespace {

std::string PrivateUrl() {
  return "udpm://239.255.76.67:" + std::to_string(11000 + static_cast<int>(getpid() % 1000)) + "?ttl=0";
}

struct Sink {
  int received{0};
  double last_position0{0};
  void On(const lcm::ReceiveBuffer*, const std::string&, const slb_lcm::arm_command_t* m) {
    ++received;
    last_position0 = m->position[0];
  }
};

void PublishesWithoutAllocating(const std::optional<LabKey>& key) {
  // A publishing-only bus: no subscription, so LCM runs no receive thread whose buffers would
  // be counted too (the count is per process).
  Bus lcm(PrivateUrl(), key);
  slb_lcm::arm_command_t cmd{};
  slb_lcm::controller_status_t status{};
  FixedPublisher<slb_lcm::arm_command_t> commands(&lcm, "TEST_ARM_COMMAND", cmd);
  FixedPublisher<slb_lcm::controller_status_t> statuses(&lcm, "TEST_STATUS", status);
  ASSERT_TRUE(commands.Publish(cmd));  // first use outside the count (socket set-up)
  ASSERT_TRUE(statuses.Publish(status));
  std::int64_t allocations = 0;
  {
    testing::ScopedAllocCounter count;
    for (int i = 0; i < 200; ++i) {
      cmd.utime = i;
      cmd.position[0] = 0.001 * i;
      status.step = i;
      ASSERT_TRUE(commands.Publish(cmd));
      ASSERT_TRUE(statuses.Publish(status));
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
}

TEST(FixedPublisher, PublishesWithoutAllocating) { PublishesWithoutAllocating(std::nullopt); }

TEST(FixedPublisher, SignsWithTheLabKeyWithoutAllocating) {
  LabKey key;
  key.bytes.fill(7);
  PublishesWithoutAllocating(key);
}

TEST(FixedPublisher, TheMessageArrivesIntact) {
  lcm::LCM lcm(PrivateUrl());
  ASSERT_TRUE(lcm.good());
  Sink sink;
  lcm.subscribe("TEST_ARM_COMMAND", &Sink::On, &sink);
  Bus bus(PrivateUrl());
  slb_lcm::arm_command_t cmd{};
  FixedPublisher<slb_lcm::arm_command_t> commands(&bus, "TEST_ARM_COMMAND", cmd);
  for (int i = 0; i < 50; ++i) {
    cmd.position[0] = 0.001 * i;
    ASSERT_TRUE(commands.Publish(cmd));
    while (lcm.handleTimeout(5) > 0) {
    }
  }
  EXPECT_GE(sink.received, 45);  // UDP multicast on loopback: allow a few drops
  EXPECT_DOUBLE_EQ(sink.last_position0, 0.049);
}

TEST(FixedPublisher, LcmCppsOwnPublishAllocatesSoTheCountCanFail) {
  lcm::LCM lcm(PrivateUrl());
  ASSERT_TRUE(lcm.good());
  slb_lcm::arm_command_t cmd{};
  lcm.publish("TEST_ARM_COMMAND", &cmd);
  testing::ScopedAllocCounter count;
  for (int i = 0; i < 10; ++i) lcm.publish("TEST_ARM_COMMAND", &cmd);
  EXPECT_GE(count.count(), 10);
}

TEST(FixedPublisher, RefusesAMessageLargerThanItsBuffer) {
  Bus bus(PrivateUrl());
  slb_lcm::arm_command_t cmd{};
  FixedPublisher<slb_lcm::arm_command_t> small(&bus, "TEST_ARM_COMMAND", std::size_t{16});
  EXPECT_FALSE(small.Publish(cmd));
}

}  // namespace
}  // namespace slb::comm
