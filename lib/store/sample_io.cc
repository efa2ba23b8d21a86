#include "store/sample_io.h"

#include <cmath>
#include <string>

#include "common/error.h"

namespace slb::store {

const char* StreamTable(Stream stream) {
  switch (stream) {
    case Stream::kMocap: return "mocap_samples";
    case Stream::kForcePlate: return "force_plate_samples";
    case Stream::kTreadmill: return "treadmill_samples";
    case Stream::kButton: return "button_samples";
    case Stream::kArmStatus: return "arm_status_samples";
    case Stream::kArmCommand: return "arm_command_samples";
    case Stream::kController: return "controller_samples";
  }
  SLB_DEMAND(false, "unknown stream");
  return "";
}

namespace {

constexpr const char* kArmStatusInsert =
    "INSERT INTO arm_status_samples(trial_id, utime, arm, q1, q2, q3, q4, q5, q6, q7, "
    "qd1, qd2, qd3, qd4, qd5, qd6, qd7, tau1, tau2, tau3, tau4, tau5, tau6, tau7) "
    "VALUES (?,?,?, ?,?,?,?,?,?,?, ?,?,?,?,?,?,?, ?,?,?,?,?,?,?)";
constexpr const char* kArmCommandInsert =
    "INSERT INTO arm_command_samples(trial_id, utime, arm, q1, q2, q3, q4, qd1, qd2, qd3, qd4, "
    "qdd1, qdd2, qdd3, qdd4, flags) VALUES (?,?,?, ?,?,?,?, ?,?,?,?, ?,?,?,?, ?)";

template <std::size_t N>
int BindArray(Statement* s, int first, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) s->Bind(first + static_cast<int>(i), values[i]);
  return first + static_cast<int>(N);
}

template <std::size_t N>
int ReadArray(const Statement& s, int first, std::array<double, N>* values) {
  for (std::size_t i = 0; i < N; ++i) (*values)[i] = s.ColumnDouble(first + static_cast<int>(i));
  return first + static_cast<int>(N);
}

bool Finish(Statement* s) { return s->RunAllowingConstraint() == 0; }

}  // namespace

SampleInserter::SampleInserter(Connection* db)
    : mocap_(db,
             "INSERT INTO mocap_samples(trial_id, utime, frame, marker_id, x, y, z, occluded) "
             "VALUES (?,?,?,?,?,?,?,?)"),
      force_plate_(db,
                   "INSERT INTO force_plate_samples(trial_id, utime, plate, fx, fy, fz, mx, my, mz, "
                   "origin_x, origin_y, origin_z) VALUES (?,?,?, ?,?,?, ?,?,?, ?,?,?)"),
      treadmill_(db,
                 "INSERT INTO treadmill_samples(trial_id, utime, commanded_mps, measured_mps) "
                 "VALUES (?,?,?,?)"),
      button_(db,
              "INSERT INTO button_samples(trial_id, utime, pressed) VALUES (?,?,?)"),
      arm_status_(db, kArmStatusInsert),
      arm_command_(db, kArmCommandInsert),
      controller_(db,
                  "INSERT INTO controller_samples(trial_id, utime, mode, flags, k_f, "
                  "com_x, com_y, sup_x, sup_y, hcom_x, hcom_y, solve_us, iterations, "
                  "kkt_residual, overruns) VALUES (?,?,?,?,?, ?,?,?,?,?,?, ?,?,?,?)") {}

bool SampleInserter::Insert(const MocapSample& s) {
  const bool occluded = s.occluded || !std::isfinite(s.position_m[0]) ||
                        !std::isfinite(s.position_m[1]) || !std::isfinite(s.position_m[2]);
  mocap_.Bind(1, s.trial_id);
  mocap_.Bind(2, s.utime);
  mocap_.Bind(3, s.frame);
  mocap_.Bind(4, s.marker_id);
  for (int i = 0; i < 3; ++i) {
    if (occluded) {
      mocap_.BindNull(5 + i);
    } else {
      mocap_.Bind(5 + i, s.position_m[static_cast<std::size_t>(i)]);
    }
  }
  mocap_.Bind(8, occluded);
  return Finish(&mocap_);
}

bool SampleInserter::Insert(const ForcePlateSample& s) {
  force_plate_.Bind(1, s.trial_id);
  force_plate_.Bind(2, s.utime);
  force_plate_.Bind(3, s.plate);
  int k = BindArray(&force_plate_, 4, s.force_n);
  k = BindArray(&force_plate_, k, s.moment_nm);
  BindArray(&force_plate_, k, s.origin_m);
  return Finish(&force_plate_);
}

bool SampleInserter::Insert(const TreadmillSample& s) {
  treadmill_.Bind(1, s.trial_id);
  treadmill_.Bind(2, s.utime);
  treadmill_.Bind(3, s.commanded_mps);
  treadmill_.Bind(4, s.measured_mps);
  return Finish(&treadmill_);
}

bool SampleInserter::Insert(const ButtonSample& s) {
  button_.Bind(1, s.trial_id);
  button_.Bind(2, s.utime);
  button_.Bind(3, s.pressed);
  return Finish(&button_);
}

bool SampleInserter::Insert(const ArmStatusSample& s) {
  arm_status_.Bind(1, s.trial_id);
  arm_status_.Bind(2, s.utime);
  arm_status_.Bind(3, s.arm);
  int k = BindArray(&arm_status_, 4, s.q_rad);
  k = BindArray(&arm_status_, k, s.qd_rad_s);
  BindArray(&arm_status_, k, s.tau_nm);
  return Finish(&arm_status_);
}

bool SampleInserter::Insert(const ArmCommandSample& s) {
  arm_command_.Bind(1, s.trial_id);
  arm_command_.Bind(2, s.utime);
  arm_command_.Bind(3, s.arm);
  int k = BindArray(&arm_command_, 4, s.q_rad);
  k = BindArray(&arm_command_, k, s.qd_rad_s);
  k = BindArray(&arm_command_, k, s.qdd_rad_s2);
  arm_command_.Bind(k, s.flags);
  return Finish(&arm_command_);
}

bool SampleInserter::Insert(const ControllerSample& s) {
  controller_.Bind(1, s.trial_id);
  controller_.Bind(2, s.utime);
  controller_.Bind(3, s.mode);
  controller_.Bind(4, s.flags);
  controller_.Bind(5, s.k_f);
  int k = BindArray(&controller_, 6, s.com_m);
  k = BindArray(&controller_, k, s.sup_m);
  k = BindArray(&controller_, k, s.hcom_m);
  controller_.Bind(k++, s.solve_us);
  controller_.Bind(k++, s.iterations);
  controller_.Bind(k++, s.kkt_residual);
  controller_.Bind(k, s.overruns);
  return Finish(&controller_);
}

namespace {

// Prepares "SELECT <columns> FROM <table> WHERE trial_id = ? ORDER BY utime, rowid", binds the
// trial and calls `row` for every result row.
template <typename T, typename RowFn>
std::vector<T> ReadTrial(Connection* db, const char* columns, const char* table, int64_t trial_id,
                         RowFn row) {
  Statement s(db, std::string("SELECT ") + columns + " FROM " + table +
                      " WHERE trial_id = ? ORDER BY utime, rowid");
  s.Bind(1, trial_id);
  std::vector<T> out;
  while (s.Step()) {
    T sample{};
    sample.trial_id = trial_id;
    row(s, &sample);
    out.push_back(sample);
  }
  return out;
}

}  // namespace

std::vector<MocapSample> ReadMocap(Connection* db, int64_t trial_id) {
  return ReadTrial<MocapSample>(
      db, "utime, frame, marker_id, x, y, z, occluded", "mocap_samples", trial_id,
      [](const Statement& s, MocapSample* m) {
        m->utime = s.ColumnInt64(0);
        m->frame = s.ColumnInt64(1);
        m->marker_id = s.ColumnInt64(2);
        ReadArray(s, 3, &m->position_m);
        m->occluded = s.ColumnInt64(6) != 0;
      });
}

std::vector<ForcePlateSample> ReadForcePlate(Connection* db, int64_t trial_id) {
  return ReadTrial<ForcePlateSample>(
      db, "utime, plate, fx, fy, fz, mx, my, mz, origin_x, origin_y, origin_z",
      "force_plate_samples", trial_id, [](const Statement& s, ForcePlateSample* f) {
        f->utime = s.ColumnInt64(0);
        f->plate = s.ColumnInt(1);
        int k = ReadArray(s, 2, &f->force_n);
        k = ReadArray(s, k, &f->moment_nm);
        ReadArray(s, k, &f->origin_m);
      });
}

std::vector<TreadmillSample> ReadTreadmill(Connection* db, int64_t trial_id) {
  return ReadTrial<TreadmillSample>(db, "utime, commanded_mps, measured_mps",
                                    "treadmill_samples", trial_id,
                                    [](const Statement& s, TreadmillSample* t) {
                                      t->utime = s.ColumnInt64(0);
                                      t->commanded_mps = s.ColumnDouble(1);
                                      t->measured_mps = s.ColumnDouble(2);
                                    });
}

std::vector<ButtonSample> ReadButton(Connection* db, int64_t trial_id) {
  return ReadTrial<ButtonSample>(db, "utime, pressed", "button_samples", trial_id,
                                 [](const Statement& s, ButtonSample* b) {
                                   b->utime = s.ColumnInt64(0);
                                   b->pressed = s.ColumnInt64(1) != 0;
                                 });
}

std::vector<ArmStatusSample> ReadArmStatus(Connection* db, int64_t trial_id) {
  return ReadTrial<ArmStatusSample>(
      db,
      "utime, arm, q1, q2, q3, q4, q5, q6, q7, qd1, qd2, qd3, qd4, qd5, qd6, qd7, "
      "tau1, tau2, tau3, tau4, tau5, tau6, tau7",
      "arm_status_samples", trial_id, [](const Statement& s, ArmStatusSample* a) {
        a->utime = s.ColumnInt64(0);
        a->arm = s.ColumnInt(1);
        int k = ReadArray(s, 2, &a->q_rad);
        k = ReadArray(s, k, &a->qd_rad_s);
        ReadArray(s, k, &a->tau_nm);
      });
}

std::vector<ArmCommandSample> ReadArmCommand(Connection* db, int64_t trial_id) {
  return ReadTrial<ArmCommandSample>(
      db,
      "utime, arm, q1, q2, q3, q4, qd1, qd2, qd3, qd4, qdd1, qdd2, qdd3, qdd4, flags",
      "arm_command_samples", trial_id, [](const Statement& s, ArmCommandSample* a) {
        a->utime = s.ColumnInt64(0);
        a->arm = s.ColumnInt(1);
        int k = ReadArray(s, 2, &a->q_rad);
        k = ReadArray(s, k, &a->qd_rad_s);
        k = ReadArray(s, k, &a->qdd_rad_s2);
        a->flags = s.ColumnInt(k);
      });
}

std::vector<ControllerSample> ReadController(Connection* db, int64_t trial_id) {
  return ReadTrial<ControllerSample>(
      db,
      "utime, mode, flags, k_f, com_x, com_y, sup_x, sup_y, hcom_x, hcom_y, "
      "solve_us, iterations, kkt_residual, overruns",
      "controller_samples", trial_id, [](const Statement& s, ControllerSample* c) {
        c->utime = s.ColumnInt64(0);
        c->mode = s.ColumnInt(1);
        c->flags = s.ColumnInt(2);
        c->k_f = s.ColumnDouble(3);
        int k = ReadArray(s, 4, &c->com_m);
        k = ReadArray(s, k, &c->sup_m);
        k = ReadArray(s, k, &c->hcom_m);
        c->solve_us = s.ColumnDouble(k++);
        c->iterations = s.ColumnInt(k++);
        c->kkt_residual = s.ColumnDouble(k++);
        c->overruns = s.ColumnInt(k);
      });
}

std::vector<MocapFrame> ReadMocapFrames(Connection* db, int64_t trial_id) {
  Statement s(db,
              "SELECT m.utime, m.frame, k.name, m.x, m.y, m.z, m.occluded FROM mocap_samples m "
              "JOIN markers k ON k.id = m.marker_id WHERE m.trial_id = ? "
              "ORDER BY m.utime, m.frame, m.rowid");
  s.Bind(1, trial_id);
  std::vector<MocapFrame> frames;
  while (s.Step()) {
    const int64_t utime = s.ColumnInt64(0);
    const int64_t frame = s.ColumnInt64(1);
    if (frames.empty() || frames.back().utime != utime || frames.back().frame != frame) {
      frames.push_back(MocapFrame{utime, frame, {}});
    }
    MarkerPosition marker;
    marker.name = s.ColumnText(2);
    ReadArray(s, 3, &marker.position_m);
    marker.occluded = s.ColumnInt64(6) != 0;
    frames.back().markers.push_back(std::move(marker));
  }
  return frames;
}

int64_t CountSamples(Connection* db, Stream stream, int64_t trial_id) {
  Statement s(db, std::string("SELECT count(*) FROM ") + StreamTable(stream) + " WHERE trial_id = ?");
  s.Bind(1, trial_id);
  s.Step();
  return s.ColumnInt64(0);
}

}  // namespace slb::store
