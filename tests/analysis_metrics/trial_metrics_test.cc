// Metrics of synthetic trials written through the store API, against closed forms and the model:
// a participant standing still with a tilted trunk (CoM-SUP in closed form), plates with a known
// CoP offset, arms moving linearly at 1 kHz (resampled onto the mocap clock), occlusions dropped
// by the documented rule, and filtering per run of visible frames.
#include "analysis/metrics/trial_metrics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "analysis/metrics/study.h"
#include "common/error.h"
#include "model/study.h"
#include "model/system_model.h"
#include "tests/analysis_metrics/synthetic_study.h"

namespace slb::analysis {
namespace {

using slb::testing::SyntheticTrial;

// The notes about excluded trial metrics (constant synthetic forces also add a note that no GRF
// ellipse could be fitted).
std::vector<std::string> Excluded(const StudyMetrics& study) {
  std::vector<std::string> out;
  for (const auto& n : study.notes) {
    if (n.find("excluded") != std::string::npos) out.push_back(n);
  }
  return out;
}

class TrialMetricsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = std::make_unique<store::Database>(":memory:");
    models_ = LoadStudyModels(params_);
    session_ = slb::testing::AddParticipantSession(db_.get(), "P01", 1.74, 73.7);
  }
  // The last trial whole, as ComputeStudy's visitor sees it (StudyMetrics keeps its scalars only).
  const TrialRecord& Run(const SyntheticTrial& trial) {
    slb::testing::WriteTrial(db_.get(), session_, idx_++, trial, models_.marker_set, models_.backpack);
    study_ = ComputeStudy(db_.get(), params_, DamagedTrials::kRefuse, [this](const TrialRecord& t) { whole_ = t; });
    EXPECT_EQ(whole_.trial_id, study_.trials.back().trial_id);
    EXPECT_TRUE(study_.trials.back().series.t_s.empty()) << "the frames are released once the trial is reduced";
    return whole_;
  }
  MetricsParams params_;
  StudyModels models_;
  std::unique_ptr<store::Database> db_;
  std::int64_t session_{0};
  int idx_{0};
  StudyMetrics study_;
  TrialRecord whole_;
};

TEST_F(TrialMetricsTest, StandingStillWithATiltedTrunkGivesTheClosedForm) {
  SyntheticTrial trial;
  trial.tilt_rad = 0.3;
  const TrialSeries& s = Run(trial).series;
  const double expected = slb::testing::ClosedFormComSup(1.74, 73.7, 0.3);
  EXPECT_GT(expected, 0.04);
  ASSERT_EQ(s.frames, 200);
  EXPECT_EQ(s.com_valid, 200);
  EXPECT_NEAR(s.fs_hz, 100.0, 1e-9);
  for (int f = 0; f < s.frames; ++f) {
    ASSERT_NEAR(s.com_sup_m[f], expected, 1e-9) << f;
    EXPECT_NEAR(s.sup_x[f], 0.0, 1e-12);
    EXPECT_NEAR(s.com_x[f], expected, 1e-9);  // the trunk leans towards +x
  }
  EXPECT_NEAR(s.com_sup_mean_m, expected, 1e-9);
  EXPECT_FALSE(s.com_excluded);
  EXPECT_NEAR(s.t_s[0], 0.0, 1e-12);
  EXPECT_NEAR(s.t_s[199], 1.99, 1e-12);
}

TEST_F(TrialMetricsTest, PlatesWithAKnownLoadGiveTheirCopAndGrf) {
  SyntheticTrial trial;
  trial.plates[0].force_n = model::Vec3(12.0, -3.0, 500.0);
  trial.plates[0].cop_offset = model::Vec2(0.05, 0.02);
  trial.plates[1].force_n = model::Vec3(-2.0, 1.0, 300.0);
  trial.plates[1].cop_offset = model::Vec2(0.03, -0.01);
  const TrialSeries& s = Run(trial).series;
  // Fz-weighted mean of the plates' CoPs (origins at y = +-0.1); SUP at the origin.
  const model::Vec2 cop = (500.0 * model::Vec2(0.05, 0.12) + 300.0 * model::Vec2(0.03, -0.11)) / 800.0;
  EXPECT_EQ(s.cop_valid, 200);
  for (int f = 0; f < s.frames; ++f) {
    ASSERT_NEAR(s.cop_x[f], cop.x(), 1e-9);
    ASSERT_NEAR(s.cop_y[f], cop.y(), 1e-9);
    ASSERT_NEAR(s.cop_sup_m[f], cop.norm(), 1e-9);
    ASSERT_NEAR(s.grf_x_n[f], -10.0, 1e-9);  // on the body: minus the force on the plates
    ASSERT_NEAR(s.grf_y_n[f], 2.0, 1e-9);
  }
  EXPECT_NEAR(s.cop_sup_mean_m, cop.norm(), 1e-9);
}

TEST_F(TrialMetricsTest, UnloadedPlatesGiveNoCop) {
  SyntheticTrial trial;
  for (auto& p : trial.plates) p.force_n = model::Vec3(0.0, 0.0, 5.0);  // below min_fz_n
  const TrialRecord& r = Run(trial);
  EXPECT_EQ(r.series.cop_valid, 0);
  EXPECT_TRUE(r.series.cop_excluded);
  EXPECT_TRUE(std::isnan(r.series.cop_sup_mean_m));
  EXPECT_FALSE(r.series.com_excluded);
}

TEST_F(TrialMetricsTest, ArmsAreResampledOntoTheMocapClockAndEnterTheCom) {
  SyntheticTrial trial;
  trial.condition = model::Condition::kNoComp;
  trial.with_backpack = true;
  trial.tilt_rad = 0.2;
  for (int a = 0; a < 2; ++a) {
    const auto& home = models_.backpack.arms[a].home_rad;
    trial.q0[a] = Eigen::Map<const model::FullJoints>(home.data());
    trial.qdot[a] << 0.3, -0.2, 0.25 * (a ? 1 : -1), 0.4, 0.0, 0.0, 0.0;
  }
  trial.arm_offset_us = 437;  // arm samples fall between mocap frames: interpolation is needed
  const TrialSeries& s = Run(trial).series;
  model::SystemModel system;
  system.human = model::ComputeHumanSegments(models_.anthropometrics, 1.74, 73.7);
  system.backpack = models_.backpack;
  model::SystemData data;
  std::array<model::FullJoints, model::kMaxArms> q;
  for (auto& qa : q) qa.setZero();
  ASSERT_EQ(s.com_valid, 200);
  double max_diff = 0.0, spread = 0.0;
  for (int f = 0; f < s.frames; ++f) {
    const double t = s.t_s[f];
    const model::Pose trunk = slb::testing::TrunkPose(trial, t);
    for (int a = 0; a < 2; ++a) q[a] = trial.q0[a] + trial.qdot[a] * t;
    const model::Vec3 half(0.0, 0.5 * trial.hip_width_m, 0.0);
    model::ComputeSystem(system, trunk.translation() + half, trunk.translation() - half, trunk, q, &data);
    const double expected = std::hypot(data.com.x() - trunk.translation().x(), data.com.y() - trunk.translation().y());
    max_diff = std::max(max_diff, std::abs(s.com_sup_m[f] - expected));
    spread = std::max(spread, std::abs(s.com_sup_m[f] - s.com_sup_m[0]));
  }
  EXPECT_LT(max_diff, 1e-9);
  EXPECT_GT(spread, 1e-3);  // the arms really moved the CoM
  // And the backpack changes the CoM compared with the human alone.
  EXPECT_GT(std::abs(s.com_sup_m[0] - slb::testing::ClosedFormComSup(1.74, 73.7, 0.2)), 1e-3);
}

TEST_F(TrialMetricsTest, WithoutArmSamplesTheComIsExcludedAndTheCopKept) {
  SyntheticTrial trial;
  trial.condition = model::Condition::kComp;
  trial.with_backpack = true;
  trial.arm_samples = false;
  const TrialRecord& r = Run(trial);
  EXPECT_TRUE(r.series.com_excluded);
  EXPECT_NE(r.series.com_reason.find("no arm_status samples"), std::string::npos) << r.series.com_reason;
  EXPECT_FALSE(r.series.cop_excluded);
  ASSERT_EQ(Excluded(study_).size(), 1u);
  EXPECT_NE(Excluded(study_)[0].find("CoM-SUP excluded"), std::string::npos);
  EXPECT_EQ(study_.means.at(model::Task::kFrontalBow).count(kComSup), 0u);
}

TEST_F(TrialMetricsTest, OccludedFramesAreDroppedNeverFilledIn) {
  SyntheticTrial trial;
  trial.tilt_rad = 0.25;
  for (int f = 50; f < 60; ++f) trial.occluded.insert({"LHIP", f});
  trial.occluded.insert({"RHIP", 80});
  trial.occluded.insert({"RHIP", 82});  // frame 81 alone between: a run of 1, too short to filter
  for (int f = 0; f < 200; ++f) {  // two backpack markers lost: three remain, the trunk is still fitted
    trial.occluded.insert({"BP_TL", f});
    trial.occluded.insert({"BP_C", f});
  }
  const TrialSeries& s = Run(trial).series;
  const double expected = slb::testing::ClosedFormComSup(1.74, 73.7, 0.25);
  int dropped = 0;
  for (int f = 0; f < s.frames; ++f) {
    const bool gone = (f >= 50 && f < 60) || (f >= 80 && f <= 82);
    if (gone) {
      EXPECT_TRUE(std::isnan(s.com_sup_m[f])) << f;
      EXPECT_TRUE(std::isnan(s.cop_sup_m[f])) << f;
      EXPECT_TRUE(std::isnan(s.sup_x[f])) << f;
      ++dropped;
    } else {
      EXPECT_NEAR(s.com_sup_m[f], expected, 1e-9) << f;
    }
  }
  EXPECT_EQ(s.com_valid, 200 - dropped);
  EXPECT_EQ(s.cop_valid, 200 - dropped);
  EXPECT_NEAR(s.com_sup_mean_m, expected, 1e-9);
}

TEST_F(TrialMetricsTest, ATrialWithFewerThanHalfItsFramesValidIsExcludedAndReported) {
  SyntheticTrial trial;
  for (int f = 0; f < 101; ++f) trial.occluded.insert({"RHIP", f});
  const TrialRecord& r = Run(trial);
  EXPECT_EQ(r.series.com_valid, 99);
  EXPECT_TRUE(r.series.com_excluded);
  EXPECT_TRUE(r.series.cop_excluded);
  EXPECT_TRUE(std::isnan(r.series.com_sup_mean_m));
  ASSERT_EQ(Excluded(study_).size(), 2u);
  EXPECT_NE(Excluded(study_)[0].find("99 of 200 frames valid"), std::string::npos) << Excluded(study_)[0];
  EXPECT_TRUE(study_.means.empty() || study_.means.at(model::Task::kFrontalBow).empty());
}

// Issue 25 item 10: a trial excluded because markers the model needs are missing says which
// markers of the marker set it never had (an imported C3D labelled with other names).
TEST_F(TrialMetricsTest, AnExclusionNamesTheMarkersTheTrialNeverHad) {
  SyntheticTrial trial;
  for (int f = 0; f < 200; ++f) {
    trial.occluded.insert({"LHIP", f});
    trial.occluded.insert({"BP_C", f});
  }
  const TrialRecord& r = Run(trial);
  ASSERT_TRUE(r.series.com_excluded);
  ASSERT_TRUE(r.series.cop_excluded);
  for (const std::string& reason : {r.series.com_reason, r.series.cop_reason}) {
    EXPECT_NE(reason.find("markers of the marker set never seen in this trial: "), std::string::npos)
        << reason;
    EXPECT_NE(reason.find("LHIP"), std::string::npos) << reason;
    EXPECT_NE(reason.find("BP_C"), std::string::npos) << reason;
    EXPECT_EQ(reason.find("RHIP"), std::string::npos) << "RHIP was seen: " << reason;
  }
}

// Issue 22 finding 4: a trial that lost 40 % of its frames (every marker and plate of frames 60-139
// never stored; its duration is still 2 s) had valid fraction 1.0 against the frames present. Now
// the fraction counts against the 200 frames its duration implies, and below the threshold the
// trial's metrics are excluded, saying how many frames are missing.
TEST_F(TrialMetricsTest, TheValidFractionCountsTheFramesTheDurationImplies) {
  SyntheticTrial trial;
  for (int f = 60; f < 140; ++f) trial.lost_frames.insert(f);
  const TrialRecord& r = Run(trial);
  EXPECT_EQ(r.series.frames, 120);
  EXPECT_EQ(r.series.frames_expected, 200);
  EXPECT_EQ(r.series.com_valid, 120);
  EXPECT_FALSE(r.series.com_excluded);  // 60 % >= the default 50 %
  params_.min_valid_fraction = 0.7;
  study_ = ComputeStudy(db_.get(), params_);
  const TrialRecord& strict = study_.trials.back();
  EXPECT_TRUE(strict.series.com_excluded);
  EXPECT_TRUE(strict.series.cop_excluded);
  ASSERT_EQ(Excluded(study_).size(), 2u);
  EXPECT_NE(Excluded(study_)[0].find("120 of 200 frames valid (60%); 80 of the 200 frames its 2.00 s imply are missing"),
            std::string::npos)
      << Excluded(study_)[0];
}

TEST_F(TrialMetricsTest, MarkersAreFilteredPerRunBeforeTheSupIsDerived) {
  SyntheticTrial trial;
  trial.tilt_rad = 0.1;
  trial.shift_x = [](double t) { return 0.05 * std::sin(2.0 * M_PI * 1.5 * t) + 0.1 * t; };
  for (int f = 100; f < 105; ++f) {
    trial.occluded.insert({"LHIP", f});
    trial.occluded.insert({"RHIP", f});
  }
  const TrialSeries& s = Run(trial).series;
  const TransferFunction tf = ButterworthLowPass(1, 2.0, 100.0);
  std::vector<double> a, b;
  for (int f = 0; f < 100; ++f) a.push_back(trial.shift_x(0.01 * f));
  for (int f = 105; f < 200; ++f) b.push_back(trial.shift_x(0.01 * f));
  const auto fa = FiltFilt(tf, a, PadConvention::kMatlab);
  const auto fb = FiltFilt(tf, b, PadConvention::kMatlab);
  double raw_diff = 0.0;
  for (int f = 0; f < 100; ++f) {
    ASSERT_NEAR(s.sup_x[f], fa[f], 1e-12) << f;
    raw_diff = std::max(raw_diff, std::abs(s.sup_x[f] - a[f]));
  }
  for (int f = 105; f < 200; ++f) ASSERT_NEAR(s.sup_x[f], fb[f - 105], 1e-12) << f;
  EXPECT_GT(raw_diff, 1e-3);  // the filter did something
  // The rigid body moved as a whole: filtering is linear, so CoM-SUP keeps its closed form.
  for (int f = 0; f < 200; ++f) {
    if (!std::isnan(s.com_sup_m[f])) {
      EXPECT_NEAR(s.com_sup_m[f], slb::testing::ClosedFormComSup(1.74, 73.7, 0.1), 1e-9);
    }
  }
}

TEST_F(TrialMetricsTest, TimeStartsAtTheTrialStartOrAtTheFirstFrameWhenThatIsOffTheMocapClock) {
  SyntheticTrial on_clock;
  on_clock.stored_start_utime = on_clock.start_utime - 250'000;  // belt started 0.25 s before the first frame
  EXPECT_NEAR(Run(on_clock).series.t_s[0], 0.25, 1e-12);
  EXPECT_TRUE(study_.notes.empty() || study_.notes[0].find("start_utime") == std::string::npos);
  SyntheticTrial off_clock;
  off_clock.repetition = 2;
  off_clock.stored_start_utime = on_clock.start_utime + 90'000'000;  // after the last frame
  EXPECT_NEAR(Run(off_clock).series.t_s[0], 0.0, 1e-12);
  bool noted = false;
  for (const auto& n : study_.notes) noted = noted || n.find("not on the motion-capture clock") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST_F(TrialMetricsTest, ACutoffAboveNyquistIsABadParameter) {
  params_.cutoff_hz = 60.0;
  SyntheticTrial trial;
  EXPECT_THROW(Run(trial), Error);
}

}  // namespace
}  // namespace slb::analysis
