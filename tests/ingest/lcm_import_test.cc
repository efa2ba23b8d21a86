// Tests of lib/ingest/lcm_import on logs written here with lcm::LogFile (LCM's own log writer):
// a trial's samples land in the database with their utimes and the trial's times and status from
// the trial events; every kind of bad input is counted and reported, never a crash: a mocap frame
// whose marker-name length is INT32_MIN (the packet that made lcm-gen's decoder read 2 GB past its
// buffer), a truncated force-plate payload, a trial_start whose detail is not JSON, an unknown stop
// reason, non-finite samples, unknown channels, another participant's trial, a log cut in the middle
// of an event; and files that are not logs at all get an error. Completeness (issue 22, as the
// live recorder counts it): a log from which 1 s of one stream is deleted (the deleted messages
// counted here, the reference) and a log with a second signed sender interleaved on one stream.
#include "ingest/lcm_import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "comm/channels.h"
#include "comm/message_auth.h"
#include "comm/trial_wire.h"
#include "common/error.h"
#include "model/study.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/force_plate_t.hpp"
#include "slb_lcm/mocap_frame_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
#include "store/completeness.h"
#include "store/sample_io.h"

namespace slb::ingest {
namespace {

namespace fs = std::filesystem;

class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : log_(path, "w") { EXPECT_TRUE(log_.good()); }
  template <typename Msg>
  void Write(const std::string& channel, const Msg& m) {
    std::vector<unsigned char> buf(m.getEncodedSize());
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    Raw(channel, buf);
  }
  /// `m` on `channel` signed by `auth` (comm/message_auth.h: the payload and its trailer).
  template <typename Msg>
  void Signed(const std::string& channel, const Msg& m, comm::MessageAuth* auth) {
    std::vector<unsigned char> buf = Encode(m);
    const std::size_t n = buf.size();
    buf.resize(n + comm::kAuthTrailerBytes);
    auth->Sign(channel, buf.data(), n, buf.data() + n);
    Raw(channel, buf);
  }
  void Raw(const std::string& channel, std::vector<unsigned char> bytes) {
    lcm::LogEvent e;
    e.timestamp = next_ts_ += 10;
    e.channel = channel;
    e.datalen = static_cast<int32_t>(bytes.size());
    e.data = bytes.data();
    log_.writeEvent(&e);
  }
  template <typename Msg>
  static std::vector<unsigned char> Encode(const Msg& m) {
    std::vector<unsigned char> buf(m.getEncodedSize());
    m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    return buf;
  }

 private:
  lcm::LogFile log_;
  std::int64_t next_ts_{1'000'000};
};

comm::TrialStart Start(int trial, const std::string& participant, model::Condition condition) {
  comm::TrialStart s;
  s.trial = trial;
  s.task = model::Task::kFrontalBow;
  s.condition = condition;
  s.participant = participant;
  s.height_m = 1.8;
  s.mass_kg = 70;
  return s;
}

slb_lcm::force_plate_t Plate(std::int64_t utime, int plate, double fz) {
  slb_lcm::force_plate_t m{};
  m.utime = utime;
  m.plate = static_cast<int16_t>(plate);
  m.origin[1] = plate == 0 ? 0.1 : -0.1;
  m.force[2] = fz;
  m.moment[0] = 0.02 * fz;
  return m;
}

slb_lcm::mocap_frame_t Frame(std::int64_t utime) {
  slb_lcm::mocap_frame_t m{};
  m.utime = utime;
  m.frame = utime / 10000;
  m.num_markers = 2;
  m.names = {"LHIP", "RHIP"};
  m.position = {{0.0, 0.1, 0.9}, {0.0, -0.1, 0.9}};
  m.occluded = {0, 1};
  return m;
}

// One HOnly trial of `seconds` at the lab's rates (comm/channels.h: 100 Hz motion capture, plates,
// belt and button), every message signed by `auth` when given; `drop(channel, t_us)` leaves a
// message out (counted in `*dropped`); `extra` (when given) adds a second sender's motion capture,
// 5 ms after each of the first's.
struct TrialLog {
  int trial{0};
  std::int64_t t0{0};
  double seconds{3.0};
  comm::MessageAuth* auth{nullptr};
  comm::MessageAuth* extra{nullptr};
  std::function<bool(const std::string&, std::int64_t)> drop = [](const std::string&, std::int64_t) {
    return false;
  };
};
int WriteTrial(LogWriter* w, const TrialLog& t) {
  int dropped = 0;
  const auto put = [&](const std::string& channel, const auto& m, std::int64_t utime) {
    if (t.drop(channel, utime - t.t0)) {
      ++dropped;
      return;
    }
    if (t.auth != nullptr)
      w->Signed(channel, m, t.auth);
    else
      w->Write(channel, m);
  };
  put(comm::kTrialEventChannel, comm::ToMessage(t.t0 - 1000, Start(t.trial, "P01", model::Condition::kHOnly)),
      t.t0 - 1000);
  put(comm::kTrialEventChannel, comm::MakeEvent(t.t0, t.trial, comm::kEventTreadmillOn, ""), t.t0 - 1000);
  const int n = static_cast<int>(std::lround(t.seconds * 100));
  for (int i = 0; i < n; ++i) {
    const std::int64_t u = t.t0 + 10'000 * i;
    put(comm::kMocapChannel, Frame(u), u);
    if (t.extra != nullptr) w->Signed(comm::kMocapChannel, Frame(u + 5000), t.extra);
    put(comm::kForcePlateChannel, Plate(u, 0, -400), u);
    put(comm::kForcePlateChannel, Plate(u, 1, -300), u);
    put(comm::kTreadmillStatusChannel, slb_lcm::treadmill_t{u, -0.039, 0.0, 0, 0, 0}, u);
    put(comm::kButtonChannel, slb_lcm::button_t{u, true, 0, 0, 0, 0}, u);
  }
  const std::int64_t end = t.t0 + static_cast<std::int64_t>(std::llround(t.seconds * 1e6));
  put(comm::kTrialEventChannel, comm::MakeEvent(end, t.trial, comm::kEventTrialEnd, "timeout"), t.t0 - 1000);
  return dropped;
}

const store::StreamCompleteness& Of(const std::vector<store::StreamCompleteness>& rows, store::Stream s) {
  for (const auto& r : rows)
    if (r.stream == s) return r;
  throw Error(std::string("no completeness row for ") + store::StreamTable(s));
}

class LcmImportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slb_lcm_import_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(LcmImportTest, ImportsATrialAndCountsEveryBadMessage) {
  const std::string log = Path("a.lcm");
  const std::int64_t t0 = 1'700'000'000'000'000;
  {
    LogWriter w(log);
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 - 500'000, Start(0, "P01", model::Condition::kHOnly)));
    w.Write(comm::kForcePlateChannel, Plate(t0 - 10'000, 0, -400));  // before treadmill_on: not recorded
    w.Write(comm::kTreadmillCommandChannel, slb_lcm::treadmill_t{t0, -0.04, 0.0, 0, 0, 0});
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0, 0, comm::kEventTreadmillOn, ""));
    for (int i = 0; i < 10; ++i) {
      const std::int64_t t = t0 + 10'000 * i;
      w.Write(comm::kForcePlateChannel, Plate(t, 0, -400));
      w.Write(comm::kForcePlateChannel, Plate(t, 1, -300));
      w.Write(comm::kMocapChannel, Frame(t));
      w.Write(comm::kTreadmillStatusChannel, slb_lcm::treadmill_t{t, -0.039, 0.0, 0, 0, 0});
      w.Write(comm::kButtonChannel, slb_lcm::button_t{t, i < 9, 0, 0, 0, 0});
    }
    // Hostile and broken packets.
    std::vector<unsigned char> hostile = LogWriter::Encode(Frame(t0 + 95'000));
    const std::size_t name_len_at = 8 + 8 + 8 + 2;  // hash, utime, frame, num_markers
    hostile[name_len_at] = 0x80;
    hostile[name_len_at + 1] = hostile[name_len_at + 2] = hostile[name_len_at + 3] = 0x00;
    w.Raw(comm::kMocapChannel, hostile);
    std::vector<unsigned char> truncated = LogWriter::Encode(Plate(t0 + 95'000, 0, -400));
    truncated.resize(truncated.size() - 5);
    w.Raw(comm::kForcePlateChannel, truncated);
    w.Raw(comm::kButtonChannel, {});  // empty payload
    w.Write(comm::kForcePlateChannel, Plate(t0 + 96'000, 0, std::numeric_limits<double>::quiet_NaN()));
    w.Write(comm::kForcePlateChannel, Plate(t0 + 96'000, 7, -400));  // plate index out of range
    w.Write("SOME_OTHER_CHANNEL", slb_lcm::treadmill_t{t0, 0, 0, 0, 0, 0});
    slb_lcm::trial_event_t bad_start = comm::MakeEvent(t0 + 97'000, 5, comm::kEventTrialStart, "{not json");
    w.Write(comm::kTrialEventChannel, bad_start);
    w.Write(comm::kTrialEventChannel,
            comm::MakeEvent(t0 + 100'000, 0, comm::kEventTrialEnd, "button_release"));
    // Another participant's trial: left out.
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 + 200'000, Start(1, "P02", model::Condition::kComp)));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0 + 210'000, 1, comm::kEventTreadmillOn, ""));
    w.Write(comm::kForcePlateChannel, Plate(t0 + 220'000, 0, -400));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0 + 230'000, 1, comm::kEventTrialEnd, "timeout"));
    // P01 again, trial 2: an unknown stop reason.
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 + 300'000, Start(2, "P01", model::Condition::kNoComp)));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0 + 310'000, 2, comm::kEventTreadmillOn, ""));
    w.Write(comm::kForcePlateChannel, Plate(t0 + 320'000, 0, -400));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0 + 330'000, 2, comm::kEventTrialEnd, "tired"));
  }
  store::Database db(Path("a.db"));
  LcmImportOptions options;
  options.participant = "P01";
  options.software_version = "test";
  const LcmImportSummary s = ImportLcmLog(log, &db, options);
  ASSERT_EQ(s.trial_ids.size(), 2u);
  EXPECT_TRUE(s.participant_created);
  EXPECT_EQ(s.other_participant_trials, 1);
  EXPECT_EQ(s.channels.at(comm::kMocapChannel).malformed, 1);
  EXPECT_EQ(s.channels.at(comm::kForcePlateChannel).malformed, 3);  // truncated, NaN, plate 7
  EXPECT_EQ(s.channels.at(comm::kButtonChannel).malformed, 1);
  EXPECT_EQ(s.channels.at(comm::kTrialEventChannel).malformed, 2);  // bad JSON, unknown stop reason
  EXPECT_EQ(s.channels.at("SOME_OTHER_CHANNEL").messages, 1);
  EXPECT_EQ(s.channels.at(comm::kForcePlateChannel).stored, 21);  // 20 in trial 0, 1 in trial 2
  EXPECT_EQ(s.channels.at(comm::kMocapChannel).stored, 20);       // 10 frames x 2 markers
  bool said_hostile = false;
  for (const std::string& p : s.problems)
    said_hostile = said_hostile || p.find(comm::kMocapChannel) != std::string::npos;
  EXPECT_TRUE(said_hostile);

  const store::Trial t = db.GetTrial(s.trial_ids[0]);
  EXPECT_EQ(t.spec.task, model::Task::kFrontalBow);
  EXPECT_EQ(t.spec.condition, model::Condition::kHOnly);
  EXPECT_EQ(t.spec.idx, 0);
  EXPECT_EQ(t.status, model::TrialStatus::kCompleted);
  EXPECT_EQ(t.stop_reason, model::StopReason::kButtonRelease);
  EXPECT_EQ(t.spec.start_utime, t0);
  EXPECT_NEAR(*t.duration_s, 0.1, 1e-12);
  const auto plates = store::ReadForcePlate(&db, t.id);
  ASSERT_EQ(plates.size(), 20u);
  EXPECT_EQ(plates.front().utime, t0);
  EXPECT_EQ(plates[1].plate, 1);
  EXPECT_DOUBLE_EQ(plates[1].force_n[2], -300);
  EXPECT_DOUBLE_EQ(plates[1].moment_nm[0], -6);
  const auto frames = store::ReadMocapFrames(&db, t.id);
  ASSERT_EQ(frames.size(), 10u);
  EXPECT_TRUE(frames[3].markers[1].occluded);
  EXPECT_DOUBLE_EQ(frames[3].markers[0].position_m[1], 0.1);
  const auto belt = store::ReadTreadmill(&db, t.id);
  ASSERT_EQ(belt.size(), 10u);
  EXPECT_DOUBLE_EQ(belt[0].commanded_mps, -0.04);
  EXPECT_DOUBLE_EQ(belt[0].measured_mps, -0.039);
  EXPECT_FALSE(store::ReadButton(&db, t.id).back().pressed);

  const store::Trial t2 = db.GetTrial(s.trial_ids[1]);
  EXPECT_EQ(t2.spec.condition, model::Condition::kNoComp);
  EXPECT_EQ(t2.status, model::TrialStatus::kIncomplete);  // unknown stop reason: not claimed completed
  EXPECT_EQ(t2.stop_reason, model::StopReason::kFault);
  EXPECT_EQ(db.GetParticipant("P01")->height_m, 1.8);
}

TEST_F(LcmImportTest, ALogCutShortKeepsWhatItHas) {
  const std::string log = Path("cut.lcm");
  const std::int64_t t0 = 1'700'000'000'000'000;
  {
    LogWriter w(log);
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 - 1000, Start(0, "P01", model::Condition::kComp)));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0, 0, comm::kEventTreadmillOn, ""));
    for (int i = 0; i < 50; ++i) w.Write(comm::kForcePlateChannel, Plate(t0 + 10'000 * i, 0, -500));
  }
  fs::resize_file(log, fs::file_size(log) - 20);  // the last event is cut in the middle
  store::Database db(Path("cut.db"));
  LcmImportOptions options;
  options.participant = "P01";
  // Issue 22 finding 6: by default a damaged log is an error naming the byte, and nothing is written.
  try {
    ImportLcmLog(log, &db, options);
    ADD_FAILURE() << "a cut log was imported";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(log + ": damaged at byte "), std::string::npos) << what;
    EXPECT_NE(what.find("cut short by the end of the file"), std::string::npos) << what;
    EXPECT_NE(what.find("nothing imported"), std::string::npos) << what;
  }
  EXPECT_TRUE(db.ListParticipants().empty());
  // --partial: what comes before the damage, the trial cut there incomplete.
  options.partial = true;
  const LcmImportSummary s = ImportLcmLog(log, &db, options);
  ASSERT_EQ(s.trial_ids.size(), 1u);
  const store::Trial t = db.GetTrial(s.trial_ids[0]);
  EXPECT_EQ(t.status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(t.stop_reason, model::StopReason::kFault);
  EXPECT_EQ(store::ReadForcePlate(&db, t.id).size(), 49u);
  EXPECT_EQ(db.IntegrityCheck(), "ok");
  // Where the log stops being whole, with the byte offset of the cut event (comm/lcm_log.h).
  EXPECT_EQ(s.damage.rfind("byte ", 0), 0u) << s.damage;
  EXPECT_NE(s.damage.find("cut short by the end of the file"), std::string::npos) << s.damage;
}

// Issue 22 finding 6: nothing imports as completed that is not whole. A log of trial events only
// (no sample) gave a completed trial with 0 samples; a flipped bit in trial_end's utime gave
// duration_s = 1.15e12 s; a marker 300 km away and a plate force of 1e36 N were stored; a reversed
// log (treadmill_on before trial_start) imported nothing with exit 0.
TEST_F(LcmImportTest, NothingIncompleteOrImplausibleImportsAsCompleted) {
  const std::string log = Path("odd.lcm");
  const std::int64_t t0 = 1'700'000'000'000'000;
  {
    LogWriter w(log);
    // Trial 0: events only.
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 - 1000, Start(0, "P01", model::Condition::kHOnly)));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0, 0, comm::kEventTreadmillOn, ""));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0 + 7'500'000, 0, comm::kEventTrialEnd, "timeout"));
    // Trial 1: samples, an absurd marker and plate, and a trial_end 1.15e12 s later (bit 60 flipped).
    const std::int64_t t1 = t0 + 10'000'000;
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t1 - 1000, Start(1, "P01", model::Condition::kHOnly)));
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t1, 1, comm::kEventTreadmillOn, ""));
    for (int i = 0; i < 10; ++i) {
      w.Write(comm::kMocapChannel, Frame(t1 + 10'000 * i));
      w.Write(comm::kForcePlateChannel, Plate(t1 + 10'000 * i, 0, -500));
    }
    slb_lcm::mocap_frame_t far = Frame(t1 + 100'000);
    far.position[0][0] = 3e5;  // 300 km
    w.Write(comm::kMocapChannel, far);
    w.Write(comm::kForcePlateChannel, Plate(t1 + 100'000, 0, -1e36));
    w.Write(comm::kTrialEventChannel,
            comm::MakeEvent(t1 + 7'500'000 + (std::int64_t{1} << 60), 1, comm::kEventTrialEnd, "timeout"));
  }
  store::Database db(Path("odd.db"));
  LcmImportOptions options;
  options.participant = "P01";
  const LcmImportSummary s = ImportLcmLog(log, &db, options);
  ASSERT_EQ(s.trial_ids.size(), 2u);
  const store::Trial empty = db.GetTrial(s.trial_ids[0]);
  EXPECT_EQ(empty.status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(empty.stop_reason, model::StopReason::kFault);
  const store::Trial absurd = db.GetTrial(s.trial_ids[1]);
  EXPECT_EQ(absurd.status, model::TrialStatus::kIncomplete);
  EXPECT_FALSE(absurd.duration_s.has_value());
  EXPECT_EQ(store::ReadMocapFrames(&db, absurd.id).size(), 10u);  // the far frame refused
  EXPECT_EQ(store::ReadForcePlate(&db, absurd.id).size(), 10u);   // the 1e36 N sample refused
  EXPECT_EQ(s.channels.at(comm::kMocapChannel).malformed, 1);
  EXPECT_EQ(s.channels.at(comm::kForcePlateChannel).malformed, 1);
  std::string all;
  for (const std::string& p : s.problems) all += p + "\n";
  EXPECT_NE(all.find("no motion-capture or force-plate sample stored"), std::string::npos) << all;
  EXPECT_NE(all.find("implausible trial duration (s)"), std::string::npos) << all;
  EXPECT_NE(all.find("implausible x (m) of marker 0: 300000"), std::string::npos) << all;
  EXPECT_NE(all.find("implausible plate force |F| (N): 1e+36"), std::string::npos) << all;

  // Reversed: treadmill_on before its trial_start. An error, nothing written.
  const std::string reversed = Path("reversed.lcm");
  {
    LogWriter w(reversed);
    w.Write(comm::kTrialEventChannel, comm::MakeEvent(t0, 0, comm::kEventTreadmillOn, ""));
    w.Write(comm::kForcePlateChannel, Plate(t0 + 10'000, 0, -500));
    w.Write(comm::kTrialEventChannel, comm::ToMessage(t0 + 20'000, Start(0, "P02", model::Condition::kHOnly)));
  }
  options.participant = "P02";
  try {
    ImportLcmLog(reversed, &db, options);
    ADD_FAILURE() << "a reversed log was imported";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nothing imported"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(db.GetParticipant("P02").has_value());
}

TEST_F(LcmImportTest, RefusesFilesThatAreNotLogsAndAbsentParticipants) {
  store::Database db(Path("b.db"));
  LcmImportOptions options;
  options.participant = "P01";
  std::ofstream(Path("text.lcm")) << "this is not an LCM log\n";
  EXPECT_THROW(ImportLcmLog(Path("text.lcm"), &db, options), Error);
  EXPECT_THROW(ImportLcmLog(Path("missing.lcm"), &db, options), Error);
  {
    LogWriter w(Path("other.lcm"));
    w.Write(comm::kTrialEventChannel, comm::ToMessage(1, Start(0, "P09", model::Condition::kHOnly)));
  }
  try {
    ImportLcmLog(Path("other.lcm"), &db, options);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("name: P09"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(db.ListParticipants().empty());  // nothing written
}

// 1 s of motion capture deleted from a 3 s trial (the frames from 1.0 s to 2.0 s, counted here as
// they are left out): the trial is stored incomplete, its stop reason kept, naming the stream, how
// many of how many arrived and the gap; a second trial of the same log, whole, is completed.
TEST_F(LcmImportTest, ASecondOfOneStreamMissingIsNotWhole) {
  const std::string log = Path("gap.lcm");
  const std::int64_t t0 = 1'700'000'000'000'000;
  int deleted = 0;
  {
    LogWriter w(log);
    TrialLog t;
    t.t0 = t0;
    t.drop = [](const std::string& channel, std::int64_t t_us) {
      return channel == comm::kMocapChannel && t_us >= 1'000'000 && t_us < 2'000'000;
    };
    deleted = WriteTrial(&w, t);
    TrialLog whole;
    whole.trial = 1;
    whole.t0 = t0 + 10'000'000;
    EXPECT_EQ(WriteTrial(&w, whole), 0);
  }
  ASSERT_EQ(deleted, 100);  // 1 s at 100 Hz
  store::Database db(Path("gap.db"));
  LcmImportOptions options;
  options.participant = "P01";
  const LcmImportSummary s = ImportLcmLog(log, &db, options);
  ASSERT_EQ(s.trials.size(), 2u);

  const store::Trial cut = db.GetTrial(s.trials[0].trial_id);
  EXPECT_EQ(cut.status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(s.trials[0].status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(cut.stop_reason, model::StopReason::kTimeout);  // what the log says happened, kept
  const auto rows = store::ReadCompleteness(&db, cut.id);
  ASSERT_EQ(rows.size(), store::kNumStreams);
  const store::StreamCompleteness& mocap = Of(rows, store::Stream::kMocap);
  EXPECT_EQ(mocap.expected, 300);  // 3 s x 100 Hz
  EXPECT_EQ(mocap.arrived, 300 - deleted);
  EXPECT_EQ(mocap.stored, 300 - deleted);
  EXPECT_EQ(mocap.gaps, 1);
  EXPECT_NEAR(mocap.longest_gap_ms, 10.0 * (deleted + 1), 1e-9);  // 0.99 s to 2.00 s
  EXPECT_NE(mocap.missing.find("200 of 300 expected messages arrived"), std::string::npos) << mocap.missing;
  EXPECT_NE(mocap.missing.find("a gap of 1010 ms"), std::string::npos) << mocap.missing;
  ASSERT_EQ(mocap.senders.size(), 1u);
  EXPECT_EQ(mocap.senders[0].sender_id, 0u);  // no key: the sender is unknown
  for (const auto& r : rows) {
    if (r.stream != store::Stream::kMocap) {
      EXPECT_EQ(r.missing, "") << store::StreamTable(r.stream);
    }
  }
  EXPECT_EQ(Of(rows, store::Stream::kForcePlate).expected, 600);  // two plates
  EXPECT_EQ(Of(rows, store::Stream::kForcePlate).arrived, 600);
  EXPECT_EQ(Of(rows, store::Stream::kArmStatus).expected, 0);  // HOnly: no arms
  const std::string named = std::string(store::StreamTable(store::Stream::kMocap)) + ": 200 of 300";
  EXPECT_NE(s.trials[0].not_whole.find(named), std::string::npos) << s.trials[0].not_whole;
  std::string all;
  for (const std::string& p : s.problems) all += p + "\n";
  EXPECT_NE(all.find("not whole: " + named), std::string::npos) << all;

  const store::Trial whole = db.GetTrial(s.trials[1].trial_id);
  EXPECT_EQ(whole.status, model::TrialStatus::kCompleted);
  EXPECT_EQ(s.trials[1].not_whole, "");
  const auto whole_rows = store::ReadCompleteness(&db, whole.id);
  ASSERT_EQ(whole_rows.size(), store::kNumStreams);
  EXPECT_EQ(Of(whole_rows, store::Stream::kMocap).arrived, 300);
  EXPECT_EQ(store::NotWholeText(whole_rows), "");
}

// With the lab key, a second sender's motion capture interleaved with the lab's: counted, not
// stored, and the trial is not whole, both senders named (their ids in the signed trailers).
TEST_F(LcmImportTest, ASecondSenderOnOneStreamIsNotWhole) {
  const std::string log = Path("two.lcm");
  comm::LabKey key;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(7 * i + 1);
  constexpr std::uint64_t kLab = 0x1111222233334444, kOther = 0x5555666677778888;
  comm::MessageAuth lab(key, kLab), other(key, kOther);
  {
    LogWriter w(log);
    TrialLog t;
    t.t0 = 1'700'000'000'000'000;
    t.auth = &lab;
    t.extra = &other;
    WriteTrial(&w, t);
  }
  store::Database db(Path("two.db"));
  LcmImportOptions options;
  options.participant = "P01";
  options.key = key;
  const LcmImportSummary s = ImportLcmLog(log, &db, options);
  ASSERT_EQ(s.trials.size(), 1u);
  const store::Trial t = db.GetTrial(s.trials[0].trial_id);
  EXPECT_EQ(t.status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(store::ReadMocapFrames(&db, t.id).size(), 300u);  // the lab's frames only
  const auto rows = store::ReadCompleteness(&db, t.id);
  const store::StreamCompleteness& mocap = Of(rows, store::Stream::kMocap);
  ASSERT_EQ(mocap.senders.size(), 2u);
  EXPECT_EQ(mocap.senders[0].sender_id, kLab);
  EXPECT_EQ(mocap.senders[0].messages, 300);
  EXPECT_EQ(mocap.senders[1].sender_id, kOther);
  EXPECT_EQ(mocap.senders[1].messages, 300);
  EXPECT_EQ(mocap.arrived, 300);
  EXPECT_NE(mocap.missing.find("2 senders"), std::string::npos) << mocap.missing;
  EXPECT_EQ(Of(rows, store::Stream::kForcePlate).senders.size(), 1u);
  const std::string& why = s.trials[0].not_whole;
  EXPECT_NE(why.find("sender 1111222233334444"), std::string::npos) << why;
  EXPECT_NE(why.find("sender 5555666677778888"), std::string::npos) << why;
  EXPECT_NE(why.find(comm::kMocapChannel), std::string::npos) << why;
}

}  // namespace
}  // namespace slb::ingest
