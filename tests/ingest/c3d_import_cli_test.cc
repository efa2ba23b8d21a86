// slb import c3d / report / export c3d on a real C3D file with force plates: c3d.org sample01
// Eb015pi.c3d (BTKData, BSD, tests/data/c3d), a walk over two AMTI plates (type 2) with four pelvis
// markers and no backpack markers, mapped by data/markersets/c3d_map_eb015.toml. What is checked,
// and against what:
//  - the stored hips are the means of the file's pelvis markers in the world frame of the map
//    (world x = file y, world y = -file x), occluded exactly where a pelvis marker is invalid;
//  - the CoP of the stored plate rows by the store's formula (O + (-M_y/F_z, M_x/F_z), SCHEMA.md)
//    equals the CoP the reader computes in each plate's own frame (force_plates.h), per sample;
//    the stored force points down (the file's channels give the reaction: Fz > 0 in its z-up frame);
//  - the report's cop_sup_mean_m equals a CoP-SUP computed here from the file (the reader's points
//    and plate wrenches, rotated and negated here, each signal low-passed with the analysis' own
//    Butterworth filtfilt over its valid runs, CoP by the plate formula, SUP = mean of the hips);
//  - `slb export c3d` of the trial read back: the points equal the file's (rotated), the forces the
//    file's (rotated, negated), the CoP the file's, the corners the file's, the events' times.
#include <unistd.h>

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "tests/support/small_disk.h"
#include "tests/support/subprocess.h"
#include "analysis/filter/butterworth.h"
#include "analysis/io/c3d/c3d_reader.h"
#include "analysis/io/c3d/c3d_writer.h"
#include "analysis/io/c3d/force_plates.h"
#include "model/study.h"
#include "store/database.h"
#include "store/sample_io.h"

namespace slb {
namespace {

namespace fs = std::filesystem;
namespace c3d = analysis::c3d;

const std::string kSlb = std::string(SLB_BINARY_DIR) + "/apps/slb/slb";
const std::string kFile = std::string(SLB_C3D_TEST_DATA_DIR) + "/Eb015pi.c3d";
const std::string kMap = std::string(SLB_TEST_DATA_DIR) + "/markersets/c3d_map_eb015.toml";

// world = R file (the map's [frame]: x = +y, y = -x, z = +z).
Eigen::Matrix3d Rotation() {
  Eigen::Matrix3d r;
  r << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  return r;
}

class C3dImportCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slb_c3d_import_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "study.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  testing::CommandResult Slb(const std::string& args) {
    return testing::RunCommand(kSlb + " " + args + " 2>&1");
  }
  void AddParticipant() {
    const auto r = Slb("participant add --db " + db_ + " --id P01 --height 1.75 --mass 70");
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  std::int64_t ImportEb015() {
    AddParticipant();
    const auto r = Slb("import c3d " + kFile + " --db " + db_ +
                       " --participant P01 --task frontal_bow --condition HOnly --map " + kMap);
    EXPECT_EQ(r.exit_code, 0) << r.out;
    EXPECT_NE(r.out.find("450 frames at 50 Hz"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("points out of the plate"), std::string::npos)
        << r.out;  // the reaction, stored negated
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database db(db_, ro);
    const auto sessions = db.ListSessions("P01");
    EXPECT_EQ(sessions.size(), 1u);
    if (sessions.empty()) return 0;
    const auto trials = db.ListTrials(sessions[0].id);
    EXPECT_EQ(trials.size(), 1u);
    return trials.empty() ? 0 : trials[0].id;
  }
  fs::path dir_;
  std::string db_;
};

// Zero-phase low-pass of `x` over each run of valid samples (runs no longer than the padding
// become invalid), as the analysis' README states its rule.
void FilterRunsHere(const analysis::TransferFunction& tf, std::vector<double>* x,
                    std::vector<std::uint8_t>* valid) {
  const int pad = analysis::FiltFiltPadLength(tf, analysis::PadConvention::kMatlab);
  const int n = static_cast<int>(x->size());
  for (int b = 0; b < n;) {
    if (!(*valid)[b]) {
      ++b;
      continue;
    }
    int e = b;
    while (e < n && (*valid)[e]) ++e;
    if (e - b <= pad) {
      for (int i = b; i < e; ++i) (*valid)[i] = 0;
    } else {
      const std::vector<double> y = analysis::FiltFilt(
          tf, std::vector<double>(x->begin() + b, x->begin() + e), analysis::PadConvention::kMatlab);
      std::copy(y.begin(), y.end(), x->begin() + b);
    }
    b = e;
  }
}

TEST_F(C3dImportCliTest, StoredRowsAreTheFilesInTheWorldFrame) {
  const std::int64_t trial = ImportEb015();
  ASSERT_GT(trial, 0);
  const c3d::C3dFile f = c3d::ReadC3d(kFile);
  std::vector<std::string> warnings;
  const std::vector<c3d::ForcePlate> plates = c3d::ReadForcePlates(f, true, &warnings);
  ASSERT_EQ(plates.size(), 2u);
  const Eigen::Matrix3d R = Rotation();
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_, ro);

  // Markers: 26 labels + LHIP, RHIP per frame.
  const auto frames = store::ReadMocapFrames(&db, trial);
  ASSERT_EQ(frames.size(), 450u);
  const auto index = [&](const char* l) {
    return static_cast<int>(std::find(f.point_labels.begin(), f.point_labels.end(), l) -
                            f.point_labels.begin());
  };
  const int pv1 = index("PV1"), pv2 = index("PV2"), pv3 = index("PV3"), pv4 = index("pv4");
  int occluded_hips = 0;
  for (int k = 0; k < 450; ++k) {
    ASSERT_EQ(frames[k].markers.size(), 28u);
    ASSERT_EQ(frames[k].utime - frames[0].utime, 20000 * k);
    for (const auto& m : frames[k].markers) {
      if (m.name != "LHIP" && m.name != "RHIP") continue;
      const int a = m.name == "RHIP" ? pv1 : pv3, b = m.name == "RHIP" ? pv2 : pv4;
      const bool valid = f.Valid(k, a) && f.Valid(k, b);
      ASSERT_EQ(m.occluded, !valid) << m.name << " frame " << k;
      if (!valid) {
        ++occluded_hips;
        continue;
      }
      const Eigen::Vector3d want = R * (f.Point(k, a) + f.Point(k, b)) / 2.0;
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(m.position_m[c], want[c], 1e-12) << m.name << " frame " << k;
    }
  }
  EXPECT_GT(occluded_hips, 0);  // the file has gaps in PV2/PV3: they must show as occlusions

  // Plates: 1800 samples each; CoP by the store's formula = the reader's CoP (plate frame), rotated.
  const auto rows = store::ReadForcePlate(&db, trial);
  ASSERT_EQ(rows.size(), 2u * 1800u);
  std::map<int, int> seen;
  double max_cop_err = 0.0, min_fz = 0.0;
  for (const auto& r : rows) {
    const int s = seen[r.plate]++;
    ASSERT_EQ(r.utime - frames[0].utime, 5000 * s);
    const c3d::PlateSample ps =
        c3d::ComputePlateSample(plates[r.plate], &f.analog[static_cast<std::size_t>(s) * f.num_analog]);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(r.force_n[c], -(R * ps.force_n)[c], 1e-9);
    min_fz = std::min(min_fz, r.force_n[2]);
    if (std::abs(r.force_n[2]) < 20.0) continue;
    const Eigen::Vector2d cop(r.origin_m[0] - r.moment_nm[1] / r.force_n[2],
                              r.origin_m[1] + r.moment_nm[0] / r.force_n[2]);
    const Eigen::Vector3d want = R * ps.cop_m;
    max_cop_err = std::max(max_cop_err, (cop - want.head<2>()).norm());
  }
  // Not exact: the file's plates tilt by up to 0.17 deg (corner heights 0.6 .. 2.1 mm over 0.5 m);
  // the reader intersects the line of action with the tilted surface, the store's formula with the
  // horizontal plane through the centre. Their distance is bounded by |r_P| tan(tilt) ~ 0.3 mm x
  // (|F_h| / F_z + 1); a wrong frame, sign or centre would be centimetres off.
  EXPECT_LT(max_cop_err, 1e-3);
  EXPECT_GT(max_cop_err, 1e-6);  // the tilt is real: the two computations are not the same formula
  EXPECT_LT(min_fz, -800.0);     // about the walker's weight, pressing down

  // Events: the file's three, at their times on the trial's clock.
  const auto events = db.ListEvents(db.GetTrial(trial).spec.session_id);
  std::vector<std::pair<std::string, double>> c3d_events;
  for (const auto& e : events)
    if (e.kind == "c3d_event")
      c3d_events.emplace_back(e.detail, 1e-6 * static_cast<double>(e.utime - frames[0].utime));
  ASSERT_EQ(c3d_events.size(), 3u);
  EXPECT_EQ(c3d_events[0].first, R"({"context":"","label":"RIC"})");
  EXPECT_NEAR(c3d_events[0].second, f.events[0].time_s - f.first_frame / 50.0, 1e-6);
}

TEST_F(C3dImportCliTest, ReportCopSupEqualsAnIndependentComputation) {
  const std::int64_t trial = ImportEb015();
  ASSERT_GT(trial, 0);
  const auto r = Slb("report --db " + db_ + " --out " + (dir_ / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;

  // Here, from the file.
  const c3d::C3dFile f = c3d::ReadC3d(kFile);
  std::vector<std::string> warnings;
  const std::vector<c3d::ForcePlate> plates = c3d::ReadForcePlates(f, true, &warnings);
  const Eigen::Matrix3d R = Rotation();
  const int n = f.num_frames, ns = f.num_analog_samples();
  ASSERT_EQ(ns, 4 * n);
  const auto tf = analysis::ButterworthLowPass(1, 2.0, 50.0);
  const auto tf_plate = analysis::ButterworthLowPass(1, 2.0, 200.0);
  const auto index = [&](const char* l) {
    return static_cast<int>(std::find(f.point_labels.begin(), f.point_labels.end(), l) -
                            f.point_labels.begin());
  };
  std::array<std::array<std::vector<double>, 2>, 2> hip;  // [right, left][x, y]
  std::array<std::vector<std::uint8_t>, 2> hip_valid;
  const int markers[2][2] = {{index("PV1"), index("PV2")}, {index("PV3"), index("pv4")}};
  for (int h = 0; h < 2; ++h) {
    for (auto& c : hip[h]) c.assign(n, 0.0);
    hip_valid[h].assign(n, 0);
    for (int k = 0; k < n; ++k) {
      if (!f.Valid(k, markers[h][0]) || !f.Valid(k, markers[h][1])) continue;
      const Eigen::Vector3d p = R * (f.Point(k, markers[h][0]) + f.Point(k, markers[h][1])) / 2.0;
      hip[h][0][k] = p.x();
      hip[h][1][k] = p.y();
      hip_valid[h][k] = 1;
    }
    for (int c = 0; c < 2; ++c) {
      std::vector<std::uint8_t> v = hip_valid[h];
      FilterRunsHere(tf, &hip[h][c], &v);
      if (c == 1) hip_valid[h] = v;
    }
  }
  std::array<std::array<std::vector<double>, 6>, 2>
      wrench;  // world F, M about the centre, force on the plate
  std::array<std::vector<std::uint8_t>, 2> plate_valid;
  for (int p = 0; p < 2; ++p) {
    for (auto& c : wrench[p]) c.resize(ns);
    plate_valid[p].assign(ns, 1);
    for (int s = 0; s < ns; ++s) {
      const c3d::PlateSample w =
          c3d::ComputePlateSample(plates[p], &f.analog[static_cast<std::size_t>(s) * f.num_analog]);
      const Eigen::Vector3d F = -(R * w.force_n), M = -(R * w.moment_nm);
      for (int c = 0; c < 3; ++c) {
        wrench[p][c][s] = F[c];
        wrench[p][3 + c][s] = M[c];
      }
    }
    for (auto& c : wrench[p]) FilterRunsHere(tf_plate, &c, &plate_valid[p]);
  }
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < n; ++k) {
    if (!hip_valid[0][k] || !hip_valid[1][k]) continue;
    const Eigen::Vector2d sup((hip[0][0][k] + hip[1][0][k]) / 2, (hip[0][1][k] + hip[1][1][k]) / 2);
    Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
    double fz_sum = 0.0;
    for (int p = 0; p < 2; ++p) {
      const int s = 4 * k;
      const double fz = wrench[p][2][s];
      if (std::abs(fz) < 20.0) continue;
      const Eigen::Vector3d c = R * plates[p].centre_m;
      const Eigen::Vector2d cop(c.x() - wrench[p][4][s] / fz, c.y() + wrench[p][3][s] / fz);
      weighted += fz * cop;
      fz_sum += fz;
    }
    if (fz_sum == 0.0) continue;
    sum += (weighted / fz_sum - sup).norm();
    ++count;
  }
  ASSERT_GT(count, 225);  // more than half of the frames: not excluded
  const double expected = sum / count;

  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_, ro);
  std::optional<double> cop_sup, com_sup;
  bool com_row = false;
  for (const auto& row : db.ReadAnalysisResults(1)) {
    if (row.trial_id != trial) continue;
    if (row.metric == "cop_sup_mean_m") cop_sup = row.value;
    if (row.metric == "com_sup_mean_m") {
      com_row = true;
      com_sup = row.value;
    }
  }
  ASSERT_TRUE(cop_sup.has_value());
  EXPECT_NEAR(*cop_sup, expected, 1e-9) << "frames used here: " << count;
  EXPECT_GT(*cop_sup, 0.01);  // a walk: the CoP is under a foot, centimetres from the pelvis
  EXPECT_LT(*cop_sup, 0.5);
  EXPECT_TRUE(com_row);
  EXPECT_FALSE(com_sup.has_value());  // no backpack markers: CoM-SUP is excluded, never made up
}

TEST_F(C3dImportCliTest, ExportedTrialReadsBackAsTheOriginalFile) {
  const std::int64_t trial = ImportEb015();
  ASSERT_GT(trial, 0);
  const std::string out = (dir_ / "trial.c3d").string();
  const auto r = Slb("export c3d --db " + db_ + " --trial " + std::to_string(trial) + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("recorded corners"), std::string::npos) << r.out;
  const c3d::C3dFile orig = c3d::ReadC3d(kFile);
  const c3d::C3dFile back = c3d::ReadC3d(out);
  EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
  const Eigen::Matrix3d R = Rotation();
  ASSERT_EQ(back.num_frames, orig.num_frames);
  EXPECT_EQ(back.point_rate_hz, 50.0);
  EXPECT_EQ(back.analog_rate_hz, 200.0);
  ASSERT_EQ(back.num_points, orig.num_points + 2);  // + LHIP, RHIP
  for (int p = 0; p < orig.num_points; ++p) {
    ASSERT_EQ(back.point_labels[p], orig.point_labels[p]);
    for (int k = 0; k < orig.num_frames; ++k) {
      ASSERT_EQ(back.Valid(k, p), orig.Valid(k, p)) << orig.point_labels[p] << " frame " << k;
      if (!orig.Valid(k, p)) continue;
      const Eigen::Vector3d want = R * orig.Point(k, p);
      ASSERT_LT((back.Point(k, p) - want).norm(), 1e-6)
          << orig.point_labels[p] << " frame " << k;  // float32 mm
    }
  }
  std::vector<std::string> w1, w2;
  const auto po = c3d::ReadForcePlates(orig, true, &w1);
  const auto pb = c3d::ReadForcePlates(back, true, &w2);
  ASSERT_EQ(pb.size(), 2u);
  EXPECT_TRUE(w2.empty());
  double max_f = 0, max_cop = 0, max_corner = 0;
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(pb[p].type, 2);
    for (int k = 0; k < 4; ++k)
      max_corner = std::max(max_corner, (pb[p].corners_m[k] - R * po[p].corners_m[k]).norm());
    for (int s = 0; s < orig.num_analog_samples(); ++s) {
      const auto a =
          c3d::ComputePlateSample(po[p], &orig.analog[static_cast<std::size_t>(s) * orig.num_analog]);
      const auto b =
          c3d::ComputePlateSample(pb[p], &back.analog[static_cast<std::size_t>(s) * back.num_analog]);
      max_f = std::max(max_f, (b.force_n + R * a.force_n).norm());
      if (std::abs(a.force_n.z()) > 20) max_cop = std::max(max_cop, (b.cop_m - R * a.cop_m).norm());
    }
  }
  EXPECT_LT(max_f, 1e-3);    // N, float32 of values up to 840 N
  EXPECT_LT(max_cop, 1e-5);  // m
  EXPECT_LT(max_corner, 1e-6);
  int c3d_events = 0;
  for (const auto& e : back.events) {
    for (const auto& o : orig.events) {
      if (o.label == e.label) {
        ++c3d_events;
        EXPECT_NEAR(e.time_s, o.time_s - orig.first_frame / 50.0, 1e-5) << e.label;
      }
    }
  }
  EXPECT_EQ(c3d_events, 3);
}

// The writer's own round trip on a stored trial without import geometry: occlusions, two plates at
// 4x the frame rate, moments about the stored origin (0.5 m square outline).
TEST_F(C3dImportCliTest, RecordedTrialExportsAndReadsBackEqual) {
  std::int64_t trial = 0;
  {
    store::Database db(db_);
    db.AddParticipant({"P01", 1.75, 70.0, std::nullopt, std::nullopt, ""});
    const std::int64_t session = db.CreateSession({"P01", "balance_study", "", "test", "sim", std::nullopt});
    store::TrialSpec spec;
    spec.session_id = session;
    spec.task = model::Task::kFrontalBow;
    spec.condition = model::Condition::kHOnly;
    spec.start_utime = 1'000'000;
    trial = db.StartTrial(spec);
    std::vector<store::AnySample> rows;
    const std::int64_t a = db.MarkerId("LHIP"), b = db.MarkerId("RHIP");
    for (int k = 0; k < 100; ++k) {
      for (const auto id : {a, b}) {
        store::MocapSample m;
        m.trial_id = trial;
        m.utime = 1'000'000 + 10'000 * k;
        m.frame = k;
        m.marker_id = id;
        m.occluded = id == b && k % 7 == 3;
        m.position_m = {0.01 * k, id == a ? 0.1 : -0.1, 0.9 + 0.001 * k};
        if (m.occluded) m.position_m = {NAN, NAN, NAN};
        rows.push_back(m);
      }
    }
    for (int s = 0; s < 400; ++s) {
      for (int p = 0; p < 2; ++p) {
        store::ForcePlateSample fp;
        fp.trial_id = trial;
        fp.utime = 1'000'000 + 2'500 * s;
        fp.plate = p;
        fp.force_n = {5.0 + p, -3.0, -350.0 - s};
        fp.moment_nm = {10.0 + 0.1 * s, -20.0, 1.5};
        fp.origin_m = {0.3, p == 0 ? 0.25 : -0.25, 0.0};
        rows.push_back(fp);
      }
    }
    ASSERT_EQ(store::InsertSamples(&db, rows).rejected, 0);
    db.FinishTrial(trial, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 1.0);
  }
  const std::string out = (dir_ / "rec.c3d").string();
  const auto r = Slb("export c3d --db " + db_ + " --trial " + std::to_string(trial) + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("nominal corners"), std::string::npos) << r.out;
  const c3d::C3dFile back = c3d::ReadC3d(out);
  ASSERT_EQ(back.num_frames, 100);
  EXPECT_EQ(back.point_rate_hz, 100.0);
  EXPECT_EQ(back.analog_per_frame, 4);
  for (int k = 0; k < 100; ++k) {
    EXPECT_TRUE(back.Valid(k, 0));
    EXPECT_EQ(back.Valid(k, 1), k % 7 != 3);
    EXPECT_NEAR(back.Point(k, 0).x(), 0.01 * k, 1e-7);
    EXPECT_NEAR(back.Point(k, 0).z(), 0.9 + 0.001 * k, 1e-7);
  }
  std::vector<std::string> w;
  const auto plates = c3d::ReadForcePlates(back, true, &w);
  ASSERT_EQ(plates.size(), 2u);
  for (int p = 0; p < 2; ++p) {
    EXPECT_NEAR((plates[p].centre_m - Eigen::Vector3d(0.3, p == 0 ? 0.25 : -0.25, 0.0)).norm(), 0.0, 1e-7);
    for (int s = 0; s < 400; s += 37) {
      const auto ps =
          c3d::ComputePlateSample(plates[p], &back.analog[static_cast<std::size_t>(s) * back.num_analog]);
      EXPECT_NEAR(ps.force_n.x(), 5.0 + p, 1e-4);
      EXPECT_NEAR(ps.force_n.z(), -350.0 - s, 1e-3);
      // About the surface centre = the stored origin: the moment comes back as stored.
      EXPECT_NEAR(ps.moment_nm.x(), 10.0 + 0.1 * s, 1e-4);
      EXPECT_NEAR(ps.moment_nm.y(), -20.0, 1e-4);
      // CoP by hand: O + (-My/Fz, Mx/Fz).
      EXPECT_NEAR(ps.cop_m.x(), 0.3 - (-20.0) / (-350.0 - s), 1e-7);
    }
  }

  // And back into a database: the re-imported rows are the rows exported (float32 in the file).
  const std::string db2 = (dir_ / "re.db").string();
  ASSERT_EQ(Slb("participant add --db " + db2 + " --id P01 --height 1.75 --mass 70").exit_code, 0);
  const auto imp = Slb("import c3d " + out + " --db " + db2 + " --participant P01 --task frontal_bow --condition HOnly");
  ASSERT_EQ(imp.exit_code, 0) << imp.out;
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database a(db_, ro), b(db2, ro);
  const auto ra = store::ReadForcePlate(&a, trial), rb = store::ReadForcePlate(&b, 1);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t k = 0; k < ra.size(); ++k) {
    ASSERT_EQ(ra[k].plate, rb[k].plate);
    ASSERT_EQ(rb[k].utime - rb[0].utime, ra[k].utime - ra[0].utime);
    for (int c = 0; c < 3; ++c) {
      ASSERT_NEAR(rb[k].force_n[c], ra[k].force_n[c], 1e-4);
      ASSERT_NEAR(rb[k].moment_nm[c], ra[k].moment_nm[c], 1e-4);
      ASSERT_NEAR(rb[k].origin_m[c], ra[k].origin_m[c], 1e-7);
    }
  }
  EXPECT_EQ(store::CountSamples(&b, store::Stream::kMocap, 1), 200);
}

// Issue 22 finding 6: `slb import c3d` stored a marker 300 km away as a completed trial (and the
// report gave CoP-SUP = 85 km), and a file with 0 points as a completed trial without samples. Now
// the live recorder's bounds (comm/plausible.h) refuse the file, naming the frame and the point, and
// a file without samples is refused; a file cut short is an error naming the byte. Nothing written.
TEST_F(C3dImportCliTest, AbsurdEmptyOrCutFilesAreRefused) {
  AddParticipant();
  analysis::c3d::C3dWriteData d;
  d.num_frames = 50;
  d.point_labels = {"LASI", "RASI"};
  for (int k = 0; k < d.num_frames; ++k) {
    for (int p = 0; p < 2; ++p) {
      d.xyz_m.push_back(0.01 * k);
      d.xyz_m.push_back(p == 0 ? 0.12 : -0.12);
      d.xyz_m.push_back(0.95);
    }
  }
  d.xyz_m[(20 * 2 + 1) * 3 + 0] = 3e5;  // frame 20 (as stored, from 0), RASI at x = 300 km
  const std::string far = (dir_ / "far.c3d").string();
  analysis::c3d::WriteC3d(far, d);
  auto r = Slb("import c3d " + far + " --db " + db_ + " --participant P01 --task frontal_bow --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(far + ": frame 20, point 'RASI': implausible x (m) 300000 is outside the lab"),
            std::string::npos)
      << r.out;

  // No point and no force plate: an analog channel (an EMG, say) only.
  analysis::c3d::C3dWriteData none;
  none.num_frames = 50;
  none.analog_labels = {"EMG1"};
  none.analog_units = {"V"};
  none.analog.assign(50, 0.001);
  const std::string empty = (dir_ / "empty.c3d").string();
  analysis::c3d::WriteC3d(empty, none);
  r = Slb("import c3d " + empty + " --db " + db_ + " --participant P01 --task frontal_bow --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no samples to import"), std::string::npos) << r.out;

  const std::string cut = (dir_ / "cut.c3d").string();
  d.xyz_m[(20 * 2 + 1) * 3 + 0] = 0.2;
  analysis::c3d::WriteC3d(cut, d);
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) - 1200);  // into the frames, past the padding
  r = Slb("import c3d " + cut + " --db " + db_ + " --participant P01 --task frontal_bow --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cut.c3d"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("byte"), std::string::npos) << r.out;

  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_, ro);
  EXPECT_TRUE(db.ListSessions("P01").empty());
}

// Issue 22 finding 9: a disk that filled during `slb import c3d` left an empty session and a running
// trial. On a tmpfs too small for the file's rows (a mount namespace of its own, `unshare -m`):
// exit 3, "disk full", and the database as it was: no session, no trial, integrity ok.
TEST_F(C3dImportCliTest, ADiskThatFillsLeavesNoSessionAndNoRunningTrial) {
  if (!slb::testing::SmallDiskPossible()) GTEST_SKIP() << "needs root and unshare -m";
  const std::string mnt = (dir_ / "mnt").string(), seen = (dir_ / "seen").string();
  fs::create_directories(mnt);
  fs::create_directories(seen);
  const std::string db = mnt + "/study.db";
  ASSERT_EQ(slb::testing::RunOnSmallDisk(
                mnt, 600,
                kSlb + " participant add --db " + db + " --id P01 --height 1.75 --mass 70 > /dev/null && " + kSlb +
                    " import c3d " + kFile + " --db " + db + " --participant P01 --task frontal_bow --condition HOnly "
                    "--map " + kMap + " > " + seen + "/out.txt 2>&1; echo \\$? > " + seen + "/rc; cp " + db + "* " +
                    seen + "/; true"),
            0);
  auto read = [&](const char* name) { return slb::testutil::ReadBytes(seen + "/" + name); };
  const std::string out = read("out.txt");
  EXPECT_EQ(read("rc"), "3\n") << out;
  EXPECT_NE(out.find("disk full"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing of the import was kept"), std::string::npos) << out;
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database copy(seen + "/study.db", ro);
  EXPECT_TRUE(copy.ListSessions("P01").empty()) << "an empty session was left";
  EXPECT_EQ(copy.IntegrityCheck(), "ok");
  ASSERT_TRUE(copy.GetParticipant("P01").has_value());  // what was there before is kept
}

TEST_F(C3dImportCliTest, BadInputChangesNothing) {
  AddParticipant();
  const std::string bad_map = (dir_ / "bad.toml").string();
  std::ofstream(bad_map) << "[markers]\nLHIP = [\"PV3\", \"NOPE\"]\n";
  auto r = Slb("import c3d " + kFile + " --db " + db_ +
               " --participant P01 --task frontal_bow --condition HOnly --map " + bad_map);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("label 'NOPE' is not in"), std::string::npos) << r.out;
  std::ofstream(bad_map) << "[markers]\nHIPS = [\"PV3\"]\n";
  r = Slb("import c3d " + kFile + " --db " + db_ +
          " --participant P01 --task frontal_bow --condition HOnly --map " + bad_map);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("'HIPS' is not a marker of"), std::string::npos) << r.out;
  std::ofstream(bad_map) << "[frame]\nx = \"+y\"\ny = \"+x\"\nz = \"+z\"\n";
  r = Slb("import c3d " + kFile + " --db " + db_ +
          " --participant P01 --task frontal_bow --condition HOnly --map " + bad_map);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("right-handed"), std::string::npos) << r.out;
  r = Slb("import c3d " + kFile + " " + (dir_ / "missing.c3d").string() + " --db " + db_ +
          " --participant P01 --task frontal_bow --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = Slb("import c3d " + kFile + " --db " + db_ + " --participant P02 --task frontal_bow --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no participant 'P02'"), std::string::npos) << r.out;
  r = Slb("import c3d " + kFile + " --db " + db_ + " --participant P01 --task walk --condition HOnly");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--task"), std::string::npos) << r.out;
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_, ro);
  EXPECT_TRUE(db.ListSessions("P01").empty());
}

}  // namespace
}  // namespace slb
