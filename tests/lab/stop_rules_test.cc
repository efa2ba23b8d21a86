// The stop rules (lib/lab/stop_rules.h) against the protocol as the paper states it (section III:
// the belt runs for 7.5 s, or until a foot lifts or the button is released) and the header's
// order of precedence: foot lift, button release, time limit, operator abort.
#include <gtest/gtest.h>

#include "lab/stop_rules.h"

namespace slb::lab {
namespace {

using model::StopReason;

TrialPlan Paper() {
  TrialPlan p;
  p.max_duration_s = 7.5;
  p.stop_on_button_release = true;
  p.stop_on_foot_lift = true;
  return p;
}

TEST(StopRulesTest, NothingStopsAQuietTrialBeforeItsTimeLimit) {
  EXPECT_FALSE(StopNow(Paper(), StopSignals{0, false, false, false}));
  EXPECT_FALSE(StopNow(Paper(), StopSignals{7'499'999, false, false, false}));
}

TEST(StopRulesTest, TheTimeLimitStopsAtItsMicrosecond) {
  EXPECT_EQ(StopNow(Paper(), StopSignals{7'500'000, false, false, false}), StopReason::kTimeout);
  EXPECT_EQ(StopNow(Paper(), StopSignals{9'000'000, false, false, false}), StopReason::kTimeout);
  // 0.3 s is 299999.99999999994 us in binary: the limit is the nearest microsecond, 300000, not
  // one microsecond early.
  TrialPlan p = Paper();
  p.max_duration_s = 0.3;
  EXPECT_FALSE(StopNow(p, StopSignals{299'999, false, false, false}));
  EXPECT_EQ(StopNow(p, StopSignals{300'000, false, false, false}), StopReason::kTimeout);
}

TEST(StopRulesTest, AFootLiftAndAReleaseStopTheTrialWhenTheProtocolSaysSo) {
  EXPECT_EQ(StopNow(Paper(), StopSignals{1'000, true, false, false}), StopReason::kFootLift);
  EXPECT_EQ(StopNow(Paper(), StopSignals{1'000, false, true, false}), StopReason::kButtonRelease);
  TrialPlan no_lift = Paper();
  no_lift.stop_on_foot_lift = false;
  EXPECT_FALSE(StopNow(no_lift, StopSignals{1'000, true, false, false}));
  TrialPlan no_release = Paper();
  no_release.stop_on_button_release = false;
  EXPECT_FALSE(StopNow(no_release, StopSignals{1'000, false, true, false}));
}

TEST(StopRulesTest, TheOperatorAbortsATrialAtAnyTime) {
  EXPECT_EQ(StopNow(Paper(), StopSignals{0, false, false, true}), StopReason::kOperatorAbort);
  TrialPlan none = Paper();
  none.stop_on_button_release = none.stop_on_foot_lift = false;
  EXPECT_EQ(StopNow(none, StopSignals{1'000, true, true, true}), StopReason::kOperatorAbort);
}

TEST(StopRulesTest, SignalsOfOneTickAreReportedInTheHeadersOrder) {
  EXPECT_EQ(StopNow(Paper(), StopSignals{7'500'000, true, true, true}), StopReason::kFootLift);
  EXPECT_EQ(StopNow(Paper(), StopSignals{7'500'000, false, true, true}), StopReason::kButtonRelease);
  EXPECT_EQ(StopNow(Paper(), StopSignals{7'500'000, false, false, true}), StopReason::kTimeout);
  TrialPlan no_lift = Paper();
  no_lift.stop_on_foot_lift = false;
  EXPECT_EQ(StopNow(no_lift, StopSignals{1'000, true, true, false}), StopReason::kButtonRelease);
}

}  // namespace
}  // namespace slb::lab
