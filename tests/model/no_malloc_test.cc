// The kinematics and the system CoM allocate nothing (STYLE: prove the hot path does not allocate).
#define EIGEN_RUNTIME_NO_MALLOC
#include <Eigen/Core>
#include <gtest/gtest.h>

#include "model/system_model.h"

namespace slb::model {
namespace {

TEST(NoMalloc, SystemComputationDoesNotAllocate) {
  const auto data = std::filesystem::path(SLB_TEST_DATA_DIR);
  const AnthropometricTable table = LoadAnthropometricTable(data / "anthropometrics/winter.toml");
  SystemModel model{ComputeHumanSegments(table, 1.8, 80), LoadBackpack(data / "backpack.toml"),
                    HumanComMode::kTrunkAndLegs};
  std::array<FullJoints, kMaxArms> q{};
  for (auto& qa : q) qa = FullJoints::Constant(0.3);
  SystemData d;
  const Pose trunk = MakePose(Vec3(0, 0, 0.9), Vec3(0, 0.3, 0));
  Eigen::internal::set_is_malloc_allowed(false);
  for (int i = 0; i < 100; ++i) {
    ComputeSystem(model, Vec3(0, 0.1, 0.9), Vec3(0, -0.1, 0.9), trunk, q, &d);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_GT(d.total_mass_kg, 80.0);
}

}  // namespace
}  // namespace slb::model
