// Tests of lib/ingest/lcm_import on logs written here with lcm::LogFile (LCM's own log writer):
// a trial's samples land in the database with their utimes and the trial's times and status from
// the trial events; every kind of bad input is counted and reported, never a crash: a mocap frame
// whose marker-name length is INT32_MIN (the packet that made lcm-gen's decoder read 2 GB past its
// buffer), a truncated force-plate payload, a trial_start whose detail is not JSON, an unknown stop
// reason, non-finite samples, unknown channels, another participant's trial, a log cut in the middle
// of an event; and files that are not logs at all get an error.
#include "ingest/lcm_import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "comm/channels.h"
#include "comm/trial_wire.h"
#include "common/error.h"
#include "model/study.h"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/force_plate_t.hpp"
#include "slb_lcm/mocap_frame_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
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

}  // namespace
}  // namespace slb::ingest
