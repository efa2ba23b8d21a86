#include "planning/planner_config.h"

#include <gtest/gtest.h>

#include <string>

#include "common/data_file.h"
#include "common/error.h"

namespace slb::planning {
namespace {

constexpr const char* kGood = R"(
[units]
frequency = "Hz"
[cost]
gamma = 2.0
zeta = 0.02
[descent]
step_scale = 0.9
momentum = false
max_iterations = 50
gradient_tolerance = 1e-6
warm_start = false
[reference]
damping = 1e-5
joint_weights = [1.0, 2.0, 3.0, 4.0]
k_null = 0.25
)";

std::string LoadError(const std::string& text) {
  try {
    PlannerConfigFromDataFile(DataFile::FromString(text, "plan.toml"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(PlannerConfig, Loads) {
  const PlannerConfig c = PlannerConfigFromDataFile(DataFile::FromString(kGood, "plan.toml"));
  EXPECT_EQ(c.gamma, 2.0);
  EXPECT_EQ(c.zeta, 0.02);
  EXPECT_EQ(c.step_scale, 0.9);
  EXPECT_EQ(c.max_iterations, 50);
  EXPECT_EQ(c.gradient_tolerance, 1e-6);
  EXPECT_FALSE(c.warm_start);
  EXPECT_FALSE(c.momentum);
  EXPECT_EQ(c.damping, 1e-5);
  EXPECT_EQ(c.joint_weights(3), 4.0);
  EXPECT_EQ(c.k_null_per_s, 0.25);
}

TEST(PlannerConfig, ShippedFileLoads) {
  const PlannerConfig c = LoadPlannerConfig(std::string(SLB_TEST_DATA_DIR) + "/planning.toml");
  EXPECT_GT(c.gamma, 0.0);
  EXPECT_GT(c.zeta, 0.0);
}

TEST(PlannerConfig, ShippedFileEqualsStructDefaults) {
  const PlannerConfig f = LoadPlannerConfig(std::string(SLB_TEST_DATA_DIR) + "/planning.toml");
  const PlannerConfig d;
  EXPECT_EQ(f.gamma, d.gamma);
  EXPECT_EQ(f.zeta, d.zeta);
  EXPECT_EQ(f.step_scale, d.step_scale);
  EXPECT_EQ(f.momentum, d.momentum);
  EXPECT_EQ(f.max_iterations, d.max_iterations);
  EXPECT_EQ(f.gradient_tolerance, d.gradient_tolerance);
  EXPECT_EQ(f.warm_start, d.warm_start);
  EXPECT_EQ(f.damping, d.damping);
  EXPECT_EQ(f.joint_weights, d.joint_weights);
  EXPECT_EQ(f.k_null_per_s, d.k_null_per_s);
}

TEST(PlannerConfig, ErrorsNameFileAndField) {
  std::string e = LoadError(Replace(kGood, "gamma = 2.0", "gamma = -2.0"));
  EXPECT_NE(e.find("plan.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("cost.gamma"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "zeta = 0.02", "zeta = 0"));
  EXPECT_NE(e.find("cost.zeta"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "step_scale = 0.9", "step_scale = 1.5"));
  EXPECT_NE(e.find("descent.step_scale"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "max_iterations = 50", "max_iterations = 0"));
  EXPECT_NE(e.find("descent.max_iterations"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "max_iterations = 50", "max_iterations = 5.5"));
  EXPECT_NE(e.find("descent.max_iterations"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "joint_weights = [1.0, 2.0, 3.0, 4.0]", "joint_weights = [1.0, 2.0]"));
  EXPECT_NE(e.find("reference.joint_weights"), std::string::npos) << e;
  e = LoadError(
      Replace(kGood, "joint_weights = [1.0, 2.0, 3.0, 4.0]", "joint_weights = [1.0, 2.0, 0.0, 4.0]"));
  EXPECT_NE(e.find("reference.joint_weights"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "damping = 1e-5", "damping = -1e-5"));
  EXPECT_NE(e.find("reference.damping"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "[descent]", "[descnet]"));
  EXPECT_NE(e.find("descnet"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "momentum = false", "momentum = 1"));
  EXPECT_NE(e.find("descent.momentum"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "damping = 1e-5", "dampnig = 1e-5"));
  EXPECT_NE(e.find("reference.dampnig"), std::string::npos) << e;
}

TEST(PlannerConfig, WrongUnitNamesUnitsField) {
  std::string e = LoadError(Replace(kGood, "frequency = \"Hz\"", "frequency = \"s\""));
  EXPECT_NE(e.find("units.frequency"), std::string::npos) << e;
  e = LoadError(Replace(kGood, "frequency = \"Hz\"", ""));
  EXPECT_NE(e.find("units"), std::string::npos) << e;
}

TEST(PlannerConfig, ValidateRejectsBadStruct) {
  PlannerConfig c;
  c.joint_weights(1) = -1.0;
  EXPECT_THROW(c.Validate(), Error);
  c = PlannerConfig{};
  c.k_null_per_s = -0.1;
  EXPECT_THROW(c.Validate(), Error);
  EXPECT_NO_THROW(PlannerConfig{}.Validate());
}

}  // namespace
}  // namespace slb::planning
