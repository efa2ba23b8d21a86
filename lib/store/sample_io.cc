#include "store/sample_io.h"

#include <sqlite3.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "common/error.h"
#include "store/database.h"
#include "store/database_access.h"
#include "store/digests.h"
#include "store/row_hash.h"
#include "store/sqlite.h"

namespace slb::store {

namespace {

// ---- The columns of each stream, named once -------------------------------------------------
//
// Table<Row> holds a stream's table name and its columns after trial_id, in the table's order
// (SCHEMA.md): the one list the INSERT and the SELECT are built from, and by which every row is
// bound and read. A visitor V is called as v(name, field) for a scalar (int64_t, int, double,
// bool), v(names, array) for an array of doubles with one column per element, and
// v.Nullable(names, array) for doubles stored as NULL when not finite (an occluded marker).

template <std::size_t N>
using Names = std::array<const char*, N>;
constexpr Names<3> kPosition{"x", "y", "z"};
constexpr Names<3> kForce{"fx", "fy", "fz"};
constexpr Names<3> kMoment{"mx", "my", "mz"};
constexpr Names<3> kOrigin{"origin_x", "origin_y", "origin_z"};
constexpr Names<7> kQ7{"q1", "q2", "q3", "q4", "q5", "q6", "q7"};
constexpr Names<7> kQd7{"qd1", "qd2", "qd3", "qd4", "qd5", "qd6", "qd7"};
constexpr Names<7> kTau7{"tau1", "tau2", "tau3", "tau4", "tau5", "tau6", "tau7"};
constexpr Names<4> kQ4{"q1", "q2", "q3", "q4"};
constexpr Names<4> kQd4{"qd1", "qd2", "qd3", "qd4"};
constexpr Names<4> kQdd4{"qdd1", "qdd2", "qdd3", "qdd4"};
constexpr Names<2> kCom{"com_x", "com_y"};
constexpr Names<2> kSup{"sup_x", "sup_y"};
constexpr Names<2> kHcom{"hcom_x", "hcom_y"};

template <class Row>
struct Table;

template <>
struct Table<MocapSample> {
  static constexpr Stream kStream = Stream::kMocap;
  static constexpr const char* kName = "mocap_samples";
  template <class V, class R>
  static void Columns(V& v, R& m) {
    v("utime", m.utime);
    v("frame", m.frame);
    v("marker_id", m.marker_id);
    v.Nullable(kPosition, m.position_m);
    v("occluded", m.occluded);
  }
};

template <>
struct Table<ForcePlateSample> {
  static constexpr Stream kStream = Stream::kForcePlate;
  static constexpr const char* kName = "force_plate_samples";
  template <class V, class R>
  static void Columns(V& v, R& f) {
    v("utime", f.utime);
    v("plate", f.plate);
    v(kForce, f.force_n);
    v(kMoment, f.moment_nm);
    v(kOrigin, f.origin_m);
  }
};

template <>
struct Table<TreadmillSample> {
  static constexpr Stream kStream = Stream::kTreadmill;
  static constexpr const char* kName = "treadmill_samples";
  template <class V, class R>
  static void Columns(V& v, R& t) {
    v("utime", t.utime);
    v("commanded_mps", t.commanded_mps);
    v("measured_mps", t.measured_mps);
  }
};

template <>
struct Table<ButtonSample> {
  static constexpr Stream kStream = Stream::kButton;
  static constexpr const char* kName = "button_samples";
  template <class V, class R>
  static void Columns(V& v, R& b) {
    v("utime", b.utime);
    v("pressed", b.pressed);
  }
};

// ArmJointSample reads the leading columns of arm_status_samples: the same list.
template <class V, class R>
void ArmJointColumns(V& v, R& a) {
  v("utime", a.utime);
  v("arm", a.arm);
  v(kQ7, a.q_rad);
}

template <>
struct Table<ArmStatusSample> {
  static constexpr Stream kStream = Stream::kArmStatus;
  static constexpr const char* kName = "arm_status_samples";
  template <class V, class R>
  static void Columns(V& v, R& a) {
    ArmJointColumns(v, a);
    v(kQd7, a.qd_rad_s);
    v(kTau7, a.tau_nm);
  }
};

template <>
struct Table<ArmJointSample> {
  static constexpr Stream kStream = Stream::kArmStatus;
  static constexpr Digested kPart = Digested::kArmJoints;  // its own digest (digests.h)
  static constexpr const char* kName = Table<ArmStatusSample>::kName;
  template <class V, class R>
  static void Columns(V& v, R& a) {
    ArmJointColumns(v, a);
  }
};

template <>
struct Table<ArmCommandSample> {
  static constexpr Stream kStream = Stream::kArmCommand;
  static constexpr const char* kName = "arm_command_samples";
  template <class V, class R>
  static void Columns(V& v, R& a) {
    v("utime", a.utime);
    v("arm", a.arm);
    v(kQ4, a.q_rad);
    v(kQd4, a.qd_rad_s);
    v(kQdd4, a.qdd_rad_s2);
    v("flags", a.flags);
  }
};

template <>
struct Table<ControllerSample> {
  static constexpr Stream kStream = Stream::kController;
  static constexpr const char* kName = "controller_samples";
  template <class V, class R>
  static void Columns(V& v, R& c) {
    v("utime", c.utime);
    v("mode", c.mode);
    v("flags", c.flags);
    v("k_f", c.k_f);
    v(kCom, c.com_m);
    v(kSup, c.sup_m);
    v(kHcom, c.hcom_m);
    v("solve_us", c.solve_us);
    v("iterations", c.iterations);
    v("kkt_residual", c.kkt_residual);
    v("overruns", c.overruns);
  }
};

// ---- Visitors: the names (for the SQL), binding a row, reading a row ---------------------------

struct NameList {
  std::string names;
  void Add(const char* name) {
    if (!names.empty()) names += ", ";
    names += name;
  }
  template <class T>
  void operator()(const char* name, const T&) {
    Add(name);
  }
  template <std::size_t N>
  void operator()(const Names<N>& names_of, const std::array<double, N>&) {
    for (const char* n : names_of) Add(n);
  }
  template <std::size_t N>
  void Nullable(const Names<N>& names_of, const std::array<double, N>& a) {
    (*this)(names_of, a);
  }
};

template <class Row>
std::string ColumnNames() {
  NameList n;
  Row row{};
  Table<Row>::Columns(n, row);
  return n.names;
}

// "INSERT INTO t(trial_id, a, b) VALUES (?, ?, ?)". A static string: the statement caches are
// keyed by its address.
template <class Row>
const char* InsertSql() {
  static const std::string sql = [] {
    NameList n;
    Row row{};
    Table<Row>::Columns(n, row);
    std::string values = "?";
    for (std::size_t k = 0; k < n.names.size(); ++k) {
      if (n.names[k] == ',') values += ", ?";
    }
    return "INSERT INTO " + std::string(Table<Row>::kName) + "(trial_id, " + n.names + ") VALUES (?, " +
           values + ")";
  }();
  return sql.c_str();
}

// Every reader: the trial's rows in time order, then insertion order (SCHEMA.md).
template <class Row>
const char* SelectSql() {
  static const std::string sql = "SELECT " + ColumnNames<Row>() + " FROM " + Table<Row>::kName +
                                 " WHERE trial_id = ? ORDER BY utime, rowid";
  return sql.c_str();
}

class Binder {
 public:
  explicit Binder(Statement* s) : s_(s) {}
  template <class T>
  void operator()(const char*, const T& value) {
    s_->Bind(next_++, value);
  }
  template <std::size_t N>
  void operator()(const Names<N>&, const std::array<double, N>& a) {
    for (const double x : a) s_->Bind(next_++, x);
  }
  template <std::size_t N>
  void Nullable(const Names<N>&, const std::array<double, N>& a) {
    for (const double x : a) {
      if (std::isfinite(x)) {
        s_->Bind(next_++, x);
      } else {
        s_->BindNull(next_++);
      }
    }
  }

 private:
  Statement* s_;
  int next_{2};  // 1 is trial_id
};

class Reader {
 public:
  explicit Reader(const Statement& s) : s_(s) {}
  void operator()(const char*, int64_t& v) { v = s_.ColumnInt64(next_++); }
  void operator()(const char*, int& v) { v = s_.ColumnInt(next_++); }
  void operator()(const char*, double& v) { v = s_.ColumnDouble(next_++); }
  void operator()(const char*, bool& v) { v = s_.ColumnInt64(next_++) != 0; }
  template <std::size_t N>
  void operator()(const Names<N>&, std::array<double, N>& a) {
    for (double& x : a) x = s_.ColumnDouble(next_++);  // NULL reads as NaN
  }
  template <std::size_t N>
  void Nullable(const Names<N>& names, std::array<double, N>& a) {
    (*this)(names, a);
  }

 private:
  const Statement& s_;
  int next_{0};
};

// Feeds a row's values, in its columns' order, to a RowHasher (row_hash.h: the digest's encoding).
class Hasher {
 public:
  explicit Hasher(RowHasher* h) : h_(h) {}
  template <class T>
  void operator()(const char*, const T& v) {
    h_->Add(v);
  }
  template <std::size_t N>
  void operator()(const Names<N>&, const std::array<double, N>& a) {
    for (const double x : a) h_->Add(x);
  }
  template <std::size_t N>
  void Nullable(const Names<N>& names, const std::array<double, N>& a) {
    (*this)(names, a);
  }

 private:
  RowHasher* h_;
};

template <class Row>
void HashRow(const Row& row, RowHasher* hasher) {
  Hasher h(hasher);
  Table<Row>::Columns(h, row);
  hasher->EndRow();
}

bool Finish(Statement* s) { return s->RunAllowingConstraint() == 0; }

template <class Row>
bool InsertRow(Statement* st, const Row& row) {
  st->Bind(1, row.trial_id);
  Binder bind(st);
  Table<Row>::Columns(bind, row);
  return Finish(st);
}

// The trial's rows of the stream of Row, by the cached SELECT, checked against the stream's committed
// digest as they are read (digests.h) unless the trial has none.
template <class Row>
std::vector<Row> ReadTrial(Database* db, int64_t trial_id, std::size_t reserve = 0) {
  constexpr Digested part = [] {
    if constexpr (requires { Table<Row>::kPart; }) return Table<Row>::kPart;
    return Digested::kWholeStream;
  }();
  const CommittedDigest committed = ReadCommittedDigest(db, Table<Row>::kStream, trial_id, part);
  const bool verify = committed.state != CommittedDigest::State::kUnverifiable;
  RowHasher hasher;
  std::vector<Row> out;
  {
    Statement& s = DatabaseAccess::Prepared(db, SelectSql<Row>());
    ScopedReset reset(&s);
    s.Bind(1, trial_id);
    out.reserve(reserve);
    while (s.Step()) {
      Row row{};
      if constexpr (requires { row.trial_id; }) row.trial_id = trial_id;
      Reader read(s);
      Table<Row>::Columns(read, row);
      if (verify) HashRow(row, &hasher);
      out.push_back(row);
    }
  }
  if (verify) CheckDigest(db, Table<Row>::kStream, trial_id, committed, hasher.Finish(), part);
  return out;
}

// The digest of the trial's rows of Row as stored, on a statement of its own.
template <class Row>
StreamDigest DigestOf(Connection* db, int64_t trial_id) {
  Statement s(db, SelectSql<Row>());
  s.Bind(1, trial_id);
  RowHasher hasher;
  while (s.Step()) {
    Row row{};
    Reader read(s);
    Table<Row>::Columns(read, row);
    HashRow(row, &hasher);
  }
  return hasher.Finish();
}

template <class Row>
std::string CountSql() {
  return std::string("SELECT count(*) FROM ") + Table<Row>::kName + " WHERE trial_id = ?";
}

// One count per stream, indexed by Stream (static: the statement caches are keyed by address).
const std::array<std::string, kNumStreams>& CountSqls() {
  static const std::array<std::string, kNumStreams> sql = {
      CountSql<MocapSample>(),     CountSql<ForcePlateSample>(), CountSql<TreadmillSample>(),
      CountSql<ButtonSample>(),    CountSql<ArmStatusSample>(),  CountSql<ArmCommandSample>(),
      CountSql<ControllerSample>()};
  return sql;
}

// The frames' reader joins each row's marker name: a SELECT of its own over the mocap columns
// above (utime, frame, marker_id, x, y, z, occluded) and the name, in the stream's order (utime, then
// rowid: the digest's order; a frame's rows are inserted together).
constexpr const char* kMocapFramesSelect =
    "SELECT m.utime, m.frame, m.marker_id, m.x, m.y, m.z, m.occluded, k.name FROM mocap_samples m "
    "JOIN markers k ON k.id = m.marker_id WHERE m.trial_id = ? ORDER BY m.utime, m.rowid";

}  // namespace

const char* StreamTable(Stream stream) {
  switch (stream) {
    case Stream::kMocap:
      return Table<MocapSample>::kName;
    case Stream::kForcePlate:
      return Table<ForcePlateSample>::kName;
    case Stream::kTreadmill:
      return Table<TreadmillSample>::kName;
    case Stream::kButton:
      return Table<ButtonSample>::kName;
    case Stream::kArmStatus:
      return Table<ArmStatusSample>::kName;
    case Stream::kArmCommand:
      return Table<ArmCommandSample>::kName;
    case Stream::kController:
      return Table<ControllerSample>::kName;
  }
  SLB_DEMAND(false, "unknown stream");
  return "";
}

SampleInserter::SampleInserter(Connection* db)
    : mocap_(std::make_unique<Statement>(db, InsertSql<MocapSample>())),
      force_plate_(std::make_unique<Statement>(db, InsertSql<ForcePlateSample>())),
      treadmill_(std::make_unique<Statement>(db, InsertSql<TreadmillSample>())),
      button_(std::make_unique<Statement>(db, InsertSql<ButtonSample>())),
      arm_status_(std::make_unique<Statement>(db, InsertSql<ArmStatusSample>())),
      arm_command_(std::make_unique<Statement>(db, InsertSql<ArmCommandSample>())),
      controller_(std::make_unique<Statement>(db, InsertSql<ControllerSample>())) {}

SampleInserter::~SampleInserter() = default;

bool SampleInserter::Insert(const MocapSample& s) {
  // A marker without a finite position is occluded, and an occluded one has no position (NULL).
  MocapSample row = s;
  row.occluded = s.occluded || !std::isfinite(s.position_m[0]) || !std::isfinite(s.position_m[1]) ||
                 !std::isfinite(s.position_m[2]);
  if (row.occluded) row.position_m.fill(std::numeric_limits<double>::quiet_NaN());
  return InsertRow(mocap_.get(), row);
}

bool SampleInserter::Insert(const ForcePlateSample& s) { return InsertRow(force_plate_.get(), s); }
bool SampleInserter::Insert(const TreadmillSample& s) { return InsertRow(treadmill_.get(), s); }
bool SampleInserter::Insert(const ButtonSample& s) { return InsertRow(button_.get(), s); }
bool SampleInserter::Insert(const ArmStatusSample& s) { return InsertRow(arm_status_.get(), s); }
bool SampleInserter::Insert(const ArmCommandSample& s) { return InsertRow(arm_command_.get(), s); }
bool SampleInserter::Insert(const ControllerSample& s) { return InsertRow(controller_.get(), s); }

bool SampleInserter::Insert(const AnySample& s) {
  return std::visit([this](const auto& sample) { return Insert(sample); }, s);
}

SampleWriter::SampleWriter(Database* db) : db_(db) {
  if (db->read_only()) throw Error(db->path() + ": write samples: the database was opened read-only");
  inserter_ = &DatabaseAccess::Inserter(db);
  Connection* c = DatabaseAccess::ConnectionOf(db);
  in_callers_ = sqlite3_get_autocommit(c->handle()) == 0;  // Database::InOneTransaction's
  if (!in_callers_) tx_ = std::make_unique<Transaction>(c);
}

SampleWriter::~SampleWriter() = default;  // the Transaction rolls back unless committed

void SampleWriter::Commit() {
  Finish();
  finished_ = false;
  if (!in_callers_) tx_ = std::make_unique<Transaction>(DatabaseAccess::ConnectionOf(db_));
}

void SampleWriter::Finish() {
  RequireOpen();
  finished_ = true;
  if (in_callers_) return;  // the caller's transaction commits the whole
  tx_->Commit();
  tx_.reset();
}

void SampleWriter::RequireOpen() const {
  SLB_DEMAND(!finished_ && (in_callers_ || tx_ != nullptr), "SampleWriter used after Finish()");
}

InsertCounts InsertSamples(Database* db, const std::vector<AnySample>& samples) {
  if (db->read_only()) throw Error(db->path() + ": insert samples: the database was opened read-only");
  InsertCounts counts;
  Transaction tx(DatabaseAccess::ConnectionOf(db));
  SampleInserter& inserter = DatabaseAccess::Inserter(db);
  for (const AnySample& s : samples) (inserter.Insert(s) ? counts.written : counts.rejected) += 1;
  tx.Commit();
  return counts;
}

std::vector<MocapSample> ReadMocap(Database* db, int64_t trial_id) {
  return ReadTrial<MocapSample>(db, trial_id);
}
std::vector<ForcePlateSample> ReadForcePlate(Database* db, int64_t trial_id) {
  return ReadTrial<ForcePlateSample>(db, trial_id);
}
std::vector<TreadmillSample> ReadTreadmill(Database* db, int64_t trial_id) {
  return ReadTrial<TreadmillSample>(db, trial_id);
}
std::vector<ButtonSample> ReadButton(Database* db, int64_t trial_id) {
  return ReadTrial<ButtonSample>(db, trial_id);
}
std::vector<ArmStatusSample> ReadArmStatus(Database* db, int64_t trial_id) {
  return ReadTrial<ArmStatusSample>(db, trial_id);
}
std::vector<ArmJointSample> ReadArmJoints(Database* db, int64_t trial_id) {
  return ReadTrial<ArmJointSample>(db, trial_id, 1 << 14);  // a 7.5 s trial of two arms at 1 kHz: 15 000 rows
}
std::vector<ArmCommandSample> ReadArmCommand(Database* db, int64_t trial_id) {
  return ReadTrial<ArmCommandSample>(db, trial_id);
}
std::vector<ControllerSample> ReadController(Database* db, int64_t trial_id) {
  return ReadTrial<ControllerSample>(db, trial_id);
}

std::vector<MocapFrame> ReadMocapFrames(Database* db, int64_t trial_id) {
  const CommittedDigest committed = ReadCommittedDigest(db, Stream::kMocap, trial_id);
  const bool verify = committed.state != CommittedDigest::State::kUnverifiable;
  RowHasher hasher;
  std::vector<MocapFrame> frames;
  {
    Statement& s = DatabaseAccess::Prepared(db, kMocapFramesSelect);
    ScopedReset reset(&s);
    s.Bind(1, trial_id);
    while (s.Step()) {
      MocapSample row{};  // the stored columns, as the digest encodes them
      row.utime = s.ColumnInt64(0);
      row.frame = s.ColumnInt64(1);
      row.marker_id = s.ColumnInt64(2);
      for (int i = 0; i < 3; ++i) row.position_m[static_cast<std::size_t>(i)] = s.ColumnDouble(3 + i);
      row.occluded = s.ColumnInt64(6) != 0;
      if (verify) HashRow(row, &hasher);
      if (frames.empty() || frames.back().utime != row.utime || frames.back().frame != row.frame) {
        frames.push_back(MocapFrame{row.utime, row.frame, {}});
      }
      MarkerPosition marker;
      marker.name = s.ColumnText(7);
      marker.position_m = row.position_m;
      marker.occluded = row.occluded;
      frames.back().markers.push_back(std::move(marker));
    }
  }
  if (verify) CheckDigest(db, Stream::kMocap, trial_id, committed, hasher.Finish());
  return frames;
}

StreamDigest ComputeArmJointsDigest(Connection* db, int64_t trial_id) { return DigestOf<ArmJointSample>(db, trial_id); }

StreamDigest ComputeStreamDigest(Connection* db, Stream stream, int64_t trial_id) {
  switch (stream) {
    case Stream::kMocap:
      return DigestOf<MocapSample>(db, trial_id);
    case Stream::kForcePlate:
      return DigestOf<ForcePlateSample>(db, trial_id);
    case Stream::kTreadmill:
      return DigestOf<TreadmillSample>(db, trial_id);
    case Stream::kButton:
      return DigestOf<ButtonSample>(db, trial_id);
    case Stream::kArmStatus:
      return DigestOf<ArmStatusSample>(db, trial_id);
    case Stream::kArmCommand:
      return DigestOf<ArmCommandSample>(db, trial_id);
    case Stream::kController:
      return DigestOf<ControllerSample>(db, trial_id);
  }
  SLB_DEMAND(false, "unknown stream");
  return {};
}

int64_t CountSamples(Database* db, Stream stream, int64_t trial_id) {
  Statement& s = DatabaseAccess::Prepared(db, CountSqls()[static_cast<std::size_t>(stream)].c_str());
  ScopedReset reset(&s);
  s.Bind(1, trial_id);
  s.Step();
  return s.ColumnInt64(0);
}

int64_t CountStoredMessages(Database* db, Stream stream, int64_t trial_id) {
  if (stream != Stream::kMocap) return CountSamples(db, stream, trial_id);
  static constexpr const char* kFrames = "SELECT count(DISTINCT utime) FROM mocap_samples WHERE trial_id = ?";
  Statement& s = DatabaseAccess::Prepared(db, kFrames);
  ScopedReset reset(&s);
  s.Bind(1, trial_id);
  s.Step();
  return s.ColumnInt64(0);
}

}  // namespace slb::store
