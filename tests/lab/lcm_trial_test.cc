// The LCM executor (lib/lab/lcm_trial.h) on a fake bus: one memq:// LCM instance shared with a
// scripted lab (scripted_lab.h) that answers inside the executor's own Handle calls, so each test
// is a fixed exchange of messages, not a race between processes. What the executor must do is
// the header's protocol: announce, wait for lab_ready (and in Comp an active controller), belt on,
// record, stop rules, belt off until the stop is confirmed, and each way a trial can fail said in
// its outcome.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "comm/bus.h"
#include "lab/lcm_trial.h"
#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/marker_set.h"
#include "model/system_model.h"
#include "store/database.h"
#include "store/recorder.h"
#include "store/sample_io.h"
#include "tests/lab/scripted_lab.h"
#include "tests/lab/standing_frame.h"
#include "tests/support/participant.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

using testing::ClosedFormComSup;
using testing::ScriptedLab;
using testing::StandingFrame;

constexpr const char* kNoConfirmation = "the treadmill did not confirm the belt's stop within 2 s";

class LcmTrialTest : public ::testing::Test {
 protected:
  LcmTrialTest() : db_(dir_.File("study.db")) {
    db_.AddParticipant(participant_);
    store::SessionInfo info;
    info.participant_id = participant_.id;
    info.protocol_name = "lcm_trial_test";
    info.lab_backend = "lcm";
    session_ = db_.CreateSession(info);
    recorder_ = std::make_unique<store::Recorder>(&db_);
    LcmTrialOptions o;
    o.data_dir = SLB_TEST_DATA_DIR;
    o.lab_timeout_s = 0.3;
    o.controller_timeout_s = 0.3;
    o.preflight_s = 0.2;
    executor_ = std::make_unique<LcmTrialExecutor>(o, &bus_);
  }

  TrialPlan Plan(int index, model::Condition condition = model::Condition::kHOnly, double max_s = 0.1) const {
    TrialPlan p;
    p.index = index;
    p.condition = condition;
    p.max_duration_s = max_s;
    return p;
  }

  TrialOutcome Run(const TrialPlan& plan, const std::atomic<bool>* abort = nullptr,
                   const std::function<void(const LiveStatus&)>& live = {}) {
    const std::int64_t id = db_.StartTrial(store::TrialSpec{session_, plan.index, plan.task, plan.condition, 1,
                                                             ++attempt_, 0});
    last_trial_id_ = id;
    const TrialOutcome out = executor_->Run(plan, participant_, id, &db_, recorder_.get(), live, abort);
    while (bus_.HandleReady() > 0) {  // the lab hears what the executor said last
    }
    recorder_->Flush();
    db_.FinishTrial(id, model::StatusFor(out.reason, out.not_whole.empty()), out.reason, out.duration_s,
                    &out.completeness);
    return out;
  }

  std::int64_t MocapRows() { return store::CountSamples(&db_, store::Stream::kMocap, last_trial_id_); }
  std::vector<store::TreadmillSample> TreadmillRows() { return store::ReadTreadmill(&db_, last_trial_id_); }

  const model::MarkerSet markers_ = model::LoadMarkerSet(std::string(SLB_TEST_DATA_DIR) + "/markersets/muve.toml");
  const model::BackpackModel backpack_ = model::LoadBackpack(std::string(SLB_TEST_DATA_DIR) + "/backpack.toml");
  testutil::TempDir dir_;
  store::Participant participant_ = testutil::TestParticipant();
  store::Database db_;
  std::int64_t session_{0};
  std::unique_ptr<store::Recorder> recorder_;
  comm::Bus bus_{"memq://"};
  ScriptedLab lab_{&bus_};  // subscribed before the executor: it hears the runner first
  std::unique_ptr<LcmTrialExecutor> executor_;
  int attempt_{0};
  std::int64_t last_trial_id_{0};
};

TEST_F(LcmTrialTest, ATrialRunsToItsTimeLimitAndItsStopIsConfirmed) {
  const TrialOutcome out = Run(Plan(0));
  EXPECT_EQ(out.reason, model::StopReason::kTimeout) << out.detail;
  EXPECT_GE(out.duration_s, 0.1);
  EXPECT_EQ(out.detail, "");
  EXPECT_EQ(lab_.trial_starts, 1);
  EXPECT_EQ(lab_.trial_ends, 1);  // the first status after trial_end confirmed the stop
  EXPECT_EQ(lab_.belt_commands, 2);      // on, off
  EXPECT_DOUBLE_EQ(lab_.belt_mps, 0.0);
}

// The review's finding by reading (structure.md §2.3), reproduced: the trial state carried over
// from a trial whose belt ran made the next trial, which faulted before its belt started, wait
// 2 s for a belt-stop confirmation (trial_end said again every 20 ms meanwhile) and report that
// the treadmill did not confirm the stop of a belt that never ran.
TEST_F(LcmTrialTest, ATrialThatFaultsBeforeItsBeltStartsAfterOneThatRanWaitsForNoBeltStop) {
  ASSERT_EQ(Run(Plan(0)).reason, model::StopReason::kTimeout);
  lab_.script.answers = false;  // the lab died between the trials
  const int ends_before = lab_.trial_ends;
  const TrialOutcome out = Run(Plan(1));
  EXPECT_EQ(out.reason, model::StopReason::kFault);
  EXPECT_NE(out.detail.find("no lab answered the trial start"), std::string::npos) << out.detail;
  EXPECT_EQ(out.detail.find(kNoConfirmation), std::string::npos) << out.detail;
  EXPECT_EQ(lab_.trial_ends - ends_before, 1) << "trial_end is said once when no belt ran";
  EXPECT_EQ(lab_.belt_commands, 1) << "only the belt-off command";
}

TEST_F(LcmTrialTest, ABeltThatIsNeverConfirmedAtRestIsSaid) {
  lab_.script.confirms_stop = false;
  const TrialOutcome out = Run(Plan(0));
  EXPECT_EQ(out.reason, model::StopReason::kTimeout);
  EXPECT_EQ(out.detail, kNoConfirmation);
  EXPECT_GT(lab_.trial_ends, 50) << "trial_end said every 20 ms for 2 s";
}

TEST_F(LcmTrialTest, AReleasedButtonStopsTheTrial) {
  lab_.script.release_at_beat = 3;  // about 60 ms after the belt started
  const TrialOutcome out = Run(Plan(0, model::Condition::kHOnly, 5.0));
  EXPECT_EQ(out.reason, model::StopReason::kButtonRelease) << out.detail;
  EXPECT_LT(out.duration_s, 1.0);
  EXPECT_EQ(lab_.trial_ends, 1);
}

TEST_F(LcmTrialTest, ALabProcesssFaultEndsTheTrialWithItsDetail) {
  lab_.script.fault = "slb-controller: Kortex arm 192.168.1.10: no feedback for 3 cycles; the arms hold";
  const TrialOutcome out = Run(Plan(0, model::Condition::kHOnly, 5.0));
  EXPECT_EQ(out.reason, model::StopReason::kFault);
  EXPECT_EQ(out.detail.rfind(lab_.script.fault + ", ", 0), 0u) << out.detail;
  EXPECT_NE(out.detail.find("Next: start or restart `slb-controller --session`"), std::string::npos)
      << out.detail;
  EXPECT_LT(out.duration_s, 1.0);
}

TEST_F(LcmTrialTest, ALabThatFallsSilentFaultsTheTrialAndNamesTheUrl) {
  lab_.script.silent_from_beat = 2;
  const TrialOutcome out = Run(Plan(0, model::Condition::kHOnly, 5.0));
  EXPECT_EQ(out.reason, model::StopReason::kFault);
  EXPECT_EQ(out.detail.rfind("slb-lab stopped publishing (nothing for 0.5 s on memq://", 0), 0u)
      << out.detail;
  EXPECT_NE(out.detail.find("Belt: its stop was NOT confirmed within 2 s"), std::string::npos)
      << "its belt ran: its stop is unconfirmed: " << out.detail;
}

TEST_F(LcmTrialTest, CompWaitsForAnActiveController) {
  const TrialOutcome without = Run(Plan(0, model::Condition::kComp));
  EXPECT_EQ(without.reason, model::StopReason::kFault);
  EXPECT_NE(without.detail.find("the controller did not become active on memq:// (no controller status"),
            std::string::npos)
      << without.detail;
  EXPECT_EQ(lab_.belt_commands, 1) << "the belt never started: only its off command";
  lab_.script.controller = true;
  const TrialOutcome with = Run(Plan(1, model::Condition::kComp));
  EXPECT_EQ(with.reason, model::StopReason::kTimeout) << with.detail;
}

// Issue 22: a Comp trial in which the controller is active but sends no arm command runs to its
// time limit, and its outcome says it is not whole (the runner then stores it incomplete); what it
// counted as stored is what the database holds, counted apart.
TEST_F(LcmTrialTest, ACompTrialWithoutArmCommandsIsNotWholeAndItsCountsAreTheDatabases) {
  lab_.script.controller = true;  // controller status, active, and never an arm command
  lab_.Mocap(&markers_, StandingFrame(markers_, backpack_, model::Vec3(0.0, 0.0, 0.9), 0.0));
  const TrialOutcome out = Run(Plan(0, model::Condition::kComp, 0.3));
  EXPECT_EQ(out.reason, model::StopReason::kTimeout) << out.detail;
  EXPECT_EQ(model::StatusFor(out.reason, out.not_whole.empty()), model::TrialStatus::kIncomplete);
  EXPECT_NE(out.not_whole.find("arm_command_samples: 0 of "), std::string::npos) << out.not_whole;
  ASSERT_EQ(out.completeness.size(), store::kNumStreams);
  for (const store::StreamCompleteness& c : out.completeness) {
    SCOPED_TRACE(store::StreamTable(c.stream));
    const std::int64_t rows = store::CountSamples(&db_, c.stream, last_trial_id_);
    if (c.stream == store::Stream::kMocap) {
      EXPECT_EQ(c.stored, static_cast<std::int64_t>(store::ReadMocapFrames(&db_, last_trial_id_).size()));
    } else {
      EXPECT_EQ(c.stored, rows);
    }
    EXPECT_EQ(c.stored, c.arrived);  // nothing lost between the receiver and the file
  }
  const auto& commands = out.completeness[static_cast<std::size_t>(store::Stream::kArmCommand)];
  EXPECT_EQ(commands.arrived, 0);
  EXPECT_GT(commands.expected, 0);
  // The scripted lab sends its frames with each runner_alive (50 Hz), half of the nominal 100 Hz.
  EXPECT_NE(out.not_whole.find("mocap_samples: "), std::string::npos) << out.not_whole;
}

TEST_F(LcmTrialTest, AnAbortWhileWaitingForTheLabStartsNoBelt) {
  lab_.script.answers = false;
  std::atomic<bool> abort{true};
  const TrialOutcome out = Run(Plan(0), &abort);
  EXPECT_EQ(out.reason, model::StopReason::kOperatorAbort);
  EXPECT_EQ(out.detail, "");
  EXPECT_EQ(lab_.belt_commands, 1);
}

TEST_F(LcmTrialTest, AnotherSessionsMessagesAreRefusedCountedAndNotRecorded) {
  lab_.script.foreign = true;
  const TrialOutcome out = Run(Plan(0, model::Condition::kHOnly, 0.2));
  EXPECT_EQ(out.reason, model::StopReason::kTimeout);
  EXPECT_NE(out.detail.find("message(s) of another session or trial refused"), std::string::npos) << out.detail;
  // Only this trial's belt status was recorded: every row has the commanded backward speed, and
  // the measured speed of the belt as commanded (the scripted lab's), never another session's.
  const std::vector<store::TreadmillSample> rows = TreadmillRows();
  ASSERT_GT(rows.size(), 5u);
  for (const auto& r : rows) {
    EXPECT_DOUBLE_EQ(r.commanded_mps, -0.04);
    EXPECT_TRUE(r.measured_mps == -0.04 || r.measured_mps == 0.0) << r.measured_mps;
    EXPECT_GE(r.utime, 0);
  }
}

// The lab's frames go on while it winds a trial down; a runner that starts then (a second runner
// after the first was killed) hears them before its first trial. They are no trial's: dropped. A
// trial's own frames are recorded, one row per marker.
TEST_F(LcmTrialTest, FramesHeardBeforeATrialAreDroppedAndATrialsFramesRecorded) {
  lab_.Mocap(&markers_, StandingFrame(markers_, backpack_, model::Vec3(0.0, 0.0, 0.9), 0.2));
  lab_.PublishFrame();
  // The preflight listens for the idle lab (this one says no lab_idle) and hears the frame first.
  EXPECT_NE(executor_->Preflight(nullptr).find("no lab answered within 0.2 s on memq://"), std::string::npos);
  lab_.PublishFrame();
  const TrialOutcome out = Run(Plan(0, model::Condition::kHOnly, 0.2));
  EXPECT_EQ(out.reason, model::StopReason::kTimeout) << out.detail;
  const std::int64_t rows = MocapRows();
  EXPECT_GT(rows, 0);
  EXPECT_EQ(rows % markers_.size(), 0) << "whole frames";
  lab_.PublishFrame();  // between trials
  EXPECT_EQ(Run(Plan(1, model::Condition::kHOnly, 0.2)).reason, model::StopReason::kTimeout);
  EXPECT_GT(MocapRows(), 0);
}

// LiveStatus::com_sup_m is the paper's model on the last frame (lib/lab/live_com_sup.h): HOnly
// against the closed form of a rigidly pitched trunk; with the backpack against the model placed
// by the true hips and trunk (not by the markers' fit); the state by the condition.
TEST_F(LcmTrialTest, TheLiveLineShowsThePaperModelsComSupOnTheLastFrame) {
  const model::Vec3 hips(0.1, 0.05, 0.9);
  const double tilt = 0.3;
  lab_.Mocap(&markers_, StandingFrame(markers_, backpack_, hips, tilt));
  const model::AnthropometricTable table =
      model::LoadAnthropometricTable(std::string(SLB_TEST_DATA_DIR) + "/anthropometrics/winter.toml");
  int index = 0;
  for (const model::Condition c : {model::Condition::kHOnly, model::Condition::kNoComp, model::Condition::kComp}) {
    SCOPED_TRACE(std::string(model::ConditionName(c)));
    lab_.script.controller = model::ControllerOn(c);
    std::vector<LiveStatus> seen;
    const TrialOutcome out = Run(Plan(index++, c, 0.35), nullptr, [&](const LiveStatus& s) {
      if (!s.stopping) seen.push_back(s);  // the 10 Hz updates of the run (not the stop's one)
    });
    ASSERT_EQ(out.reason, model::StopReason::kTimeout) << out.detail;
    ASSERT_GE(seen.size(), 3u);  // t = 0, 0.1, 0.2 (, 0.3) s of the trial clock
    double expected = ClosedFormComSup(participant_.height_m, tilt);
    if (model::WearsBackpack(c)) {
      const model::SystemModel m =
          model::PaperModel(table, participant_.height_m, participant_.mass_kg, std::optional<model::BackpackModel>(backpack_));
      std::array<model::FullJoints, model::kMaxArms> q;
      for (auto& qa : q) qa.setZero();  // no arm status heard: the joints at zero
      model::SystemData d;
      model::ComputeSystem(m, hips + model::Vec3(0, 0.1, 0), hips - model::Vec3(0, 0.1, 0), testing::TrunkPose(hips, tilt),
                           q, &d);
      expected = (model::Horizontal(d.com) - model::Horizontal(hips)).norm();
    }
    EXPECT_TRUE(std::isnan(seen[0].com_sup_m) || std::abs(seen[0].com_sup_m - expected) < 1e-9)
        << "at t = 0 the lab may not have sent a frame yet";
    for (std::size_t k = 0; k < seen.size(); ++k) {
      EXPECT_NEAR(seen[k].t_s, 0.1 * static_cast<double>(k), 0.05);
      if (k > 0) {
        EXPECT_NEAR(seen[k].com_sup_m, expected, 1e-9) << k;
      }
      EXPECT_EQ(seen[k].controller_state, LiveControllerState(c, true));
    }
  }
}

TEST_F(LcmTrialTest, TheLiveLinesComSupIsNotAValueWhileAHipIsNotSeen) {
  model::MarkerFrame frame = StandingFrame(markers_, backpack_, model::Vec3(0.0, 0.0, 0.9), 0.2);
  frame.occluded[static_cast<std::size_t>(markers_.hip_left)] = 1;
  lab_.Mocap(&markers_, frame);
  std::vector<LiveStatus> seen;
  ASSERT_EQ(Run(Plan(0, model::Condition::kHOnly, 0.25), nullptr,
                [&](const LiveStatus& s) {
                  if (!s.stopping) seen.push_back(s);
                })
                .reason,
            model::StopReason::kTimeout);
  ASSERT_GE(seen.size(), 2u);
  for (const LiveStatus& s : seen) EXPECT_TRUE(std::isnan(s.com_sup_m)) << s.com_sup_m;
  EXPECT_EQ(seen.back().occluded_markers, 1);
}

}  // namespace
}  // namespace slb::lab
