// The LCM executor (lib/lab/lcm_trial.h) on a fake bus: one memq:// LCM instance shared with a
// scripted lab (scripted_lab.h) that answers inside the executor's own Handle calls, so each test
// is a fixed exchange of messages, not a race between processes. What the executor must do is
// the header's protocol: announce, wait for lab_ready (and in Comp an active controller), belt on,
// record, stop rules, belt off until the stop is confirmed, and each way a trial can fail said in
// its outcome.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>

#include "comm/bus.h"
#include "lab/lcm_trial.h"
#include "store/database.h"
#include "store/recorder.h"
#include "tests/lab/scripted_lab.h"
#include "tests/support/participant.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

using testing::ScriptedLab;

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
    executor_ = std::make_unique<LcmTrialExecutor>(o, &bus_);
  }

  TrialPlan Plan(int index, model::Condition condition = model::Condition::kHOnly, double max_s = 0.1) const {
    TrialPlan p;
    p.index = index;
    p.condition = condition;
    p.max_duration_s = max_s;
    return p;
  }

  TrialOutcome Run(const TrialPlan& plan, const std::atomic<bool>* abort = nullptr) {
    const std::int64_t id = db_.StartTrial(store::TrialSpec{session_, plan.index, plan.task, plan.condition, 1,
                                                             ++attempt_, 0});
    last_trial_id_ = id;
    const TrialOutcome out = executor_->Run(plan, participant_, id, &db_, recorder_.get(), {}, abort);
    while (bus_.HandleReady() > 0) {  // the lab hears what the executor said last
    }
    recorder_->Flush();
    db_.FinishTrial(id, model::StatusFor(out.reason), out.reason, out.duration_s);
    return out;
  }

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

}  // namespace
}  // namespace slb::lab
