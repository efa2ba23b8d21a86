// Round trip of every sample stream, written through the Recorder (the production path) and read
// back with the Read* functions: every field, bit-exact, in time order. And what is stored, read
// with plain SQL column by column under the schema's names (SCHEMA.md), against the values the
// test set: a pair of columns swapped in sample_io.cc's one list (which builds both the INSERT and
// the SELECT, so a round trip cannot see it) fails here.
#include "store/sample_io.h"

#include <sqlite3.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "common/error.h"
#include "model/study.h"
#include "store/database.h"
#include "store/recorder.h"
#include "tests/store/test_util.h"

namespace slb::store {
namespace {

class SampleIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = std::make_unique<Database>(dir_.File("io.db"));
    db_->AddParticipant({"P01", 1.74, 73.7, 30.0, "M", ""});
    session_ = db_->CreateSession({"P01", "balance_study", "", "0.1.0", "virtual", std::nullopt});
    TrialSpec spec;
    spec.session_id = session_;
    spec.task = model::Task::kFrontalBow;
    spec.condition = model::Condition::kComp;
    trial_ = db_->StartTrial(spec);
  }
  double R() { return dist_(rng_); }

  testing::TempDir dir_;
  std::unique_ptr<Database> db_;
  int64_t session_{0};
  int64_t trial_{0};
  std::mt19937_64 rng_{7};
  std::uniform_real_distribution<double> dist_{-3.0, 3.0};
};

template <std::size_t N>
void ExpectSame(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) EXPECT_EQ(a[i], b[i]) << "element " << i;
}

// A stored row as column name -> value (NULL as NaN; the test's integers are exact in a double).
using ColumnValues = std::map<std::string, double>;

// Every row of `table` for `trial_id`, in time then insertion order, by plain SQL through SQLite's
// own API (`SELECT *`: every column the table has, named as SCHEMA.md names it), trial_id left out.
std::vector<ColumnValues> StoredRows(const std::string& file, const std::string& table, int64_t trial_id) {
  sqlite3* db = nullptr;
  std::vector<ColumnValues> rows;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot open " << file;
    sqlite3_close(db);
    return rows;
  }
  const std::string sql = "SELECT * FROM " + table + " WHERE trial_id = ? ORDER BY utime, rowid";
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << sql << ": " << sqlite3_errmsg(db);
  } else {
    sqlite3_bind_int64(st, 1, trial_id);
    while (sqlite3_step(st) == SQLITE_ROW) {
      ColumnValues row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const std::string name = sqlite3_column_name(st, c);
        if (name == "trial_id") continue;
        row[name] = sqlite3_column_type(st, c) == SQLITE_NULL ? std::nan("") : sqlite3_column_double(st, c);
      }
      rows.push_back(std::move(row));
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

// "q" and {a, b, c} -> q1 = a, q2 = b, q3 = c (the schema's numbered columns).
template <std::size_t N>
void Numbered(ColumnValues* row, const std::string& prefix, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) (*row)[prefix + std::to_string(i + 1)] = values[i];
}
// "origin_" and {a, b, c} -> origin_x = a, origin_y = b, origin_z = c.
template <std::size_t N>
void Axes(ColumnValues* row, const std::string& prefix, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) (*row)[prefix + "xyz"[i]] = values[i];
}

ColumnValues Columns(const MocapSample& m) {
  ColumnValues r{
      {"utime", m.utime}, {"frame", m.frame}, {"marker_id", m.marker_id}, {"occluded", m.occluded}};
  Axes(&r, "", m.position_m);  // NaN when occluded: stored NULL
  return r;
}
ColumnValues Columns(const ForcePlateSample& f) {
  ColumnValues r{{"utime", f.utime}, {"plate", f.plate}};
  Axes(&r, "f", f.force_n);
  Axes(&r, "m", f.moment_nm);
  Axes(&r, "origin_", f.origin_m);
  return r;
}
ColumnValues Columns(const TreadmillSample& t) {
  return {{"utime", t.utime}, {"commanded_mps", t.commanded_mps}, {"measured_mps", t.measured_mps}};
}
ColumnValues Columns(const ButtonSample& b) { return {{"utime", b.utime}, {"pressed", b.pressed}}; }
ColumnValues Columns(const ArmStatusSample& a) {
  ColumnValues r{{"utime", a.utime}, {"arm", a.arm}};
  Numbered(&r, "q", a.q_rad);
  Numbered(&r, "qd", a.qd_rad_s);
  Numbered(&r, "tau", a.tau_nm);
  return r;
}
ColumnValues Columns(const ArmCommandSample& a) {
  ColumnValues r{{"utime", a.utime}, {"arm", a.arm}, {"flags", a.flags}};
  Numbered(&r, "q", a.q_rad);
  Numbered(&r, "qd", a.qd_rad_s);
  Numbered(&r, "qdd", a.qdd_rad_s2);
  return r;
}
ColumnValues Columns(const ControllerSample& c) {
  ColumnValues r{{"utime", c.utime},
                 {"mode", c.mode},
                 {"flags", c.flags},
                 {"k_f", c.k_f},
                 {"solve_us", c.solve_us},
                 {"iterations", c.iterations},
                 {"kkt_residual", c.kkt_residual},
                 {"overruns", c.overruns}};
  Axes(&r, "com_", c.com_m);
  Axes(&r, "sup_", c.sup_m);
  Axes(&r, "hcom_", c.hcom_m);
  return r;
}

// The stored rows of `table` are `set`, column by column under the schema's names, bit-exact;
// the table has no column the test does not know.
template <class Sample>
void ExpectStoredByName(const std::string& file, const std::string& table, int64_t trial_id,
                        const std::vector<Sample>& set) {
  const std::vector<ColumnValues> stored = StoredRows(file, table, trial_id);
  ASSERT_EQ(stored.size(), set.size()) << table;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const ColumnValues want = Columns(set[i]);
    ASSERT_EQ(stored[i].size(), want.size()) << table << ": the table's columns are not the test's";
    for (const auto& [name, value] : want) {
      const auto it = stored[i].find(name);
      ASSERT_NE(it, stored[i].end()) << table << ": no column " << name;
      if (std::isnan(value)) {
        EXPECT_TRUE(std::isnan(it->second)) << table << " row " << i << " " << name;
      } else {
        EXPECT_EQ(it->second, value) << table << " row " << i << " " << name;
      }
    }
  }
}

TEST_F(SampleIoTest, EveryStreamRoundTripsThroughTheRecorder) {
  const int64_t lasi = db_->MarkerId("LASI");
  const int64_t rasi = db_->MarkerId("RASI");
  std::vector<MocapSample> mocap;
  std::vector<ForcePlateSample> plates;
  std::vector<TreadmillSample> belts;
  std::vector<ButtonSample> buttons;
  std::vector<ArmStatusSample> status;
  std::vector<ArmCommandSample> commands;
  std::vector<ControllerSample> controller;
  for (int i = 0; i < 200; ++i) {
    const int64_t utime = 1'000'000 + 10'000 * i;
    for (const int64_t marker : {lasi, rasi}) {
      MocapSample m{trial_, utime, i, marker, {R(), R(), R()}, false};
      if (marker == rasi && i % 7 == 3) {  // occluded: no position
        m.occluded = true;
        m.position_m = {std::nan(""), std::nan(""), std::nan("")};
      }
      mocap.push_back(m);
    }
    for (int plate = 0; plate < 2; ++plate) {
      plates.push_back({trial_, utime, plate, {R(), R(), 700 + R()}, {R(), R(), R()}, {0.3 * plate, 0, 0}});
    }
    belts.push_back({trial_, utime, -0.04, -0.04 + 1e-3 * R()});
    buttons.push_back({trial_, utime, i < 150});
    for (int arm = 0; arm < 2; ++arm) {
      ArmStatusSample s{trial_, utime, arm, {}, {}, {}};
      ArmCommandSample c{trial_, utime, arm, {}, {}, {}, i % 3};
      for (auto& v : s.q_rad) v = R();
      for (auto& v : s.qd_rad_s) v = R();
      for (auto& v : s.tau_nm) v = 10 * R();
      for (auto& v : c.q_rad) v = R();
      for (auto& v : c.qd_rad_s) v = R();
      for (auto& v : c.qdd_rad_s2) v = R();
      status.push_back(s);
      commands.push_back(c);
    }
    ControllerSample c;
    c.trial_id = trial_;
    c.utime = utime;
    c.mode = 2;
    c.flags = i % 16;
    c.k_f = std::abs(R());
    c.com_m = {R(), R()};
    c.sup_m = {R(), R()};
    c.hcom_m = {R(), R()};
    c.solve_us = 20 + R();
    c.iterations = i % 9;
    c.kkt_residual = 1e-9 * std::abs(R());
    c.overruns = i / 50;
    controller.push_back(c);
  }
  {
    Recorder recorder(db_.get());
    // Interleave the streams as the producers would.
    for (const auto& s : mocap) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : plates) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : belts) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : buttons) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : status) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : commands) ASSERT_TRUE(recorder.Push(s));
    for (const auto& s : controller) ASSERT_TRUE(recorder.Push(s));
    recorder.Close();
    const auto stats = recorder.GetStats();
    for (std::size_t k = 0; k < kNumStreams; ++k) {
      EXPECT_EQ(stats.written[k], stats.accepted[k]) << StreamTable(static_cast<Stream>(k));
      EXPECT_EQ(stats.dropped[k], 0);
      EXPECT_EQ(stats.rejected[k], 0);
    }
  }
  Database* c = db_.get();

  const auto m = ReadMocap(c, trial_);
  ASSERT_EQ(m.size(), mocap.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(m[i].utime, mocap[i].utime);
    EXPECT_EQ(m[i].frame, mocap[i].frame);
    EXPECT_EQ(m[i].marker_id, mocap[i].marker_id);
    EXPECT_EQ(m[i].occluded, mocap[i].occluded);
    if (mocap[i].occluded) {
      EXPECT_TRUE(std::isnan(m[i].position_m[0]) && std::isnan(m[i].position_m[2]));
    } else {
      ExpectSame(m[i].position_m, mocap[i].position_m);
    }
  }
  const auto frames = ReadMocapFrames(c, trial_);
  ASSERT_EQ(frames.size(), 200u);
  EXPECT_EQ(frames[3].markers.size(), 2u);
  EXPECT_EQ(frames[3].markers[0].name, "LASI");
  EXPECT_EQ(frames[3].markers[1].name, "RASI");
  EXPECT_TRUE(frames[3].markers[1].occluded);
  EXPECT_TRUE(std::isnan(frames[3].markers[1].position_m[1]));
  ExpectSame(frames[4].markers[1].position_m, mocap[9].position_m);

  const auto f = ReadForcePlate(c, trial_);
  ASSERT_EQ(f.size(), plates.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i].utime, plates[i].utime);
    EXPECT_EQ(f[i].plate, plates[i].plate);
    ExpectSame(f[i].force_n, plates[i].force_n);
    ExpectSame(f[i].moment_nm, plates[i].moment_nm);
    ExpectSame(f[i].origin_m, plates[i].origin_m);
  }
  const auto t = ReadTreadmill(c, trial_);
  ASSERT_EQ(t.size(), belts.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(t[i].utime, belts[i].utime);
    EXPECT_EQ(t[i].commanded_mps, belts[i].commanded_mps);
    EXPECT_EQ(t[i].measured_mps, belts[i].measured_mps);
  }
  const auto b = ReadButton(c, trial_);
  ASSERT_EQ(b.size(), buttons.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b[i].utime, buttons[i].utime);
    EXPECT_EQ(b[i].pressed, buttons[i].pressed);
  }
  const auto s = ReadArmStatus(c, trial_);
  ASSERT_EQ(s.size(), status.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s[i].utime, status[i].utime);
    EXPECT_EQ(s[i].arm, status[i].arm);
    ExpectSame(s[i].q_rad, status[i].q_rad);
    ExpectSame(s[i].qd_rad_s, status[i].qd_rad_s);
    ExpectSame(s[i].tau_nm, status[i].tau_nm);
  }
  const auto a = ReadArmCommand(c, trial_);
  ASSERT_EQ(a.size(), commands.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].utime, commands[i].utime);
    EXPECT_EQ(a[i].arm, commands[i].arm);
    ExpectSame(a[i].q_rad, commands[i].q_rad);
    ExpectSame(a[i].qd_rad_s, commands[i].qd_rad_s);
    ExpectSame(a[i].qdd_rad_s2, commands[i].qdd_rad_s2);
    EXPECT_EQ(a[i].flags, commands[i].flags);
  }
  const auto k = ReadController(c, trial_);
  ASSERT_EQ(k.size(), controller.size());
  for (std::size_t i = 0; i < k.size(); ++i) {
    EXPECT_EQ(k[i].utime, controller[i].utime);
    EXPECT_EQ(k[i].mode, controller[i].mode);
    EXPECT_EQ(k[i].flags, controller[i].flags);
    EXPECT_EQ(k[i].k_f, controller[i].k_f);
    ExpectSame(k[i].com_m, controller[i].com_m);
    ExpectSame(k[i].sup_m, controller[i].sup_m);
    ExpectSame(k[i].hcom_m, controller[i].hcom_m);
    EXPECT_EQ(k[i].solve_us, controller[i].solve_us);
    EXPECT_EQ(k[i].iterations, controller[i].iterations);
    EXPECT_EQ(k[i].kkt_residual, controller[i].kkt_residual);
    EXPECT_EQ(k[i].overruns, controller[i].overruns);
  }
  for (std::size_t i = 0; i < kNumStreams; ++i) {
    const auto stream = static_cast<Stream>(i);
    EXPECT_GT(CountSamples(c, stream, trial_), 0) << StreamTable(stream);
    EXPECT_EQ(CountSamples(c, stream, trial_ + 1), 0);
  }

  // What is stored, by name (the joints' positions, velocities and torques each in their own
  // columns; an occluded marker's x, y, z NULL).
  const std::string file = dir_.File("io.db");
  ExpectStoredByName(file, "mocap_samples", trial_, mocap);
  ExpectStoredByName(file, "force_plate_samples", trial_, plates);
  ExpectStoredByName(file, "treadmill_samples", trial_, belts);
  ExpectStoredByName(file, "button_samples", trial_, buttons);
  ExpectStoredByName(file, "arm_status_samples", trial_, status);
  ExpectStoredByName(file, "arm_command_samples", trial_, commands);
  ExpectStoredByName(file, "controller_samples", trial_, controller);
}

TEST_F(SampleIoTest, NonFiniteMarkerIsStoredAsOccluded) {
  const int64_t marker = db_->MarkerId("C7");
  const InsertCounts counts = InsertSamples(
      db_.get(), {MocapSample{trial_, 5, 0, marker, {1.0, std::numeric_limits<double>::infinity(), 2.0}, false}});
  EXPECT_EQ(counts.written, 1);
  const auto back = ReadMocap(db_.get(), trial_);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_TRUE(back[0].occluded);
  EXPECT_TRUE(std::isnan(back[0].position_m[0]));
}

TEST_F(SampleIoTest, SampleWriterCommitsWhatItWasToldAndRollsBackTheRest) {
  {
    SampleWriter writer(db_.get());
    EXPECT_TRUE(writer.Insert(TreadmillSample{trial_, 0, -0.04, -0.04}));
    EXPECT_TRUE(writer.Insert(ButtonSample{trial_, 0, true}));
    EXPECT_FALSE(writer.Insert(ButtonSample{trial_ + 100, 0, true}));  // unknown trial: refused, not stored
    writer.Commit();
    EXPECT_TRUE(writer.Insert(TreadmillSample{trial_, 10'000, -0.04, -0.04}));
  }  // not committed: rolled back
  EXPECT_EQ(CountSamples(db_.get(), Stream::kTreadmill, trial_), 1);
  EXPECT_EQ(CountSamples(db_.get(), Stream::kButton, trial_), 1);
  SampleWriter again(db_.get());
  EXPECT_TRUE(again.Insert(TreadmillSample{trial_, 20'000, -0.04, -0.04}));
  again.Finish();
  EXPECT_EQ(CountSamples(db_.get(), Stream::kTreadmill, trial_), 2);
  OpenOptions ro;
  ro.read_only = true;
  Database reader(dir_.File("io.db"), ro);
  EXPECT_THROW(SampleWriter w(&reader), Error);
}

TEST_F(SampleIoTest, RowsOfUnknownTrialsOrMarkersAreRejected) {
  const InsertCounts counts =
      InsertSamples(db_.get(), {TreadmillSample{trial_ + 100, 0, 0.0, 0.0}, MocapSample{trial_, 0, 0, 12345, {0, 0, 0}, false},
                                TreadmillSample{trial_, 0, -0.04, -0.04}});
  EXPECT_EQ(counts.rejected, 2);
  EXPECT_EQ(counts.written, 1);
  EXPECT_EQ(CountSamples(db_.get(), Stream::kTreadmill, trial_), 1);

  Recorder recorder(db_.get());
  EXPECT_TRUE(recorder.Push(ButtonSample{trial_ + 100, 0, true}));
  EXPECT_TRUE(recorder.Push(ButtonSample{trial_, 0, true}));
  recorder.Flush();
  const auto stats = recorder.GetStats();
  EXPECT_EQ(stats.rejected[static_cast<int>(Stream::kButton)], 1);
  EXPECT_EQ(stats.written[static_cast<int>(Stream::kButton)], 1);
}

}  // namespace
}  // namespace slb::store
