// Study-level metrics: per participant x condition means over trials, statistics in stats.json
// against FACTS.md section 4 (a study whose means are the reference data set, scaled), and stored
// analyses (a new id per run, earlier ones kept).
#include "analysis/metrics/study.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "analysis/metrics/analysis_store.h"
#include "analysis/metrics/study_stats.h"
#include "analysis/stats/holm.h"
#include "common/error.h"
#include "store/database_access.h"
#include "model/study.h"
#include "tests/analysis_metrics/synthetic_study.h"

namespace slb::analysis {
namespace {

using slb::testing::SyntheticTrial;

// FACTS.md section 4 reference data (10 participants x 3 conditions).
const double kReference[10][3] = {{12.1, 14.3, 15.2}, {10.4, 11.9, 13.8}, {11.8, 11.2, 14.1}, {9.7, 12.5, 12.9},
                                  {13.2, 14.8, 13.9}, {10.9, 12.0, 14.6}, {12.6, 13.1, 15.8}, {11.1, 10.8, 12.2},
                                  {10.2, 12.9, 13.5}, {12.9, 13.7, 16.1}};
const model::Condition* kConditions = model::kConditions;

class StudyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = std::make_unique<store::Database>(":memory:");
    models_ = LoadStudyModels(params_);
  }
  // Tilt for which the human-only CoM-SUP distance equals `distance_m`.
  static double TiltFor(double distance_m) {
    return std::asin(distance_m / slb::testing::ClosedFormComSup(1.74, 70.0, M_PI / 2));
  }
  MetricsParams params_;
  StudyModels models_;
  std::unique_ptr<store::Database> db_;
};

TEST_F(StudyTest, ParticipantMeansAreTheMeansOfTheirTrials) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P07", 1.74, 70.0);
  SyntheticTrial a, b, c;
  a.tilt_rad = 0.1;
  b.tilt_rad = 0.3;
  b.repetition = 2;
  c.tilt_rad = 0.2;
  c.task = model::Task::kLateralBow;
  c.frames = 80;
  slb::testing::WriteTrial(db_.get(), session, 0, a, models_.marker_set, models_.backpack);
  slb::testing::WriteTrial(db_.get(), session, 1, b, models_.marker_set, models_.backpack);
  slb::testing::WriteTrial(db_.get(), session, 2, c, models_.marker_set, models_.backpack);
  // A trial that did not complete is not used.
  store::TrialSpec spec{session, 3, model::Task::kFrontalBow, model::Condition::kHOnly, 3, 1, std::nullopt};
  const std::int64_t aborted = db_->StartTrial(spec);
  db_->FinishTrial(aborted, model::TrialStatus::kAborted, model::StopReason::kOperatorAbort, std::nullopt);

  const StudyMetrics study = ComputeStudy(db_.get(), params_);
  ASSERT_EQ(study.trials.size(), 3u);
  EXPECT_EQ(study.tasks, (std::vector<model::Task>{model::Task::kFrontalBow, model::Task::kLateralBow}));
  const double expected = 0.5 * (slb::testing::ClosedFormComSup(1.74, 70.0, 0.1) +
                                 slb::testing::ClosedFormComSup(1.74, 70.0, 0.3));
  EXPECT_NEAR(study.means.at(model::Task::kFrontalBow).at(kComSup).at("P07").at(model::Condition::kHOnly), expected, 1e-9);
  EXPECT_EQ(study.counts.at(model::Task::kFrontalBow).at(kComSup).at("P07").at(model::Condition::kHOnly), 2);
  EXPECT_NEAR(study.means.at(model::Task::kLateralBow).at(kComSup).at("P07").at(model::Condition::kHOnly),
              slb::testing::ClosedFormComSup(1.74, 70.0, 0.2), 1e-9);
  // Time courses: the participant's curve is the mean of its two trials at each frame index.
  const Curve& curve = study.curves.at(model::Task::kFrontalBow).at(kComSup).at(model::Condition::kHOnly).at("P07");
  ASSERT_EQ(curve.value.size(), 200u);
  EXPECT_NEAR(curve.value[17], expected, 1e-9);
  const Curve& population = study.curves.at(model::Task::kFrontalBow).at(kComSup).at(model::Condition::kHOnly).at("");
  EXPECT_NEAR(population.value[17], expected, 1e-9);
  // Rows for analysis_results.
  const auto rows = ResultRows(study, 5);
  int participant_rows = 0;
  for (const auto& r : rows) {
    EXPECT_EQ(r.analysis_id, 5);
    if (r.participant_id) {
      ++participant_rows;
      if (r.metric == "com_sup_mean_m" && *r.task == model::Task::kFrontalBow) {
        EXPECT_NEAR(*r.value, expected, 1e-9);
      }
    }
  }
  EXPECT_EQ(participant_rows, 2 * 2 * 2);  // 2 task cells x 2 metrics x (mean, trials)
}

TEST_F(StudyTest, StatisticsOfAStudyWhoseMeansAreTheReferenceData) {
  // Each mean is set by the trunk tilt: HOnly through the closed form, NoComp and Comp (backpack
  // and arms worn, model::WearsBackpack) through the model evaluated at the true pose.
  for (int i = 0; i < 10; ++i) {
    const std::string id = "P" + std::to_string(10 + i);
    const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), id, 1.74, 70.0);
    for (int c = 0; c < 3; ++c) {
      SyntheticTrial t;
      t.condition = kConditions[c];
      t.frames = 40;
      t.with_backpack = c > 0;
      const double distance_m = kReference[i][c] / 200.0;  // 0.0485 .. 0.0805 m
      t.tilt_rad = c == 0 ? TiltFor(distance_m)
                          : slb::testing::TiltForModelComSup(models_.anthropometrics, models_.backpack, 1.74, 70.0,
                                                             t, distance_m);
      slb::testing::WriteTrial(db_.get(), session, c, t, models_.marker_set, models_.backpack);
    }
  }
  const StudyMetrics study = ComputeStudy(db_.get(), params_);
  EXPECT_EQ(study.conditions, (std::vector<model::Condition>{model::Condition::kHOnly, model::Condition::kNoComp, model::Condition::kComp}));
  const nlohmann::json j = StatsJson(study, 3);
  ASSERT_TRUE(j.contains("tasks"));
  ASSERT_TRUE(j.contains("conventions"));
  EXPECT_EQ(j["analysis_id"], 3);
  const nlohmann::json& m = j["tasks"]["frontal_bow"]["com_sup"];
  for (const char* key : {"means", "friedman", "posthoc", "shapiro"}) EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_TRUE(j["tasks"]["frontal_bow"].contains("cop_sup"));
  EXPECT_NEAR(m["means"]["P10"]["HOnly"].get<double>(), 12.1 / 200.0, 1e-9);
  EXPECT_NEAR(m["friedman"]["chi2"].get<double>(), 14.6, 1e-9);
  EXPECT_EQ(m["friedman"]["df"], 2);
  EXPECT_NEAR(m["friedman"]["p"].get<double>(), 6.75538775193844e-4, 1e-12);
  EXPECT_NEAR(m["friedman"]["kendall_w"].get<double>(), 0.73, 1e-9);
  ASSERT_EQ(m["posthoc"].size(), 3u);
  const nlohmann::json& p01 = m["posthoc"][0];
  EXPECT_EQ(p01["a"], "HOnly");
  EXPECT_EQ(p01["b"], "NoComp");
  EXPECT_EQ(p01["v"].get<double>(), 4.0);
  EXPECT_NEAR(p01["p"].get<double>(), 0.013671875, 1e-12);
  EXPECT_NEAR(p01["d_z"].get<double>(), -1.056400633, 1e-8);
  EXPECT_NEAR(p01["d_av"].get<double>(), -0.979828280, 1e-8);
  EXPECT_NEAR(m["posthoc"][1]["d_av"].get<double>(), -2.223424989, 1e-8);
  EXPECT_NEAR(m["posthoc"][2]["d_z"].get<double>(), -1.206390950, 1e-8);
  const std::vector<double> holm = HolmAdjust({m["posthoc"][0]["p"].get<double>(), m["posthoc"][1]["p"].get<double>(),
                                               m["posthoc"][2]["p"].get<double>()});
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m["posthoc"][k]["p_holm"].get<double>(), holm[k]);
  EXPECT_NEAR(m["shapiro"]["HOnly"]["w"].get<double>(), 0.9533192484, 1e-9);
  EXPECT_NEAR(m["shapiro"]["HOnly"]["p"].get<double>(), 0.7078313155, 1e-9);
  EXPECT_EQ(m["n"], 10);
}

TEST_F(StudyTest, TooFewParticipantsRecordWhyATestIsMissing) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P01", 1.74, 70.0);
  SyntheticTrial t;
  t.frames = 30;
  slb::testing::WriteTrial(db_.get(), session, 0, t, models_.marker_set, models_.backpack);
  const nlohmann::json j = StatsJson(ComputeStudy(db_.get(), params_), std::nullopt);
  const nlohmann::json& m = j["tasks"]["frontal_bow"]["com_sup"];
  EXPECT_TRUE(m["friedman"].contains("error"));
  EXPECT_TRUE(m["shapiro"]["HOnly"].contains("error"));
  EXPECT_TRUE(j["analysis_id"].is_null());
}

TEST_F(StudyTest, EveryStoredAnalysisGetsANewIdAndKeepsItsParameters) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P02", 1.80, 80.0);
  SyntheticTrial t;
  t.tilt_rad = 0.2;
  slb::testing::WriteTrial(db_.get(), session, 0, t, models_.marker_set, models_.backpack);
  const std::int64_t first = StoreAnalysis(db_.get(), ComputeStudy(db_.get(), params_));
  MetricsParams other = params_;
  other.cutoff_hz = 4.0;
  other.order = 2;
  other.pad = PadConvention::kScipy;
  const std::int64_t second = StoreAnalysis(db_.get(), ComputeStudy(db_.get(), other));
  EXPECT_EQ(second, first + 1);
  EXPECT_EQ(ListAnalyses(db_.get()).size(), 2u);
  const MetricsParams back = AnalysisParams(db_.get(), second);
  EXPECT_EQ(back.cutoff_hz, 4.0);
  EXPECT_EQ(back.order, 2);
  EXPECT_EQ(back.pad, PadConvention::kScipy);
  EXPECT_EQ(AnalysisParams(db_.get(), first).cutoff_hz, 2.0);
  bool found = false;
  for (const auto& r : db_->ReadAnalysisResults(first)) {
    if (r.participant_id && r.metric == "com_sup_mean_m") {
      found = true;
      EXPECT_NEAR(*r.value, slb::testing::ClosedFormComSup(1.80, 80.0, 0.2), 1e-9);
    }
  }
  EXPECT_TRUE(found);
  EXPECT_THROW(AnalysisParams(db_.get(), 99), Error);
}

TEST_F(StudyTest, SupersededAttemptsAreNotUsedLikeAbortedOnes) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P03", 1.74, 70.0);
  SyntheticTrial first, redo;
  first.tilt_rad = 0.1;
  redo.tilt_rad = 0.3;
  redo.attempt = 2;
  const std::int64_t superseded = slb::testing::WriteTrial(db_.get(), session, 0, first, models_.marker_set,
                                                           models_.backpack);
  db_->SupersedeTrial(superseded, 2, 0);
  const std::int64_t used = slb::testing::WriteTrial(db_.get(), session, 0, redo, models_.marker_set, models_.backpack);
  const StudyMetrics study = ComputeStudy(db_.get(), params_);
  ASSERT_EQ(study.trials.size(), 1u);
  EXPECT_EQ(study.trials[0].trial_id, used);
  EXPECT_NEAR(study.means.at(model::Task::kFrontalBow).at(kComSup).at("P03").at(model::Condition::kHOnly),
              slb::testing::ClosedFormComSup(1.74, 70.0, 0.3), 1e-9);
}

// The real v1 study (its two redone attempts stored as 'aborted'): the analysis of the file and of
// its v2 migration (those two attempts 'superseded') uses the same five completed trials.
TEST(StudyOfARealFileTest, MigrationChangesNothingTheAnalysisUses) {
  const std::string v1 = std::string(SLB_STORE_DATA_DIR) + "/study_v1.db";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "slb_study_v1_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string copy = (dir / "study.db").string();
  std::filesystem::copy_file(v1, copy);
  store::OpenOptions ro;
  ro.read_only = true;
  const MetricsParams params;
  std::vector<std::int64_t> before_ids, after_ids;
  StudyMetrics before, after;
  {
    store::Database db(copy, ro);
    before = ComputeStudy(&db, params);
  }
  ::testing::internal::CaptureStderr();
  { store::Database migrate(copy); }
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("schema version 1 -> 4"), std::string::npos);
  {
    store::Database db(copy, ro);
    EXPECT_EQ(db.GetTrial(1).status, model::TrialStatus::kSuperseded);
    after = ComputeStudy(&db, params);
  }
  for (const auto& t : before.trials) before_ids.push_back(t.trial_id);
  for (const auto& t : after.trials) after_ids.push_back(t.trial_id);
  std::sort(before_ids.begin(), before_ids.end());
  std::sort(after_ids.begin(), after_ids.end());
  EXPECT_EQ(before_ids, (std::vector<std::int64_t>{2, 3, 6, 7, 9}));
  EXPECT_EQ(after_ids, before_ids);
  EXPECT_EQ(after.means, before.means);
  std::filesystem::remove_all(dir);
}

TEST_F(StudyTest, AConditionOutsideTheStudyVocabularyIsAnError) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P04", 1.74, 70.0);
  SyntheticTrial t;
  const std::int64_t id = slb::testing::WriteTrial(db_.get(), session, 0, t, models_.marker_set, models_.backpack);
  // No API writes a word outside the vocabulary: a database written by other means.
  store::DatabaseAccess::ConnectionOf(db_.get())
      ->Exec("UPDATE trials SET condition = 'Sham' WHERE id = " + std::to_string(id), "test: a foreign condition");
  try {
    ComputeStudy(db_.get(), params_);
    FAIL() << "a trial of condition 'Sham' was analysed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("condition 'Sham'"), std::string::npos) << e.what();
  }
}

TEST_F(StudyTest, ATrialWhoseSamplesWereDroppedIsFlagged) {
  const std::int64_t session = slb::testing::AddParticipantSession(db_.get(), "P05", 1.74, 70.0);
  SyntheticTrial t;
  const std::int64_t id = slb::testing::WriteTrial(db_.get(), session, 0, t, models_.marker_set, models_.backpack);
  db_->AddEvent(session, id, 0, model::EventKind::kSamplesDropped, "recorder queue full: 12 arm_status_samples");
  const StudyMetrics study = ComputeStudy(db_.get(), params_);
  bool flagged = false;
  for (const std::string& note : study.notes) {
    flagged = flagged || (note.find("trial " + std::to_string(id)) != std::string::npos &&
                          note.find("flagged") != std::string::npos &&
                          note.find("12 arm_status_samples") != std::string::npos);
  }
  EXPECT_TRUE(flagged);
}

TEST(MetricsParamsTest, BackpackConditionsAreTheVocabularyNotAParameter) {
  // What analyses stored before the vocabulary wrote: accepted, and the same as the defaults.
  const nlohmann::json old = {{"cutoff_hz", 2.0}, {"conditions_without_backpack", {"HOnly"}}};
  EXPECT_EQ(MetricsParams::FromJson(old, "analysis 1").ToJson(), MetricsParams{}.ToJson());
  EXPECT_FALSE(MetricsParams{}.ToJson().contains("conditions_without_backpack"));
  try {
    MetricsParams::FromJson(nlohmann::json{{"conditions_without_backpack", {"HOnly", "NoComp"}}}, "analysis 2");
    FAIL() << "another set of conditions without backpack was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("analysis 2: conditions_without_backpack"), std::string::npos) << e.what();
  }
}

TEST(MetricsParamsTest, JsonRoundTripAndErrorsNameTheField) {
  MetricsParams p;
  p.cutoff_hz = 3.5;
  p.min_valid_fraction = 0.7;
  const MetricsParams q = MetricsParams::FromJson(p.ToJson(), "test");
  EXPECT_EQ(q.ToJson(), p.ToJson());
  try {
    MetricsParams::FromJson(nlohmann::json{{"order", 0}}, "analysis 2 params_json");
    FAIL() << "order 0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("analysis 2 params_json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("order"), std::string::npos);
  }
  EXPECT_THROW(MetricsParams::FromJson(nlohmann::json{{"pad", "matlabish"}}, "x"), Error);
  EXPECT_THROW(MetricsParams::FromJson(nlohmann::json{{"cutoff_hz", "2"}}, "x"), Error);
}

}  // namespace
}  // namespace slb::analysis
