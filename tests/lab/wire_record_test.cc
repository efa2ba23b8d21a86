// The wire-to-record conversion (lib/lab/wire_record.h): a message of each stream with every field
// set to its own value, converted, recorded into a real database and read back with SQL that
// names each column as lib/store/SCHEMA.md documents it. The reference is the schema's column
// meaning (q3 is J3's position, tau7 J7's torque, fx the force on the plate along x, flags 1 =
// hold, ...), not the store's own SELECT, so a pair of columns swapped in both the conversion and
// the store's column lists is caught here. And what the receiver refuses: an index out of range,
// a non-finite number the store needs, an inconsistent marker list.
#include <sqlite3.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "lab/wire_record.h"
#include "store/database.h"
#include "store/recorder.h"
#include "tests/support/participant.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kUtime = 1'234'567;  // the row's time on the session clock

// The value of the message field of kind `k` (0, 1, 2, ...) at index `i`: every field its own.
double Value(int k, int i) { return 100.0 * (k + 1) + i + 0.25; }

class WireRecordTest : public ::testing::Test {
 protected:
  WireRecordTest() : db_(dir_.File("study.db")) {
    db_.AddParticipant(testutil::TestParticipant());
    store::SessionInfo info;
    info.participant_id = "P01";
    info.protocol_name = "wire_record_test";
    info.lab_backend = "lcm";
    const std::int64_t session = db_.CreateSession(info);
    trial_ = db_.StartTrial(store::TrialSpec{session, 0, model::Task::kFrontalBow, model::Condition::kComp, 1, 1, 0});
  }
  ~WireRecordTest() override { sqlite3_close(raw_); }

  template <typename Sample>
  void Record(const Sample& s) {
    store::Recorder recorder(&db_);
    ASSERT_TRUE(recorder.Push(s));
    recorder.Flush();
  }

  // The one row of `table` for this trial, its columns `columns` as doubles (NaN for NULL).
  std::vector<double> Row(const std::string& table, const std::vector<std::string>& columns) {
    if (raw_ == nullptr) {
      EXPECT_EQ(sqlite3_open_v2(dir_.File("study.db").c_str(), &raw_, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    }
    std::string sql = "SELECT ";
    for (std::size_t c = 0; c < columns.size(); ++c) sql += (c ? ", " : "") + columns[c];
    sql += " FROM " + table + " WHERE trial_id = " + std::to_string(trial_);
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(raw_, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(raw_);
    std::vector<double> out;
    if (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < static_cast<int>(columns.size()); ++c) {
        out.push_back(sqlite3_column_type(st, c) == SQLITE_NULL ? kNaN : sqlite3_column_double(st, c));
      }
      EXPECT_NE(sqlite3_step(st), SQLITE_ROW) << table << ": one row expected";
    }
    sqlite3_finalize(st);
    EXPECT_EQ(out.size(), columns.size()) << sql;
    return out;
  }

  testutil::TempDir dir_;
  store::Database db_;
  std::int64_t trial_{0};
  sqlite3* raw_{nullptr};
};

// "q" + 1..n: the schema's per-joint column names.
std::vector<std::string> Joints(const std::string& prefix, int n) {
  std::vector<std::string> names;
  for (int j = 1; j <= n; ++j) names.push_back(prefix + std::to_string(j));
  return names;
}

TEST_F(WireRecordTest, EveryArmStatusColumnHoldsItsJointsField) {
  slb_lcm::arm_status_t m{};
  m.utime = 99;  // the wire's own stamp: the row takes the session clock's
  m.arm = 1;
  for (int j = 0; j < 7; ++j) {
    m.position[j] = Value(0, j);
    m.velocity[j] = Value(1, j);
    m.torque[j] = Value(2, j);
  }
  store::ArmStatusSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  std::vector<std::string> columns{"utime", "arm"};
  for (const char* prefix : {"q", "qd", "tau"}) {
    for (const std::string& c : Joints(prefix, 7)) columns.push_back(c);
  }
  const std::vector<double> row = Row("arm_status_samples", columns);
  ASSERT_EQ(row.size(), 2u + 21u);
  EXPECT_EQ(row[0], kUtime);
  EXPECT_EQ(row[1], 1);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(row[2 + j], Value(0, j)) << columns[2 + j];
    EXPECT_EQ(row[9 + j], Value(1, j)) << columns[9 + j];
    EXPECT_EQ(row[16 + j], Value(2, j)) << columns[16 + j];
  }
}

TEST_F(WireRecordTest, EveryArmCommandColumnHoldsItsActiveJointsField) {
  slb_lcm::arm_command_t m{};
  m.arm = 0;
  for (int j = 0; j < 7; ++j) {
    m.position[j] = Value(0, j);
    m.velocity[j] = Value(1, j);
    m.acceleration[j] = Value(2, j);
  }
  m.hold = true;
  store::ArmCommandSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  std::vector<std::string> columns{"utime", "arm", "flags"};
  for (const char* prefix : {"q", "qd", "qdd"}) {
    for (const std::string& c : Joints(prefix, 4)) columns.push_back(c);  // J1..J4: the MPC's joints
  }
  const std::vector<double> row = Row("arm_command_samples", columns);
  ASSERT_EQ(row.size(), 3u + 12u);
  EXPECT_EQ(row[0], kUtime);
  EXPECT_EQ(row[1], 0);
  EXPECT_EQ(row[2], 1) << "flags: 1 = hold position (SCHEMA.md)";
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(row[3 + j], Value(0, j)) << columns[3 + j];
    EXPECT_EQ(row[7 + j], Value(1, j)) << columns[7 + j];
    EXPECT_EQ(row[11 + j], Value(2, j)) << columns[11 + j];
  }
}

TEST_F(WireRecordTest, AnArmCommandThatDoesNotHoldHasNoFlags) {
  slb_lcm::arm_command_t m{};
  store::ArmCommandSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  EXPECT_EQ(Row("arm_command_samples", {"flags"}), std::vector<double>{0});
}

TEST_F(WireRecordTest, EveryForcePlateColumnHoldsItsAxis) {
  slb_lcm::force_plate_t m{};
  m.plate = 1;
  for (int k = 0; k < 3; ++k) {
    m.force[k] = Value(0, k);
    m.moment[k] = Value(1, k);
    m.origin[k] = Value(2, k);
  }
  store::ForcePlateSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  const std::vector<double> row = Row("force_plate_samples", {"utime", "plate", "fx", "fy", "fz", "mx", "my", "mz",
                                                              "origin_x", "origin_y", "origin_z"});
  EXPECT_EQ(row, (std::vector<double>{static_cast<double>(kUtime), 1, Value(0, 0), Value(0, 1), Value(0, 2), Value(1, 0),
                                      Value(1, 1), Value(1, 2), Value(2, 0), Value(2, 1), Value(2, 2)}));
}

TEST_F(WireRecordTest, TheTreadmillRowHoldsTheCommandAndTheMeasuredSpeed) {
  slb_lcm::treadmill_t m{};
  m.belt_speed = -0.0391;  // measured, backward
  m.belt_position = 7.0;   // not stored
  store::TreadmillSample s;
  ASSERT_TRUE(ToSample(m, -0.04, trial_, kUtime, &s));
  Record(s);
  EXPECT_EQ(Row("treadmill_samples", {"utime", "commanded_mps", "measured_mps"}),
            (std::vector<double>{static_cast<double>(kUtime), -0.04, -0.0391}));
}

TEST_F(WireRecordTest, TheButtonRowSaysWhetherItIsHeldDown) {
  slb_lcm::button_t m{};
  m.pressed = false;
  m.foot_lift = true;  // a stop signal, not a button column
  store::ButtonSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  EXPECT_EQ(Row("button_samples", {"utime", "pressed"}), (std::vector<double>{static_cast<double>(kUtime), 0}));
}

TEST_F(WireRecordTest, EveryControllerColumnHoldsItsField) {
  slb_lcm::controller_status_t m{};
  m.mode = 2;
  m.flags = 5;
  m.kalman_gain_norm = Value(0, 0);
  for (int k = 0; k < 2; ++k) {
    m.com[k] = Value(1, k);
    m.sup[k] = Value(2, k);
    m.hcom[k] = Value(3, k);
  }
  m.com_sup_distance = 9.0;  // derived: not stored
  m.solve_us = Value(4, 0);
  m.iterations = 17;
  m.kkt_residual = 3e-9;
  m.overruns = 4;
  store::ControllerSample s;
  ASSERT_TRUE(ToSample(m, trial_, kUtime, &s));
  Record(s);
  const std::vector<double> row = Row("controller_samples", {"utime", "mode", "flags", "k_f", "com_x", "com_y", "sup_x",
                                                             "sup_y", "hcom_x", "hcom_y", "solve_us", "iterations",
                                                             "kkt_residual", "overruns"});
  EXPECT_EQ(row, (std::vector<double>{static_cast<double>(kUtime), 2, 5, Value(0, 0), Value(1, 0), Value(1, 1),
                                      Value(2, 0), Value(2, 1), Value(3, 0), Value(3, 1), Value(4, 0), 17, 3e-9, 4}));
}

TEST_F(WireRecordTest, EveryMarkerIsARowAndAnOccludedOrNonFiniteOneHasNoPosition) {
  slb_lcm::mocap_frame_t m{};
  m.frame = 42;
  m.num_markers = 3;
  m.names = {"LASI", "RASI", "C7"};
  m.position = {{Value(0, 0), Value(0, 1), Value(0, 2)}, {1.0, 2.0, 3.0}, {Value(1, 0), kNaN, Value(1, 2)}};
  m.occluded = {0, 1, 0};
  std::vector<store::MocapSample> rows;
  ASSERT_TRUE(ToSamples(m, trial_, kUtime, [this](const std::string& name) { return db_.MarkerId(name); }, &rows));
  ASSERT_EQ(rows.size(), 3u);
  {
    store::Recorder recorder(&db_);
    for (const auto& r : rows) ASSERT_TRUE(recorder.Push(r));
    recorder.Flush();
  }
  // By name through the markers table (SCHEMA.md: mocap_samples.marker_id -> markers.id).
  for (const auto& [name, expected] :
       std::vector<std::pair<std::string, std::vector<double>>>{{"LASI", {kUtime, 42, Value(0, 0), Value(0, 1), Value(0, 2), 0}},
                                                                {"RASI", {kUtime, 42, kNaN, kNaN, kNaN, 1}},
                                                                {"C7", {kUtime, 42, kNaN, kNaN, kNaN, 1}}}) {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open_v2(dir_.File("study.db").c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    const std::string sql =
        "SELECT s.utime, s.frame, s.x, s.y, s.z, s.occluded FROM mocap_samples s JOIN markers m ON m.id = s.marker_id "
        "WHERE m.name = '" + name + "'";
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(raw, sql.c_str(), -1, &st, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW) << name;
    for (int c = 0; c < 6; ++c) {
      const bool null = sqlite3_column_type(st, c) == SQLITE_NULL;
      if (std::isnan(expected[static_cast<std::size_t>(c)])) {
        EXPECT_TRUE(null) << name << " column " << c;
      } else {
        EXPECT_EQ(sqlite3_column_double(st, c), expected[static_cast<std::size_t>(c)]) << name << " column " << c;
      }
    }
    sqlite3_finalize(st);
    sqlite3_close(raw);
  }
}

TEST_F(WireRecordTest, WhatDoesNotFitGivesNoRow) {
  slb_lcm::arm_status_t arm{};
  arm.arm = 4;  // model::kMaxArms arms: 0..3
  store::ArmStatusSample as;
  EXPECT_FALSE(ToSample(arm, trial_, kUtime, &as));
  arm.arm = -1;
  EXPECT_FALSE(ToSample(arm, trial_, kUtime, &as));
  arm.arm = 0;
  arm.torque[6] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ToSample(arm, trial_, kUtime, &as));

  slb_lcm::arm_command_t cmd{};
  cmd.velocity[3] = kNaN;  // J4: stored
  store::ArmCommandSample cs;
  EXPECT_FALSE(ToSample(cmd, trial_, kUtime, &cs));
  cmd.velocity[3] = 0;
  cmd.velocity[6] = kNaN;  // J7: not stored, so not needed
  EXPECT_TRUE(ToSample(cmd, trial_, kUtime, &cs));

  slb_lcm::force_plate_t plate{};
  plate.plate = 4;  // model::kMaxPlates = 4 plates: 0..3
  store::ForcePlateSample ps;
  EXPECT_FALSE(ToSample(plate, trial_, kUtime, &ps));
  plate.plate = 0;
  plate.origin[1] = kNaN;
  EXPECT_FALSE(ToSample(plate, trial_, kUtime, &ps));

  slb_lcm::treadmill_t belt{};
  store::TreadmillSample ts;
  EXPECT_FALSE(ToSample(belt, kNaN, trial_, kUtime, &ts));
  belt.belt_speed = kNaN;
  EXPECT_FALSE(ToSample(belt, 0.0, trial_, kUtime, &ts));

  slb_lcm::controller_status_t status{};
  status.flags = -1;
  store::ControllerSample cos;
  EXPECT_FALSE(ToSample(status, trial_, kUtime, &cos));

  slb_lcm::mocap_frame_t frame{};
  frame.num_markers = 2;
  frame.names = {"LASI"};  // one name for two markers
  frame.position = {{0, 0, 0}, {0, 0, 0}};
  frame.occluded = {0, 0};
  std::vector<store::MocapSample> rows;
  EXPECT_FALSE(ToSamples(frame, trial_, kUtime, [](const std::string&) { return 1; }, &rows));
  frame.names = {"LASI", ""};  // a nameless marker
  EXPECT_FALSE(ToSamples(frame, trial_, kUtime, [](const std::string&) { return 1; }, &rows));
}

}  // namespace
}  // namespace slb::lab
