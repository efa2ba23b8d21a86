// The lab key and the MAC on every message (comm/lab_key.h, comm/message_auth.h,
// comm/replay_window.h): key files refused by mode and content, the primitive against RFC 4231's
// published HMAC-SHA-512 vector, the trailer against Python's own hmac (a second implementation)
// and decoded by the generated Python bindings (what lcm-spy's decoders do: read the fields, ignore
// what follows), the replay window against RFC 4303's rules, and the bus on a real socket: on every
// channel of the lab, unsigned, foreign-key, replayed, tampered and cross-channel messages refused
// and counted by channel and reason, signed ones delivered without the trailer.
#include <gtest/gtest.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "comm/bus.h"
#include "comm/channels.h"
#include "comm/lab_key.h"
#include "comm/message_auth.h"
#include "comm/replay_window.h"
#include "common/error.h"
#include "slb_lcm/trial_event_t.hpp"
#include "tests/support/alloc_counter.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::comm {
namespace {

using testutil::ErrorOf;

std::string Hex(const std::uint8_t* p, std::size_t n) {
  std::string hex;
  char two[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(two, sizeof two, "%02x", p[i]);
    hex += two;
  }
  return hex;
}

LabKey KeyOf(std::uint8_t fill) {
  LabKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(fill + i);
  return k;
}

TEST(LabKeyFile, KeygenWritesMode0600AndTheKeyReadsBack) {
  testutil::TempDir dir;
  const std::string file = dir.File("lab.key");
  WriteNewLabKey(file);
  struct stat st {};
  ASSERT_EQ(stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const std::string text = testutil::ReadBytes(file);
  ASSERT_EQ(text.size(), 65u);
  const LabKey key = ReadLabKey(file);
  EXPECT_EQ(Hex(key.bytes.data(), key.bytes.size()) + "\n", text);
  // A second key is another key, and an existing file is never overwritten.
  const std::string other = dir.File("other.key");
  WriteNewLabKey(other);
  EXPECT_NE(testutil::ReadBytes(other), text);
  EXPECT_NE(ErrorOf([&] { WriteNewLabKey(file); }).find("never overwritten"), std::string::npos);
  EXPECT_EQ(testutil::ReadBytes(file), text);
}

TEST(LabKeyFile, AGroupOrWorldReadableKeyIsRefusedNamingTheFileAndItsMode) {
  testutil::TempDir dir;
  const std::string file = dir.File("lab.key");
  WriteNewLabKey(file);
  for (const mode_t mode : {0644, 0640, 0604, 0660}) {
    ASSERT_EQ(chmod(file.c_str(), mode), 0);
    const std::string why = ErrorOf([&] { ReadLabKey(file); });
    char text[8];
    std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode));
    EXPECT_NE(why.find(file), std::string::npos) << why;
    EXPECT_NE(why.find(std::string("mode ") + text), std::string::npos) << why;
  }
  ASSERT_EQ(chmod(file.c_str(), 0400), 0);
  EXPECT_EQ(ErrorOf([&] { ReadLabKey(file); }), "");
}

TEST(LabKeyFile, ContentThatIsNotAKeyIsRefusedNamingTheLine) {
  testutil::TempDir dir;
  const std::string file = dir.File("bad.key");
  for (const std::string& content : {std::string(""), std::string(63, 'a') + "\n",
                                     std::string(64, 'g') + "\n", std::string(64, 'a') + "\nmore"}) {
    std::filesystem::remove(file);
    testutil::WriteBytes(file, content);
    chmod(file.c_str(), 0600);
    const std::string why = ErrorOf([&] { ReadLabKey(file); });
    EXPECT_NE(why.find(file + "', line 1: not a lab key"), std::string::npos) << why;
  }
  EXPECT_NE(ErrorOf([&] { ReadLabKey(dir.File("missing.key")); }).find("cannot open"), std::string::npos);
}

TEST(LabKeyFile, AProcessWithoutAKeyRefusesUnlessToldToRunInsecure) {
  testutil::TempDir dir;
  unsetenv("SLB_LAB_KEY");
  unsetenv("SLB_INSECURE_NO_LAB_KEY");
  const std::string why = ErrorOf([] { ResolveLabKey(LabKeyChoice{}); });
  EXPECT_NE(why.find("no lab key"), std::string::npos) << why;
  EXPECT_NE(why.find("--lab-key"), std::string::npos) << why;
  std::string what;
  EXPECT_FALSE(ResolveLabKey(LabKeyChoice{"", true}, &what).has_value());
  EXPECT_NE(what.find("INSECURE"), std::string::npos);
  const std::string file = dir.File("lab.key");
  WriteNewLabKey(file);
  setenv("SLB_LAB_KEY", file.c_str(), 1);  // the environment names the file
  const std::optional<LabKey> from_env = ResolveLabKey(LabKeyChoice{}, &what);
  ASSERT_TRUE(from_env.has_value());
  EXPECT_EQ(what, "lab key " + file);
  EXPECT_EQ(from_env->bytes, ReadLabKey(file).bytes);
  unsetenv("SLB_LAB_KEY");
  setenv("SLB_INSECURE_NO_LAB_KEY", "1", 1);
  EXPECT_FALSE(ResolveLabKey(LabKeyChoice{}).has_value());
  unsetenv("SLB_INSECURE_NO_LAB_KEY");
}

// libsodium's crypto_auth_hmacsha512256 is HMAC-SHA-512 cut to its first 256 bits: RFC 4231 test
// case 2 (key "Jefe", a key shorter than the block is zero-padded, so also as our 32-byte key).
TEST(MessageAuth, ThePrimitiveIsHmacSha512TruncatedAsRfc4231Publishes) {
  ASSERT_GE(sodium_init(), 0);
  const std::string data = "what do ya want for nothing?";
  unsigned char key[32] = {'J', 'e', 'f', 'e'};
  unsigned char tag[32];
  crypto_auth_hmacsha512256(tag, reinterpret_cast<const unsigned char*>(data.data()), data.size(), key);
  EXPECT_EQ(Hex(tag, 32), "164b7a7bfcf819e2e395fbe73b56e0a387bd64222e831fd610270cd7ea250554");
}

std::vector<std::uint8_t> Signed(MessageAuth* auth, const std::string& channel,
                                 std::vector<std::uint8_t> payload) {
  const std::size_t n = payload.size();
  payload.resize(n + kAuthTrailerBytes);
  auth->Sign(channel, payload.data(), n, payload.data() + n);
  return payload;
}

std::vector<std::uint8_t> Encoded(const slb_lcm::trial_event_t& e) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(e.getEncodedSize()));
  e.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// The trailer as the header documents it, recomputed by Python's hmac module, and the signed
// message decoded by the generated Python bindings as if it had none.
TEST(MessageAuth, PythonsHmacAgreesAndTheGeneratedDecoderReadsTheSignedMessage) {
  const LabKey key = KeyOf(3);
  MessageAuth auth(key, 0x0102030405060708ULL);
  slb_lcm::trial_event_t e{};
  e.utime = 1234567;
  e.trial = 4;
  e.kind = "runner_alive";
  e.detail = "";
  e.sender = 1;
  e.session = 99;
  e.nonce = 77;
  e.seq = 5;
  const std::vector<std::uint8_t> msg = Signed(&auth, kTrialEventChannel, Encoded(e));
  testutil::TempDir dir;
  const std::string script = dir.File("check.py");
  testutil::WriteBytes(
      script,
      "import hashlib, hmac, sys, json\n"
      "import slb_lcm\n"
      "key, msg, channel = bytes.fromhex(sys.argv[1]), bytes.fromhex(sys.argv[2]), sys.argv[3]\n"
      "payload, head, tag = msg[:-52], msg[-52:-32], msg[-32:]\n"
      "mine = hmac.new(key, channel.encode() + b'\\0' + payload + head, hashlib.sha512).digest()[:32]\n"
      "e = slb_lcm.trial_event_t.decode(msg)\n"
      "print(json.dumps({'mac_ok': hmac.compare_digest(mine, tag), 'magic': head[:4].decode(),\n"
      "  'sender': int.from_bytes(head[4:12], 'big'), 'seq': int.from_bytes(head[12:20], 'big'),\n"
      "  'event': [e.utime, e.trial, e.kind, e.session, e.nonce, e.seq]}))\n");
  const auto r = slb::testing::RunCommand("PYTHONPATH=" SLB_LCM_PYTHON_DIR " " SLB_PYTHON3 " " + script +
                                          " " + Hex(key.bytes.data(), key.bytes.size()) + " " +
                                          Hex(msg.data(), msg.size()) + " " + kTrialEventChannel);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["mac_ok"].get<bool>());
  EXPECT_EQ(j["magic"], "SLB1");
  EXPECT_EQ(j["sender"].get<std::uint64_t>(), 0x0102030405060708ULL);
  EXPECT_EQ(j["seq"].get<std::uint64_t>(), 1u);
  EXPECT_EQ(j["event"], (nlohmann::json{1234567, 4, "runner_alive", 99, 77, 5}));
}

TEST(MessageAuth, VerifiesItsOwnAndRefusesUnsignedForeignTamperedReplayedAndMoved) {
  MessageAuth signer(KeyOf(1)), receiver(KeyOf(1)), stranger(KeyOf(2));
  receiver.Count(kTreadmillCommandChannel);
  slb_lcm::trial_event_t e{};
  e.kind = "trial_end";
  const std::vector<std::uint8_t> payload = Encoded(e);
  const std::vector<std::uint8_t> good = Signed(&signer, kTreadmillCommandChannel, payload);
  std::size_t n = 0;
  ASSERT_TRUE(receiver.Verify(kTreadmillCommandChannel, good.data(), good.size(), &n));
  EXPECT_EQ(n, payload.size());
  // The same bytes again: replayed.
  EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, good.data(), good.size(), &n));
  EXPECT_EQ(receiver.last_fault(), AuthFault::kReplayed);
  // Unsigned: the payload alone, and a payload shorter than a trailer.
  EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, payload.data(), payload.size(), &n));
  EXPECT_EQ(receiver.last_fault(), AuthFault::kUnsigned);
  EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, payload.data(), 10, &n));
  EXPECT_EQ(receiver.last_fault(), AuthFault::kUnsigned);
  // Another key.
  const std::vector<std::uint8_t> foreign = Signed(&stranger, kTreadmillCommandChannel, payload);
  EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, foreign.data(), foreign.size(), &n));
  EXPECT_EQ(receiver.last_fault(), AuthFault::kBadMac);
  // Signed for the belt's status, sent as its command (the same type): refused.
  const std::vector<std::uint8_t> moved = Signed(&signer, kTreadmillStatusChannel, payload);
  EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, moved.data(), moved.size(), &n));
  EXPECT_EQ(receiver.last_fault(), AuthFault::kBadMac);
  // Every single byte changed (payload, magic, sender, sequence number, tag): refused.
  const std::vector<std::uint8_t> fresh = Signed(&signer, kTreadmillCommandChannel, payload);
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    std::vector<std::uint8_t> t = fresh;
    t[i] ^= 0x01;
    EXPECT_FALSE(receiver.Verify(kTreadmillCommandChannel, t.data(), t.size(), &n)) << "byte " << i;
  }
  // ... and the untouched message still goes through (the tampered copies left no trace).
  EXPECT_TRUE(receiver.Verify(kTreadmillCommandChannel, fresh.data(), fresh.size(), &n));
  const nlohmann::json j = ToJson(&receiver);
  EXPECT_EQ(j["verified"], 2);
  const nlohmann::json c = j["refused_by_channel"][kTreadmillCommandChannel];
  EXPECT_EQ(c["replayed"], 1);
  EXPECT_EQ(c["unsigned"].get<long>() + c["bad_mac"].get<long>(), 3 + static_cast<long>(fresh.size()) + 1);
  EXPECT_EQ(j["refused"].get<long>(), 4 + static_cast<long>(fresh.size()) + 1);
  EXPECT_EQ(ToJson(nullptr), (nlohmann::json{{"insecure", true}}));
}

// The 1 kHz loops sign and verify every message: neither allocates (the counts per channel are
// made at the subscription, the window is fixed storage).
TEST(MessageAuth, SignAndVerifyAllocateNothing) {
  MessageAuth signer(KeyOf(1)), receiver(KeyOf(1));
  receiver.Count(kArmStatusChannel);
  std::vector<std::uint8_t> msg(191 + kAuthTrailerBytes, 0x11);
  std::size_t n = 0;
  long verified = 0;
  std::int64_t allocations = 0;
  {
    testing::ScopedAllocCounter count;
    for (int i = 0; i < 1000; ++i) {
      signer.Sign(kArmStatusChannel, msg.data(), 191, msg.data() + 191);
      verified += receiver.Verify(kArmStatusChannel, msg.data(), msg.size(), &n) ? 1 : 0;
      verified -= receiver.Verify(kArmStatusChannel, msg.data(), msg.size(), &n) ? 1 : 0;  // the replay
    }
    allocations = count.count();
  }
  EXPECT_EQ(verified, 1000);
  EXPECT_EQ(allocations, 0);
}

// RFC 4303 §3.4.3: numbers above the top slide the window; inside it, each once; below it, never.
TEST(ReplayWindow, TakesEachNumberOnceWithinTheWindowAndNothingOlder) {
  ReplayWindow w;
  EXPECT_FALSE(w.Accept(7, 0));
  EXPECT_TRUE(w.Accept(7, 100));
  EXPECT_FALSE(w.Accept(7, 100));
  EXPECT_TRUE(w.Accept(7, 99));  // out of order, inside the window
  EXPECT_FALSE(w.Accept(7, 99));
  EXPECT_TRUE(w.Accept(7, 100 - ReplayWindow::kWindow + 1));  // the window's oldest slot
  EXPECT_FALSE(w.Accept(7, 100 - ReplayWindow::kWindow));     // just outside it
  EXPECT_TRUE(w.Accept(7, 1000));                             // a jump: the window moves
  EXPECT_FALSE(w.Accept(7, 101));
  EXPECT_TRUE(w.Accept(7, 999));
  EXPECT_TRUE(w.Accept(8, 5));  // another sender has its own window
  EXPECT_FALSE(w.Accept(8, 5));
  EXPECT_FALSE(w.Accept(7, 1000));
  // A full table forgets the sender heard from least recently, not the others.
  for (std::uint64_t s = 100; s < 100 + ReplayWindow::kSenders; ++s) {
    EXPECT_TRUE(w.Accept(s, 1));
    EXPECT_FALSE(w.Accept(7, 1000));  // 7 is heard (refused but heard): kept
  }
  EXPECT_FALSE(w.Accept(101, 1));
}

// The bus on a real socket, each of the lab's channels: what a key holder sends arrives (without
// its trailer); what anyone else sends, or replays, or changes, is refused and counted.
std::string PrivateUrl() {
  return "udpm://239.255.76.67:" + std::to_string(12000 + static_cast<int>(getpid() % 1000)) + "?ttl=0";
}

struct Collect final : MessageSink {
  std::vector<std::vector<std::uint8_t>> got;
  void Deliver(const void* data, std::uint32_t size) override {
    const auto* p = static_cast<const std::uint8_t*>(data);
    got.emplace_back(p, p + size);
  }
  void Refuse(DatagramFault) override {}
};

// Captures the raw (signed) bytes of the channels it listens to, as a sniffer's liblcm would.
struct Sniffer {
  std::map<std::string, std::vector<std::vector<std::uint8_t>>> seen;
  void On(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    seen[channel].emplace_back(p, p + rb->data_size);
  }
};

void Pump(Bus* bus, lcm::LCM* sniffer_lcm, int ms) {
  for (int i = 0; i < ms; ++i) {
    bus->HandleReady();
    if (sniffer_lcm != nullptr) sniffer_lcm->handleTimeout(0);
    usleep(1000);
  }
  bus->HandleReady();
}

TEST(AuthenticatedBus, EveryChannelRefusesSpoofedForeignReplayedAndTamperedMessages) {
  const std::string url = PrivateUrl();
  const std::vector<std::string> channels = {
      kMocapChannel,     kForcePlateChannel, kTreadmillStatusChannel, kTreadmillCommandChannel,
      kButtonChannel,    kArmStatusChannel,  kArmCommandChannel,      kControllerStatusChannel,
      kTrialEventChannel};
  Bus receiver(url, KeyOf(1)), sender(url, KeyOf(1)), stranger(url, KeyOf(9));
  lcm::LCM spoofer(url);  // no key at all: what LCM itself sends
  ASSERT_TRUE(spoofer.good());
  Sniffer sniff;
  for (const std::string& c : channels) spoofer.subscribe(c, &Sniffer::On, &sniff);
  std::map<std::string, Collect> sinks;
  for (const std::string& c : channels) receiver.Subscribe(c, &sinks[c]);
  const std::vector<std::uint8_t> payload = {0xde, 0xad, 0xbe, 0xef, 1, 2, 3, 4, 5, 6, 7, 8};
  for (const std::string& c : channels) {
    ASSERT_TRUE(sender.Publish(c, payload.data(), payload.size()));
    ASSERT_TRUE(stranger.Publish(c, payload.data(), payload.size()));
    spoofer.publish(c, payload.data(), static_cast<unsigned>(payload.size()));
  }
  Pump(&receiver, &spoofer, 100);
  for (const std::string& c : channels) {
    ASSERT_EQ(sinks[c].got.size(), 1u) << c << ": the key holder's message, and only it";
    EXPECT_EQ(sinks[c].got[0], payload) << c << ": delivered without its trailer";
  }
  // The sniffer replays each signed message it saw, and a copy with one byte changed.
  for (const std::string& c : channels) {
    ASSERT_FALSE(sniff.seen[c].empty()) << c;
    for (const std::vector<std::uint8_t>& m : sniff.seen[c]) {
      spoofer.publish(c, m.data(), static_cast<unsigned>(m.size()));
      std::vector<std::uint8_t> t = m;
      t[2] ^= 0x40;
      spoofer.publish(c, t.data(), static_cast<unsigned>(t.size()));
    }
  }
  Pump(&receiver, nullptr, 100);
  const nlohmann::json j = ToJson(receiver.auth());
  for (const std::string& c : channels) {
    EXPECT_EQ(sinks[c].got.size(), 1u) << c << ": nothing more was delivered";
    const nlohmann::json r = j["refused_by_channel"].value(c, nlohmann::json::object());
    EXPECT_GE(r.value("unsigned", 0), 2) << c << " " << r;  // the spoofer's own, and its replay
    EXPECT_GE(r.value("bad_mac", 0), 2) << c << " " << r;   // the stranger's, tampered copies
    EXPECT_GE(r.value("replayed", 0), 1) << c << " " << r;  // the key holder's, replayed
  }
}

}  // namespace
}  // namespace slb::comm
