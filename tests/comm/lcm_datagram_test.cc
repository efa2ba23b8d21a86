// The datagram parser (comm/lcm_datagram.h) against the wire liblcm writes, and against every
// malformed datagram issue 19 names: header-only, partial channel name, no NUL, empty channel,
// wrong magic, fragments with absurd counts, sizes and offsets. References we did not write:
//   - liblcm's own publisher (a 200 kB message it fragments itself) must come out whole;
//   - liblcm's own receiver must crash on the fragment whose offset wraps (shown in a child
//     process), while the parser refuses it.
#include <arpa/inet.h>
#include <lcm/lcm-cpp.hpp>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "comm/bus.h"
#include "comm/lcm_datagram.h"
#include "common/clock.h"
#include "tests/support/lcm_test_bus.h"

namespace slb::comm {
namespace {

using Bytes = std::vector<std::uint8_t>;

void Be32(Bytes* b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void Be16(Bytes* b, std::uint16_t v) {
  b->push_back(static_cast<std::uint8_t>(v >> 8));
  b->push_back(static_cast<std::uint8_t>(v));
}
void Text(Bytes* b, const std::string& s, bool nul = true) {
  b->insert(b->end(), s.begin(), s.end());
  if (nul) b->push_back(0);
}

Bytes Short(const std::string& channel, const Bytes& payload, std::uint32_t seq = 1) {
  Bytes b;
  Be32(&b, kLcmShortMagic);
  Be32(&b, seq);
  Text(&b, channel);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

Bytes Fragment(std::uint32_t seq, std::uint32_t msg_size, std::uint32_t offset, std::uint16_t number,
               std::uint16_t count, const std::string& channel, const Bytes& body) {
  Bytes b;
  Be32(&b, kLcmFragmentMagic);
  Be32(&b, seq);
  Be32(&b, msg_size);
  Be32(&b, offset);
  Be16(&b, number);
  Be16(&b, count);
  if (!channel.empty()) Text(&b, channel);
  b.insert(b.end(), body.begin(), body.end());
  return b;
}

struct Seen {
  std::vector<std::pair<std::string, Bytes>> messages;
  std::vector<std::pair<DatagramFault, std::string>> faults;
};

LcmDatagramParser MakeParser(Seen* seen) {
  return LcmDatagramParser(
      [](std::string_view c) { return c == "SLB_MOCAP" || c == "BIG"; },
      [seen](std::string_view c, const std::uint8_t* d, std::uint32_t n) {
        seen->messages.emplace_back(std::string(c), Bytes(d, d + n));
      },
      [seen](DatagramFault f, std::string_view c) { seen->faults.emplace_back(f, std::string(c)); });
}

Bytes Payload(std::size_t n, std::uint8_t seed = 7) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(seed + i * 31);
  return b;
}

TEST(LcmDatagram, AShortMessageIsHandedOnWithItsExactSize) {
  Seen seen;
  LcmDatagramParser p = MakeParser(&seen);
  const Bytes payload = Payload(100);
  const Bytes d = Short("SLB_MOCAP", payload);
  p.Feed(d.data(), d.size(), 1);
  ASSERT_EQ(seen.messages.size(), 1u);
  EXPECT_EQ(seen.messages[0].first, "SLB_MOCAP");
  EXPECT_EQ(seen.messages[0].second, payload);
  const Bytes empty_payload = Short("SLB_MOCAP", {});
  p.Feed(empty_payload.data(), empty_payload.size(), 1);
  ASSERT_EQ(seen.messages.size(), 2u);
  EXPECT_TRUE(seen.messages[1].second.empty());
  const Bytes other = Short("SLB_BUTTON", payload);
  p.Feed(other.data(), other.size(), 1);
  EXPECT_EQ(seen.messages.size(), 2u);
  EXPECT_EQ(p.counts().unsubscribed, 1u);
  EXPECT_EQ(p.counts().refused(), 0u);
}

// Issue 19's pair: a valid packet, then 8 bytes. Then every other short datagram liblcm mis-sizes.
TEST(LcmDatagram, HeaderOnlyAndUnterminatedChannelsAreRefusedAfterAValidPacket) {
  Seen seen;
  LcmDatagramParser p = MakeParser(&seen);
  struct Case {
    const char* what;
    Bytes datagram;
    DatagramFault fault;
  };
  Bytes header_only;
  Be32(&header_only, kLcmShortMagic);
  Be32(&header_only, 9);
  Bytes partial = header_only;
  Text(&partial, "SLB_MO", false);
  Bytes no_nul = header_only;
  Text(&no_nul, std::string(200, 'A'), false);
  Bytes empty = header_only;
  empty.push_back(0);
  empty.insert(empty.end(), 40, 0x55);
  Bytes too_long = header_only;
  Text(&too_long, std::string(64, 'C'));
  Bytes magic = Short("SLB_MOCAP", Payload(30));
  magic[0] = 'X';
  const Bytes seven(7, 0x4c);
  const std::vector<Case> cases = {
      {"header only", header_only, DatagramFault::kNoChannel},
      {"partial channel name", partial, DatagramFault::kNoChannel},
      {"no NUL", no_nul, DatagramFault::kNoChannel},
      {"empty channel", empty, DatagramFault::kEmptyChannel},
      {"64-byte channel", too_long, DatagramFault::kChannelTooLong},
      {"wrong magic", magic, DatagramFault::kBadMagic},
      {"7 bytes", seven, DatagramFault::kTooShort},
  };
  const Bytes valid = Short("SLB_MOCAP", Payload(500));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    seen = Seen{};
    p.Feed(valid.data(), valid.size(), 3);
    p.Feed(c.datagram.data(), c.datagram.size(), 3);
    ASSERT_EQ(seen.messages.size(), 1u) << "only the valid packet becomes a message";
    EXPECT_EQ(seen.messages[0].second.size(), 500u);
    ASSERT_EQ(seen.faults.size(), 1u);
    EXPECT_EQ(seen.faults[0].first, c.fault) << DatagramFaultName(seen.faults[0].first);
  }
}

TEST(LcmDatagram, FragmentsReassembleInAnyOrderAndAbsurdOnesAreRefused) {
  Seen seen;
  LcmDatagramParser p = MakeParser(&seen);
  const Bytes msg = Payload(2500, 3);
  const Bytes a(msg.begin(), msg.begin() + 1000), b(msg.begin() + 1000, msg.begin() + 2000),
      c(msg.begin() + 2000, msg.end());
  // Fragment 0 first (it names the channel), then 2 before 1.
  for (const Bytes& d : {Fragment(5, 2500, 0, 0, 3, "BIG", a), Fragment(5, 2500, 2000, 2, 3, "", c),
                         Fragment(5, 2500, 1000, 1, 3, "", b)})
    p.Feed(d.data(), d.size(), 42);
  ASSERT_EQ(seen.messages.size(), 1u);
  EXPECT_EQ(seen.messages[0].first, "BIG");
  EXPECT_EQ(seen.messages[0].second, msg);
  EXPECT_EQ(p.pending_messages(), 0u);

  struct Case {
    const char* what;
    std::vector<Bytes> datagrams;
    DatagramFault fault;
  };
  Bytes header12;
  Be32(&header12, kLcmFragmentMagic);
  Be32(&header12, 1);
  Be32(&header12, 1000);
  const std::vector<Case> cases = {
      {"12-byte fragment (liblcm: frag_size underflows)", {header12}, DatagramFault::kFragmentHeader},
      {"offset near 2^32 (liblcm: the sum wraps, memcpy 4 GB away)",
       {Fragment(6, 1000, 0xFFFFFF00u, 0, 2, "BIG", Payload(512))}, DatagramFault::kFragmentOutside},
      {"fragment count 0", {Fragment(7, 1000, 0, 0, 0, "BIG", Payload(10))}, DatagramFault::kFragmentCount},
      {"fragment number above its count", {Fragment(8, 1000, 0, 4, 2, "BIG", Payload(10))},
       DatagramFault::kFragmentCount},
      {"a 2^28-byte message", {Fragment(9, 1u << 28, 0, 0, 2, "BIG", Payload(10))}, DatagramFault::kMessageTooLarge},
      {"a message of 4 GB", {Fragment(9, 0xFFFFFFFFu, 0, 0, 65535, "BIG", Payload(10))},
       DatagramFault::kMessageTooLarge},
      {"fragment past the message's end", {Fragment(10, 100, 50, 0, 2, "BIG", Payload(60))},
       DatagramFault::kFragmentOutside},
      {"a later fragment with no first", {Fragment(11, 1000, 500, 1, 2, "", Payload(100))},
       DatagramFault::kFragmentOrphan},
      {"a fragment twice",
       {Fragment(12, 200, 0, 0, 3, "BIG", Payload(100)), Fragment(12, 200, 0, 0, 3, "BIG", Payload(100))},
       DatagramFault::kFragmentDuplicate},
      {"overlapping fragments that leave a hole",
       {Fragment(13, 200, 0, 0, 2, "BIG", Payload(100)), Fragment(13, 200, 0, 1, 2, "", Payload(100))},
       DatagramFault::kFragmentsMismatch},
      {"fragment 0 without a channel's NUL", {Fragment(14, 200, 0, 0, 2, "", Bytes(100, 'Z'))},
       DatagramFault::kNoChannel},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    seen = Seen{};
    for (const Bytes& d : k.datagrams) p.Feed(d.data(), d.size(), 43);
    EXPECT_TRUE(seen.messages.empty());
    ASSERT_FALSE(seen.faults.empty());
    EXPECT_EQ(seen.faults.back().first, k.fault) << DatagramFaultName(seen.faults.back().first);
  }
  // An unfinished message is dropped when its sender starts another one, and counted.
  seen = Seen{};
  const Bytes first = Fragment(20, 300, 0, 0, 3, "BIG", Payload(100));
  const Bytes next = Fragment(21, 300, 0, 0, 3, "BIG", Payload(100));
  p.Feed(first.data(), first.size(), 44);
  p.Feed(next.data(), next.size(), 44);
  ASSERT_EQ(seen.faults.size(), 1u);
  EXPECT_EQ(seen.faults[0].first, DatagramFault::kFragmentsIncomplete);
  EXPECT_EQ(seen.faults[0].second, "BIG");
}

TEST(LcmDatagram, UnfinishedMessagesAreBoundedInNumberAndBytes) {
  Seen seen;
  LcmDatagramParser p = MakeParser(&seen);
  // 1000 senders each start a 1 MiB message and never finish it.
  for (std::uint64_t sender = 0; sender < 1000; ++sender) {
    const Bytes d = Fragment(1, kMaxLcmMessageBytes, 0, 0, 1000, "BIG", Payload(100));
    p.Feed(d.data(), d.size(), sender);
    ASSERT_LE(p.pending_messages(), kMaxReassemblies);
  }
  EXPECT_EQ(p.counts().fault(DatagramFault::kFragmentsIncomplete), 1000u - p.pending_messages());
}

// The datagrams liblcm's own publisher writes (short and fragmented), read through a Bus on a
// real multicast socket: the bytes come out as they went in.
class CountingSink : public MessageSink {
 public:
  void Deliver(const void* data, std::uint32_t size) override {
    const auto* p = static_cast<const std::uint8_t*>(data);
    messages.emplace_back(p, p + size);
  }
  void Refuse(DatagramFault f) override { refused.push_back(f); }
  std::vector<Bytes> messages;
  std::vector<DatagramFault> refused;
};

TEST(LcmBus, ReadsWhatLiblcmPublishesShortAndFragmented) {
  const std::string url = slb::testing::SafetyUrl(15000, 0);
  Bus bus(url);
  ASSERT_TRUE(bus.own_receiver());
  CountingSink sink;
  bus.Subscribe("BIG", &sink);
  lcm::LCM publisher(url);
  const Bytes small = Payload(300), big = Payload(200000, 11);  // liblcm fragments the second
  publisher.publish("BIG", small.data(), static_cast<unsigned>(small.size()));
  publisher.publish("OTHER", small.data(), static_cast<unsigned>(small.size()));
  publisher.publish("BIG", big.data(), static_cast<unsigned>(big.size()));
  for (int i = 0; i < 400 && sink.messages.size() < 2; ++i) bus.Handle(10);
  ASSERT_EQ(sink.messages.size(), 2u);
  EXPECT_EQ(sink.messages[0], small);
  EXPECT_EQ(sink.messages[1], big);
  EXPECT_TRUE(sink.refused.empty());
  EXPECT_EQ(bus.datagrams().unsubscribed, 1u);
  EXPECT_GT(bus.datagrams().datagrams, 3u) << "the 200 kB message came in several fragments";
}

// The kernel's receive time: a message read 50 ms after it arrived says it waited ~50 ms (the
// clock exchange subtracts this wait, so a late read is not counted as wire delay), one read at
// once says it waited a little.
class AgeSink : public MessageSink {
 public:
  explicit AgeSink(const Bus* bus) : bus_(bus) {}
  void Deliver(const void*, std::uint32_t) override { ages.push_back(bus_->arrival_age_us()); }
  void Refuse(DatagramFault) override {}
  std::vector<std::int64_t> ages;

 private:
  const Bus* bus_;
};

TEST(LcmBus, AMessageSaysHowLongItWaitedInTheSocket) {
  const std::string url = slb::testing::SafetyUrl(15000, 2);
  Bus bus(url);
  ASSERT_TRUE(bus.own_receiver());
  AgeSink sink(&bus);
  bus.Subscribe("AGE", &sink);
  lcm::LCM publisher(url);
  const Bytes small = Payload(100);
  usleep(20000);  // the kernel turns its receive stamps on a moment after the socket asks (a deferred switch)
  publisher.publish("AGE", small.data(), static_cast<unsigned>(small.size()));
  const std::int64_t t0 = MonotonicUs();
  usleep(50000);
  ASSERT_EQ(bus.Handle(0), 1);
  const std::int64_t slept = MonotonicUs() - t0;
  publisher.publish("AGE", small.data(), static_cast<unsigned>(small.size()));
  for (int i = 0; i < 100 && sink.ages.size() < 2; ++i) bus.Handle(10);
  ASSERT_EQ(sink.ages.size(), 2u);
  EXPECT_GE(sink.ages[0], 50000 - 1000);  // the wall clock the kernel stamps with, ±1 ms of slew
  EXPECT_LE(sink.ages[0], slept + 1000);
  EXPECT_LT(sink.ages[1], sink.ages[0]);
  EXPECT_GE(sink.ages[1], 0);
}

void SendTo(const std::string& url, const Bytes& d) {
  const UdpmAddress a = ParseUdpmUrl(url);
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  unsigned char ttl = 0;
  setsockopt(s, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, 1);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(a.port));
  inet_pton(AF_INET, a.group.c_str(), &to.sin_addr);
  sendto(s, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  close(s);
}

// The reason we read datagrams ourselves: one fragment kills a liblcm subscriber (in a child, so
// the test survives it); the Bus, sent the same datagram, refuses it and goes on.
TEST(LcmBus, TheFragmentThatKillsLiblcmIsRefused) {
  const std::string url = slb::testing::SafetyUrl(15000, 1);
  const Bytes killer = Fragment(1, 1000, 0xFFFFFF00u, 0, 2, "VICTIM", Payload(512));
  const pid_t child = fork();
  if (child == 0) {
    lcm::LCM lcm(url);
    struct Nop {
      void On(const lcm::ReceiveBuffer*, const std::string&) {}
    } nop;
    lcm.subscribe("VICTIM", &Nop::On, &nop);
    for (int i = 0; i < 100; ++i) lcm.handleTimeout(20);
    _exit(0);
  }
  usleep(300000);  // the child subscribed
  Bus bus(url);
  CountingSink sink;
  bus.Subscribe("VICTIM", &sink);
  SendTo(url, killer);
  const Bytes fine = Short("VICTIM", Payload(20));
  SendTo(url, fine);
  for (int i = 0; i < 100 && sink.messages.empty(); ++i) bus.Handle(10);
  int status = 0;
  waitpid(child, &status, 0);
  const bool liblcm_died = WIFSIGNALED(status);
  std::printf("liblcm %d.%d.%d subscriber, sent one fragment at offset 0xFFFFFF00: %s\n", LCM_MAJOR_VERSION,
              LCM_MINOR_VERSION, LCM_MICRO_VERSION,
              liblcm_died ? (std::string("killed by signal ") + std::to_string(WTERMSIG(status))).c_str()
                          : "survived");
  ASSERT_EQ(sink.refused.size(), 1u);
  EXPECT_EQ(sink.refused[0], DatagramFault::kFragmentOutside);
  ASSERT_EQ(sink.messages.size(), 1u) << "the next datagram still arrives";
  EXPECT_EQ(sink.messages[0], Payload(20));
}

}  // namespace
}  // namespace slb::comm
