// The one median-step rule (common/sample_step.h) on series made by hand, each with its step
// worked out in the comment: what a real recording has (repeated stamps, a late one, a gap, a rate
// whose period is not a whole number of microseconds).
#include "common/sample_step.h"

#include <gtest/gtest.h>

#include <vector>

namespace slb {
namespace {

std::int64_t Step(const std::vector<std::int64_t>& t) { return MedianStepUs(t); }

TEST(MedianStepTest, ARegularSeriesHasItsPeriod) {
  EXPECT_EQ(Step({0, 10'000, 20'000, 30'000}), 10'000);  // 100 Hz
  EXPECT_EQ(Step({5, 6}), 1);
}

TEST(MedianStepTest, FewerThanTwoDistinctStampsHaveNoStep) {
  EXPECT_EQ(Step({}), 0);
  EXPECT_EQ(Step({42}), 0);
  EXPECT_EQ(Step({42, 42, 42}), 0);  // one instant, recorded three times
}

TEST(MedianStepTest, RepeatedStampsAreOneInstant) {
  // Two force plates per instant: every stamp twice. Steps between distinct stamps: 10, 10, 10.
  // (The median of the raw differences 0, 10, 0, 10, 0, 10, 0 would be 0.)
  EXPECT_EQ(Step({0, 0, 10, 10, 20, 20, 30, 30}), 10);
  // A packet repeated once in a regular stream.
  EXPECT_EQ(Step({0, 10, 20, 20, 30, 40}), 10);
}

TEST(MedianStepTest, ALateStampIsPutInItsPlace) {
  // 30 delivered before 20: in time order 0, 10, 20, 30, 40, steps 10, 10, 10, 10. Skipping the
  // non-increasing raw difference instead would leave 10, 20, 20 and a median of 20.
  EXPECT_EQ(Step({0, 10, 30, 20, 40}), 10);
  // Wholly reversed.
  EXPECT_EQ(Step({40, 30, 20, 10, 0}), 10);
  // Late and repeated: 0, 10, 10, 30, 20, 40 -> 0, 10, 20, 30, 40.
  EXPECT_EQ(Step({0, 10, 10, 30, 20, 40}), 10);
}

TEST(MedianStepTest, AGapDoesNotMoveTheMedian) {
  // Steps 10, 10, 70, 10, 10: the median is 10 (a mean would say 22).
  EXPECT_EQ(Step({0, 10, 20, 90, 100, 110}), 10);
}

TEST(MedianStepTest, AnEvenCountTakesTheUpperMiddleStep) {
  // Steps 10, 20 (sorted: 10, 20): element floor(2/2) = 1 is 20.
  EXPECT_EQ(Step({0, 10, 30}), 20);
  // Steps 3, 1, 4, 2 -> sorted 1, 2, 3, 4: element 2 is 3.
  EXPECT_EQ(Step({0, 3, 4, 8, 10}), 3);
}

TEST(MedianStepTest, APeriodBetweenTwoWholeMicrosecondsGivesTheMoreCommonOne) {
  // 600 Hz stamped in whole microseconds: round(k * 1e6 / 600) = 0, 1667, 3333, 5000, 6667, 8333,
  // 10000: steps 1667, 1666, 1667, 1667, 1666, 1667 -> sorted 1666, 1666, 1667 x 4: 1667.
  EXPECT_EQ(Step({0, 1667, 3333, 5000, 6667, 8333, 10000}), 1667);
}

}  // namespace
}  // namespace slb
