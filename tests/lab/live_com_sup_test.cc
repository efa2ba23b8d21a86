// LiveStatus::com_sup_m's one definition (lib/lab/live_com_sup.h) against independent references:
// the closed form of a rigidly pitched trunk without the backpack (FACTS.md section 2), and, with
// the backpack and its arms, the paper's model placed by the true hips and trunk rather than by
// the markers' Kabsch fit; and NaN whenever the frame cannot give the SUP or the trunk.
#include "lab/live_com_sup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/lab/standing_frame.h"

namespace slb::lab {
namespace {

using testing::ClosedFormComSup;
using testing::StandingFrame;
using testing::TrunkPose;

class LiveComSupTest : public ::testing::Test {
 protected:
  const std::string data_ = SLB_TEST_DATA_DIR;
  const model::AnthropometricTable table_ = model::LoadAnthropometricTable(data_ + "/anthropometrics/winter.toml");
  const model::MarkerSet markers_ = model::LoadMarkerSet(data_ + "/markersets/muve.toml");
  const model::BackpackModel backpack_ = model::LoadBackpack(data_ + "/backpack.toml");

  model::FullJoints Home(int a) const {
    model::FullJoints q;
    for (int j = 0; j < model::kArmJoints; ++j) q[j] = backpack_.arms[static_cast<std::size_t>(a)].home_rad[static_cast<std::size_t>(j)];
    return q;
  }
};

TEST_F(LiveComSupTest, WithoutTheBackpackItIsTheClosedFormOfTheTrunksPitch) {
  LiveComSup c(table_, 1.74, 73.7, std::nullopt, markers_, backpack_.in_trunk);
  for (const double tilt : {0.0, 0.1, 0.3, 0.6}) {
    c.Frame(StandingFrame(markers_, backpack_, model::Vec3(0.3, -0.1, 0.92), tilt));
    EXPECT_NEAR(c.Value(), ClosedFormComSup(1.74, tilt), 1e-9) << tilt;
  }
  // Taller: the trunk and its CoM's distance from the hips scale with the height; the mass cancels.
  LiveComSup tall(table_, 1.90, 95.0, std::nullopt, markers_, backpack_.in_trunk);
  tall.Frame(StandingFrame(markers_, backpack_, model::Vec3(0.0, 0.0, 1.0), 0.3));
  EXPECT_NEAR(tall.Value(), ClosedFormComSup(1.90, 0.3), 1e-9);
}

TEST_F(LiveComSupTest, WithTheBackpackItIsTheModelAtTheTruePoseWithTheArmsAtTheirJoints) {
  LiveComSup c(table_, 1.74, 73.7, backpack_, markers_, backpack_.in_trunk);
  const model::Vec3 hips(0.05, 0.02, 0.9);
  const double tilt = 0.25;
  c.Frame(StandingFrame(markers_, backpack_, hips, tilt));
  std::array<model::FullJoints, model::kMaxArms> q;
  for (auto& qa : q) qa.setZero();
  for (int a = 0; a < static_cast<int>(backpack_.arms.size()); ++a) {
    q[static_cast<std::size_t>(a)] = Home(a);
    q[static_cast<std::size_t>(a)][1] += 0.2 * (a + 1);  // off home: the arms' CoM moves
    c.Arm(a, q[static_cast<std::size_t>(a)]);
  }
  const model::SystemModel m = model::PaperModel(table_, 1.74, 73.7, backpack_);
  model::SystemData d;
  model::ComputeSystem(m, hips + model::Vec3(0, 0.1, 0), hips - model::Vec3(0, 0.1, 0), TrunkPose(hips, tilt), q, &d);
  const double expected = (model::Horizontal(d.com) - model::Horizontal(hips)).norm();
  EXPECT_NEAR(c.Value(), expected, 1e-9);
  // The arms count: at home the distance is another.
  for (int a = 0; a < static_cast<int>(backpack_.arms.size()); ++a) c.Arm(a, Home(a));
  EXPECT_GT(std::abs(c.Value() - expected), 1e-4);
}

TEST_F(LiveComSupTest, ItIsNotAValueWithoutAFrameAHipOrTheCluster) {
  LiveComSup c(table_, 1.74, 73.7, std::nullopt, markers_, backpack_.in_trunk);
  EXPECT_TRUE(std::isnan(c.Value())) << "no frame yet";
  const model::MarkerFrame good = StandingFrame(markers_, backpack_, model::Vec3(0.0, 0.0, 0.9), 0.2);
  c.Frame(good);
  EXPECT_FALSE(std::isnan(c.Value()));
  c.Clear();
  EXPECT_TRUE(std::isnan(c.Value())) << "the last frame was not usable";
  model::MarkerFrame no_hip = good;
  no_hip.occluded[static_cast<std::size_t>(markers_.hip_right)] = 1;
  c.Frame(no_hip);
  EXPECT_TRUE(std::isnan(c.Value())) << "no SUP without both hips";
  model::MarkerFrame no_cluster = good;
  for (std::size_t k = 0; k + 2 < markers_.backpack.size(); ++k) {
    no_cluster.occluded[static_cast<std::size_t>(markers_.backpack[k])] = 1;  // two markers left: no fit
  }
  c.Frame(no_cluster);
  EXPECT_TRUE(std::isnan(c.Value())) << "no trunk with fewer than 3 cluster markers";
}

}  // namespace
}  // namespace slb::lab
