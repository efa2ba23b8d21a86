// SUP, trunk frame and missing markers from one motion-capture frame.
#include "model/body_pose.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "test_paths.h"

namespace slb::model {
namespace {

class BodyPoseTest : public ::testing::Test {
 protected:
  MarkerSet set_ = LoadMarkerSet(test::Data("markersets/muve.toml"));
  BackpackModel backpack_ = LoadBackpack(test::Data("backpack.toml"));

  // Markers of a participant whose trunk frame is `trunk` and whose hips are at +-0.09 m in y of
  // the trunk frame origin (the hips lie on the trunk's pivot axis).
  MarkerFrame Frame(const Pose& trunk) const {
    MarkerFrame f(set_.size());
    const Pose b = trunk * backpack_.in_trunk;
    for (int i = 0; i < set_.size(); ++i) {
      f.position.col(i) = trunk * Vec3(0.0, 0.0, -0.9);  // feet and finger: somewhere below
    }
    f.position.col(set_.hip_left) = trunk.translation() + Vec3(0.0, 0.09, 0.0);
    f.position.col(set_.hip_right) = trunk.translation() + Vec3(0.0, -0.09, 0.0);
    for (int i : set_.backpack) f.position.col(i) = b * set_.markers[i].in_backpack;
    return f;
  }
};

TEST_F(BodyPoseTest, StandingParticipant) {
  const Pose trunk = MakePose(Vec3(0.25, -0.1, 0.92), Vec3::Zero());
  BodyPose bp;
  EstimateBodyPose(set_, backpack_.in_trunk, Frame(trunk), &bp);
  ASSERT_TRUE(bp.hips_valid);
  ASSERT_TRUE(bp.trunk_valid);
  EXPECT_LT((bp.sup - Vec2(0.25, -0.1)).norm(), 1e-12);
  EXPECT_LT((bp.trunk.linear() - Mat3::Identity()).norm(), 1e-9);
  EXPECT_LT((bp.trunk.translation() - trunk.translation()).norm(), 1e-12);
  EXPECT_LT(bp.fit_rms_m, 1e-9);
  EXPECT_EQ(bp.missing_mask, 0u);
}

TEST_F(BodyPoseTest, RecoversTrunkOrientationOfABow) {
  for (const Vec3& rpy : {Vec3(0, 0.5, 0), Vec3(-0.4, 0, 0), Vec3(0.1, 0.7, -1.4)}) {
    const Pose trunk = MakePose(Vec3(0.0, 0.0, 0.9), rpy);
    BodyPose bp;
    EstimateBodyPose(set_, backpack_.in_trunk, Frame(trunk), &bp);
    ASSERT_TRUE(bp.trunk_valid);
    EXPECT_LT((bp.trunk.linear() - trunk.linear()).norm(), 1e-9);
  }
}

TEST_F(BodyPoseTest, ReportsOccludedMarkersAndNeverReplacesThem) {
  const Pose trunk = MakePose(Vec3(0.0, 0.0, 0.9), Vec3(0, 0.3, 0));
  MarkerFrame f = Frame(trunk);
  const int c = set_.Index("BP_C");
  ASSERT_GE(c, 0);
  f.occluded[c] = 1;
  f.position.col(c) = Vec3(100, 100, 100);  // garbage under the flag must not be used
  BodyPose bp;
  EstimateBodyPose(set_, backpack_.in_trunk, f, &bp);
  EXPECT_TRUE(bp.trunk_valid);
  EXPECT_EQ(bp.backpack_visible, 4);
  EXPECT_LT((bp.trunk.linear() - trunk.linear()).norm(), 1e-9);
  EXPECT_EQ(bp.MissingNames(set_), std::vector<std::string>{"BP_C"});

  // Three of five backpack markers gone: the trunk cannot be fitted.
  f.occluded[set_.Index("BP_TL")] = 1;
  f.position.col(set_.Index("BP_TR")).x() = std::nan("");
  EstimateBodyPose(set_, backpack_.in_trunk, f, &bp);
  EXPECT_FALSE(bp.trunk_valid);
  EXPECT_EQ(bp.MissingNames(set_).size(), 3u);

  // A hip gone: no SUP.
  f = Frame(trunk);
  f.occluded[set_.hip_left] = 1;
  EstimateBodyPose(set_, backpack_.in_trunk, f, &bp);
  EXPECT_FALSE(bp.hips_valid);
  EXPECT_TRUE(bp.trunk_valid);
  EXPECT_EQ(bp.MissingNames(set_), std::vector<std::string>{"LHIP"});
}

TEST_F(BodyPoseTest, WrongFrameSizeIsAnError) {
  BodyPose bp;
  EXPECT_THROW(EstimateBodyPose(set_, backpack_.in_trunk, MarkerFrame(3), &bp), Error);
}

}  // namespace
}  // namespace slb::model
