// Issue 19 through the real path: raw datagrams on a real multicast socket, against the real
// slb-lab, slb-controller and `slb session run --lab lcm` during a session of Comp trials (SERIAL:
// timing). Every round, on each of the nine channels, a well-formed LCM datagram (a packet just
// heard on that channel, its type hash overwritten so it decodes as nothing) is followed by a
// header-only datagram, then by another primer and one of the hostile cases below, in turn:
// LCM 1.3.1's receive thread reads the channel name of the header-only datagram from what the
// primer left in its buffer and hands its handler a size of -10 (the crash of issue 19), and
// crashes itself on the fragment whose offset wraps. The processes must live, keep their 1 kHz
// deadlines, refuse and count every case, and record every trial whole.
//   SLB_FUZZ_TRIALS (default 9) Comp trials of at most 7.5 s: about a minute of datagrams.
// SLB_TEST_APPS_DIR=<old build>/apps runs it against an older build (tests/support/lcm_test_bus.h).
#include <arpa/inet.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "comm/bus.h"
#include "comm/channels.h"
#include "comm/lcm_datagram.h"
#include "store/database.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/lcm_test_bus.h"
#include "tests/support/participant.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

// The unauthenticated bus (no lab key: SLB_INSECURE_NO_LAB_KEY=1): what this test measures lies
// behind the MAC (tests/lab/lab_key_safety_test.cc measures the key).
const slb::testing::WithoutLabKey kWithoutLabKey;


using Bytes = std::vector<std::uint8_t>;
using slb::testing::AppsDir;
using slb::testing::NowUs;
using slb::testing::Spawn;

const std::vector<std::string> kChannels = {
    comm::kMocapChannel,        comm::kForcePlateChannel, comm::kTreadmillStatusChannel,
    comm::kTreadmillCommandChannel, comm::kButtonChannel,  comm::kArmStatusChannel,
    comm::kArmCommandChannel,   comm::kControllerStatusChannel, comm::kTrialEventChannel};

void Be32(Bytes* b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void Be16(Bytes* b, std::uint16_t v) {
  b->push_back(static_cast<std::uint8_t>(v >> 8));
  b->push_back(static_cast<std::uint8_t>(v));
}
Bytes ShortHeader(std::uint32_t seq) {
  Bytes b;
  Be32(&b, comm::kLcmShortMagic);
  Be32(&b, seq);
  return b;
}
Bytes FragmentHeader(std::uint32_t seq, std::uint32_t size, std::uint32_t offset, std::uint16_t no, std::uint16_t n) {
  Bytes b;
  Be32(&b, comm::kLcmFragmentMagic);
  Be32(&b, seq);
  Be32(&b, size);
  Be32(&b, offset);
  Be16(&b, no);
  Be16(&b, n);
  return b;
}
void Append(Bytes* b, const std::string& s, bool nul) {
  b->insert(b->end(), s.begin(), s.end());
  if (nul) b->push_back(0);
}

// One hostile datagram for `channel`, of case `k`.
struct Case {
  const char* name;
  Bytes (*make)(const std::string& channel, std::uint32_t seq);
};
const std::vector<Case> kCases = {
    {"header only (8 bytes)", [](const std::string&, std::uint32_t s) { return ShortHeader(s); }},
    {"partial channel name, no NUL",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = ShortHeader(s);
       Append(&b, c.substr(0, c.size() / 2), false);
       return b;
     }},
    {"300 bytes, no NUL",
     [](const std::string&, std::uint32_t s) {
       Bytes b = ShortHeader(s);
       Append(&b, std::string(300, 'A'), false);
       return b;
     }},
    {"empty channel",
     [](const std::string&, std::uint32_t s) {
       Bytes b = ShortHeader(s);
       b.push_back(0);
       b.insert(b.end(), 64, 0x5a);
       return b;
     }},
    {"64-byte channel",
     [](const std::string&, std::uint32_t s) {
       Bytes b = ShortHeader(s);
       Append(&b, std::string(64, 'C'), true);
       return b;
     }},
    {"wrong magic",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = ShortHeader(s);
       b[0] = 'X';
       Append(&b, c, true);
       b.insert(b.end(), 40, 1);
       return b;
     }},
    {"5 bytes", [](const std::string&, std::uint32_t) { return Bytes{'L', 'C', '0', '2', 0}; }},
    {"fragment of 12 bytes",
     [](const std::string&, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 1000, 0, 0, 2);
       b.resize(12);
       return b;
     }},
    {"fragment count 0",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 1000, 0, 0, 0);
       Append(&b, c, true);
       b.insert(b.end(), 100, 2);
       return b;
     }},
    {"fragment number above its count",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 1000, 0, 9, 2);
       Append(&b, c, true);
       b.insert(b.end(), 100, 2);
       return b;
     }},
    {"message of 4 GB",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 0xFFFFFFFFu, 0, 0, 65535);
       Append(&b, c, true);
       b.insert(b.end(), 1000, 3);
       return b;
     }},
    {"fragment offset 0xFFFFFF00 (kills liblcm)",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 1000, 0xFFFFFF00u, 0, 2);
       Append(&b, c, true);
       b.insert(b.end(), 512, 4);
       return b;
     }},
    {"fragment without its first",
     [](const std::string&, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 3000, 1400, 1, 3);
       b.insert(b.end(), 1400, 5);
       return b;
     }},
    {"first fragment, never finished",
     [](const std::string& c, std::uint32_t s) {
       Bytes b = FragmentHeader(s, 500000, 0, 0, 400);
       Append(&b, c, true);
       b.insert(b.end(), 1200, 6);
       return b;
     }},
};

class RawSender {
 public:
  explicit RawSender(const std::string& url) : fd_(socket(AF_INET, SOCK_DGRAM, 0)) {
    const comm::UdpmAddress a = comm::ParseUdpmUrl(url);
    unsigned char ttl = 0;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, 1);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<std::uint16_t>(a.port));
    inet_pton(AF_INET, a.group.c_str(), &to_.sin_addr);
  }
  ~RawSender() { close(fd_); }
  void Send(const Bytes& d) {
    if (sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) >= 0) ++sent_;
  }
  long sent() const { return sent_; }

 private:
  int fd_;
  sockaddr_in to_{};
  long sent_{0};
};

// The latest packet heard on each channel, kept as a primer with its type hash spoilt.
class Primers : public comm::MessageSink {
 public:
  explicit Primers(std::string channel) : channel_(std::move(channel)) {}
  void Deliver(const void* data, std::uint32_t size) override {
    const auto* p = static_cast<const std::uint8_t*>(data);
    payload_.assign(p, p + size);
    // The fingerprint set to 0xDEAD...: decodes as no type (and our own primers, heard back, stay so).
    if (payload_.size() >= 8) payload_[0] = 0xde, payload_[1] = 0xad;
  }
  void Refuse(comm::DatagramFault) override {}
  Bytes Datagram(std::uint32_t seq) const {
    Bytes b = ShortHeader(seq);
    Append(&b, channel_, true);
    if (payload_.empty()) b.insert(b.end(), 64, 0x11);
    b.insert(b.end(), payload_.begin(), payload_.end());
    return b;
  }

 private:
  std::string channel_;
  Bytes payload_;
};

double Scalar(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  double v = -1;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    v = sqlite3_column_double(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

bool Alive(pid_t pid) {
  int status = 0;
  return waitpid(pid, &status, WNOHANG) == 0;
}

int Trials() {
  const char* env = std::getenv("SLB_FUZZ_TRIALS");
  return std::clamp(env != nullptr ? std::atoi(env) : 9, 1, 100);
}

TEST(DatagramFuzz, TheLabsProcessesSurviveHostileDatagramsDuringACompSession) {
  const std::string url = slb::testing::SafetyUrl(15200, 0);
  testutil::TempDir dir;
  const std::string protocol = dir.File("comp.toml");
  {
    std::ofstream f(protocol);
    f << "name = \"fuzz\"\ndescription = \"Comp trials under hostile datagrams\"\nconditions = [\"Comp\"]\n"
      << "trials_per_condition = " << Trials() << "\nmax_duration = 7.5\nrest = 0\ncountdown = 0\n"
      << "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n[treadmill]\nspeed = 0.04\ndirection = \"backward\"\n"
      << "[stop_rules]\nbutton_release = true\nfoot_lift = true\n"
      << "[[tasks]]\nname = \"frontal_bow\"\nstance = \"feet side by side\"\ndescription = \"bow\"\n";
  }
  const std::string db_path = dir.File("study.db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0",
                           "--summary-json"},
                          dir.File("lab.json"));
  const pid_t ctl = Spawn({AppsDir() + "slb-controller/slb-controller", "--session", "--lcm-url", url, "--duration",
                           "0", "--summary-json"},
                          dir.File("ctl.json"));
  comm::Bus listen(url);  // our own receiver: the test's killer fragments do not kill the test
  std::vector<std::unique_ptr<Primers>> primers;
  for (const std::string& c : kChannels) {
    primers.push_back(std::make_unique<Primers>(c));
    listen.Subscribe(c, primers.back().get());
  }
  usleep(500000);
  // The experimenter's Enter for each trial (--yes is refused with --lab lcm), with a spare one
  // per trial for a retry after a fault.
  slb::testutil::WriteBytes(dir.File("enters.txt"),
                            std::string(static_cast<std::size_t>(2 * Trials()), '\n'));
  const pid_t runner = Spawn({AppsDir() + "slb/slb", "session", "run", "--db", db_path, "--participant",
                              "P01", "--protocol", protocol, "--lab", "lcm", "--lcm-url", url},
                             dir.File("runner.out"), dir.File("enters.txt"));
  RawSender send(url);
  std::map<std::string, long> per_case;
  long rounds = 0;
  std::uint32_t seq = 1;
  const std::int64_t t0 = NowUs();
  bool runner_done = false;
  int runner_status = 0;
  while (!runner_done && NowUs() - t0 < 240e6) {
    const Case& k = kCases[static_cast<std::size_t>(rounds) % kCases.size()];
    for (std::size_t c = 0; c < kChannels.size(); ++c) {
      send.Send(primers[c]->Datagram(seq++));
      send.Send(kCases[0].make(kChannels[c], seq++));  // the header-only pair, every round
      send.Send(primers[c]->Datagram(seq++));
      send.Send(k.make(kChannels[c], seq++));
      per_case[kCases[0].name] += 1;
      per_case[k.name] += 1;
    }
    ++rounds;
    listen.HandleReady(2000);
    usleep(20000);  // 50 rounds a second: 1800 datagrams/s
    if (waitpid(runner, &runner_status, WNOHANG) == runner) runner_done = true;
  }
  const double fuzz_s = (NowUs() - t0) * 1e-6;
  EXPECT_TRUE(runner_done) << "the session did not end";
  EXPECT_TRUE(Alive(lab)) << "slb-lab died";
  EXPECT_TRUE(Alive(ctl)) << "slb-controller died";
  kill(lab, SIGTERM);
  kill(ctl, SIGTERM);
  int status = 0;
  waitpid(lab, &status, 0);
  waitpid(ctl, &status, 0);
  const std::string runner_out = slb::testutil::ReadBytes(dir.File("runner.out"));
  EXPECT_TRUE(WIFEXITED(runner_status) && WEXITSTATUS(runner_status) == 0) << runner_out;

  std::printf("%.1f s of hostile datagrams, %ld rounds, %ld datagrams sent (half of them primers):\n", fuzz_s,
              rounds, send.sent());
  for (const auto& [name, n] : per_case) std::printf("  %-44s %6ld\n", name.c_str(), n);
  const nlohmann::json lab_summary = slb::testing::ReadSummaryJson(dir.File("lab.json"));
  const nlohmann::json ctl_summary = slb::testing::ReadSummaryJson(dir.File("ctl.json"));
  ASSERT_FALSE(lab_summary.is_discarded()) << slb::testutil::ReadBytes(dir.File("lab.json"));
  ASSERT_FALSE(ctl_summary.is_discarded()) << slb::testutil::ReadBytes(dir.File("ctl.json"));
  for (const auto& [who, s] : {std::pair{"slb-lab", lab_summary}, std::pair{"slb-controller", ctl_summary}}) {
    std::printf("%s: datagrams %s\n  dropped messages %s, overruns %s in %.1f s\n", who,
                s["datagrams"].dump().c_str(), s["dropped_messages"].dump().c_str(), s["overruns"].dump().c_str(),
                s["seconds"].get<double>());
    // Everything hostile that names no channel, or a channel it listens to, is refused by reason.
    const nlohmann::json& by = s["datagrams"]["refused_by_reason"];
    for (const char* key : {"no_channel", "empty_channel", "channel_too_long", "bad_magic", "too_short",
                            "fragment_header", "fragment_orphan"})
      EXPECT_GT(by.value(key, 0), 0) << who << ": " << key;
    // 1 kHz deadlines: at most 1 % of the ticks late.
    EXPECT_LE(s["overruns"].get<double>(), 0.01 * 1000.0 * s["seconds"].get<double>()) << who;
  }
  std::printf("slb-controller steps: %s\n", ctl_summary["step_us"].dump().c_str());

  // Every trial recorded whole: completed, with its streams at their rates.
  const double trials = Scalar(db_path, "SELECT COUNT(*) FROM trials WHERE status = 'completed'");
  EXPECT_EQ(trials, Trials()) << runner_out;
  const double seconds = Scalar(db_path, "SELECT SUM(duration_s) FROM trials WHERE status = 'completed'");
  const double frames = Scalar(db_path, "SELECT COUNT(DISTINCT trial_id || '/' || frame) FROM mocap_samples");
  const double plates = Scalar(db_path, "SELECT COUNT(*) FROM force_plate_samples");
  const double arm = Scalar(db_path, "SELECT COUNT(*) FROM arm_status_samples");
  const double commands = Scalar(db_path, "SELECT COUNT(*) FROM arm_command_samples");
  std::printf("recorded: %.0f trials, %.2f s; %.0f mocap frames (%.1f Hz), %.0f plate rows, %.0f arm status rows "
              "(%.0f Hz), %.0f arm commands\n",
              trials, seconds, frames, frames / seconds, plates, arm, arm / seconds, commands);
  EXPECT_NEAR(frames / seconds, 100.0, 5.0) << "mocap frames lost";
  EXPECT_NEAR(arm / seconds, 2000.0, 100.0) << "arm status lost (2 arms at 1 kHz)";
  EXPECT_GT(commands / seconds, 1800.0) << "the controller's commands were not recorded at 1 kHz per arm";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "ok");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

}  // namespace
}  // namespace slb::lab
