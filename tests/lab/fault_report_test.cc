// DescribeFault: what the operator reads after a fault over LCM (issue 25 item 2): what happened
// and when, the belt's state, the arms' state from their own status, the next step; durations as
// people write them.
#include "lab/fault_report.h"

#include <gtest/gtest.h>

namespace slb::lab {
namespace {

TEST(FaultReport, DurationsAsPeopleWriteThem) {
  EXPECT_EQ(FormatDuration(0.5), "0.5 s");  // was "0.500000 s"
  EXPECT_EQ(FormatDuration(3.0), "3.0 s");
  EXPECT_EQ(FormatDuration(3.24), "3.2 s");
  EXPECT_EQ(FormatDuration(0.12), "120 ms");
  EXPECT_EQ(FormatDuration(0.0404), "40 ms");
  EXPECT_EQ(FormatDuration(7.5), "7.5 s");
  EXPECT_EQ(FormatDuration(30.0), "30 s");
}

// The example: slb-controller killed in a Comp trial.
TEST(FaultReport, AControllerKilledMidTrialSaysTheBeltTheArmsAndWhatToDo) {
  FaultState s;
  s.what = "slb-controller stopped publishing its status";
  s.where = " (nothing for 0.5 s on udpm://239.255.76.67:7667?ttl=0)";
  s.source = FaultSource::kController;
  s.at_s = 3.2;
  s.belt_started = true;
  s.belt_stop_confirmed = true;
  s.condition = model::Condition::kComp;
  s.controller_heard = true;
  s.controller_silent = true;
  s.num_arms = 2;
  s.arm_state = {2, 2, -1, -1};
  s.arm_status_age_s = 0.004;
  EXPECT_EQ(
      DescribeFault(s),
      "slb-controller stopped publishing its status (nothing for 0.5 s on udpm://239.255.76.67:7667?ttl=0), "
      "3.2 s into the trial. Belt: stopped, confirmed by its status. Arms: no commands from slb-controller, "
      "so "
      "their drivers brake and hold; last arm status: active, active (4 ms before the end). Next: start or "
      "restart `slb-controller --session`, then Enter to retry (n = leave it for later, q = quit).");
}

TEST(FaultReport, NoLabBeforeTheBeltInHOnlyNamesNoArmsAndNoTreadmillStop) {
  FaultState s;
  s.what = "no lab answered the trial start";
  s.where = " within 3.0 s on memq://";
  s.source = FaultSource::kLab;
  s.condition = model::Condition::kHOnly;
  const std::string text = DescribeFault(s);
  EXPECT_EQ(
      text,
      "no lab answered the trial start within 3.0 s on memq://, before the belt started. Belt: never "
      "started. "
      "Next: start or restart `slb-lab --session`, then Enter to retry (n = leave it for later, q = quit).");
  EXPECT_EQ(text.find("treadmill"), std::string::npos);  // the treadmill sentence only when the belt ran
}

TEST(FaultReport, AnUnconfirmedStopTellsTheOperatorToStopTheTreadmill) {
  FaultState s;
  s.what = "slb-lab stopped publishing";
  s.source = FaultSource::kLab;
  s.at_s = 1.0;
  s.belt_started = true;
  s.condition = model::Condition::kNoComp;
  s.num_arms = 2;
  s.arm_state = {2, 3, -1, -1};
  s.arm_status_age_s = 0.6;
  const std::string text = DescribeFault(s);
  EXPECT_NE(text.find("Belt: its stop was NOT confirmed within 2 s: stop the treadmill at its own controls."),
            std::string::npos)
      << text;
  EXPECT_NE(
      text.find("Arms: held still (no controller in NoComp); last arm status: active, fault (0.6 s before "
                "the end)."),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("restart `slb-lab --session`"), std::string::npos) << text;
}

}  // namespace
}  // namespace slb::lab
