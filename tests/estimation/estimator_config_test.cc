#include "estimation/estimator_config.h"

#include <gtest/gtest.h>

#include <string>

#include "common/data_file.h"
#include "common/error.h"

namespace slb::estimation {
namespace {

constexpr const char* kGood = R"(
[units]
length = "mm"
velocity = "m/s"
time = "ms"
[timing]
max_occlusion = 200
[gain_norm]
velocity_time_constant = 10
[com]
velocity_walk_std = 0.3
measurement_std = 2.0
initial_velocity_std = 0.5
[sup]
velocity_walk_std = 0.1
measurement_std = 1.5
initial_velocity_std = 0.2
[hcom]
velocity_walk_std = 0.3
measurement_std = 2.0
initial_velocity_std = 0.5
[shoulder]
velocity_walk_std = 0.3
measurement_std = 1.0
initial_velocity_std = 0.5
[elbow]
velocity_walk_std = 1.0
measurement_std = 1.0
initial_velocity_std = 1.0
[wrist]
velocity_walk_std = 1.0
measurement_std = 1.0
initial_velocity_std = 1.0
)";

// The error message of loading `text` (named "est.toml"), or "" when it loads.
std::string LoadError(const std::string& text) {
  try {
    EstimatorConfigFromDataFile(DataFile::FromString(text, "est.toml"));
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

TEST(EstimatorConfig, LoadsAndConvertsToSi) {
  const EstimatorConfig c = EstimatorConfigFromDataFile(DataFile::FromString(kGood, "est.toml"));
  EXPECT_DOUBLE_EQ(c.group(NoiseGroup::kCom).measurement_std_m, 0.002);
  EXPECT_DOUBLE_EQ(c.group(NoiseGroup::kSup).measurement_std_m, 0.0015);
  EXPECT_DOUBLE_EQ(c.group(NoiseGroup::kWrist).velocity_walk_std_mps, 1.0);
  EXPECT_DOUBLE_EQ(c.group(NoiseGroup::kShoulder).SpectralDensity(), 0.09);
  EXPECT_DOUBLE_EQ(c.max_occlusion_s, 0.2);
  EXPECT_DOUBLE_EQ(c.gain_velocity_time_constant_s, 0.01);
}

TEST(EstimatorConfig, ShippedFileLoads) {
  const EstimatorConfig c = LoadEstimatorConfig(std::string(SLB_TEST_DATA_DIR) + "/estimation.toml");
  EXPECT_GT(c.group(NoiseGroup::kElbow).measurement_std_m, 0.0);
  EXPECT_LT(c.group(NoiseGroup::kElbow).measurement_std_m, 0.01);  // mm, not m
}

TEST(EstimatorConfig, ShippedFileEqualsStructDefaults) {
  const EstimatorConfig file = LoadEstimatorConfig(std::string(SLB_TEST_DATA_DIR) + "/estimation.toml");
  const EstimatorConfig defaults;
  for (int g = 0; g < kNumNoiseGroups; ++g) {
    const auto u = static_cast<std::size_t>(g);
    EXPECT_NEAR(file.groups[u].velocity_walk_std_mps, defaults.groups[u].velocity_walk_std_mps, 1e-15) << g;
    EXPECT_NEAR(file.groups[u].measurement_std_m, defaults.groups[u].measurement_std_m, 1e-15) << g;
    EXPECT_NEAR(file.groups[u].initial_velocity_std_mps, defaults.groups[u].initial_velocity_std_mps, 1e-15)
        << g;
  }
  EXPECT_NEAR(file.max_occlusion_s, defaults.max_occlusion_s, 1e-15);
  EXPECT_NEAR(file.gain_velocity_time_constant_s, defaults.gain_velocity_time_constant_s, 1e-15);
  EXPECT_EQ(file.innovation_gate_sigma, defaults.innovation_gate_sigma);
}

TEST(EstimatorConfig, GateIsOptionalAndChecked) {
  EXPECT_EQ(EstimatorConfigFromDataFile(DataFile::FromString(kGood, "est.toml")).innovation_gate_sigma, 0.0);
  const std::string with_gate = std::string(kGood) + "[gate]\ninnovation_sigma = 6\n";
  EXPECT_EQ(EstimatorConfigFromDataFile(DataFile::FromString(with_gate, "est.toml")).innovation_gate_sigma,
            6.0);
  const std::string e = LoadError(std::string(kGood) + "[gate]\ninnovation_sigma = -1\n");
  EXPECT_NE(e.find("est.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("gate.innovation_sigma"), std::string::npos) << e;
}

TEST(EstimatorConfig, NegativeNoiseNamesFileAndField) {
  const std::string e = LoadError(Replace(kGood, "measurement_std = 1.5", "measurement_std = -1.5"));
  EXPECT_NE(e.find("est.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("sup.measurement_std"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
}

TEST(EstimatorConfig, MissingGroupNamesIt) {
  const std::string e = LoadError(Replace(kGood, "[wrist]", "[wrist_typo]"));
  // The unknown table is reported first; without it, the missing one.
  EXPECT_NE(e.find("wrist_typo"), std::string::npos) << e;
  std::string text = kGood;
  text = text.substr(0, text.find("[wrist]"));
  const std::string e2 = LoadError(text);
  EXPECT_NE(e2.find("est.toml:"), std::string::npos) << e2;
  EXPECT_NE(e2.find("wrist"), std::string::npos) << e2;
  EXPECT_NE(e2.find("missing"), std::string::npos) << e2;
}

TEST(EstimatorConfig, WrongUnitNamesUnitsField) {
  const std::string e = LoadError(Replace(kGood, "length = \"mm\"", "length = \"kg\""));
  EXPECT_NE(e.find("est.toml:"), std::string::npos) << e;
  EXPECT_NE(e.find("units.length"), std::string::npos) << e;
  const std::string e2 = LoadError(Replace(kGood, "velocity = \"m/s\"", "velocity = \"rad/s\""));
  EXPECT_NE(e2.find("units.velocity"), std::string::npos) << e2;
}

TEST(EstimatorConfig, MissingFieldAndUnknownField) {
  const std::string e = LoadError(Replace(kGood, "initial_velocity_std = 0.2", ""));
  EXPECT_NE(e.find("sup.initial_velocity_std"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  const std::string e2 = LoadError(Replace(kGood, "max_occlusion = 200", "max_occlusion = 200\nmax_gap = 3"));
  EXPECT_NE(e2.find("timing.max_gap"), std::string::npos) << e2;
  const std::string e3 =
      LoadError(Replace(kGood, "velocity_time_constant = 10", "velocity_time_constant = -1"));
  EXPECT_NE(e3.find("gain_norm.velocity_time_constant"), std::string::npos) << e3;
}

TEST(EstimatorConfig, ValidateRejectsNonFinite) {
  EstimatorConfig c;
  c.group(NoiseGroup::kElbow).velocity_walk_std_mps = std::numeric_limits<double>::quiet_NaN();
  try {
    c.Validate("cfg");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cfg: elbow.velocity_walk_std"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slb::estimation
