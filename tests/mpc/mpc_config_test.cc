#include "mpc/mpc_config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "common/error.h"

namespace slb::mpc {
namespace {

std::string ReadDefault() {
  std::ifstream f(std::string(SLB_TEST_DATA_DIR) + "/mpc.toml");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Replaces the first line starting with `key =` by `key = value`.
std::string With(std::string text, const std::string& key, const std::string& value) {
  const std::regex re("(^|\\n)" + key + " = [^\\n]*");
  return std::regex_replace(text, re, "$1" + key + " = " + value, std::regex_constants::format_first_only);
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseMpcConfig(text, "mpc.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(MpcConfig, LoadsShippedFileInSi) {
  const MpcConfig c = LoadMpcConfig(std::string(SLB_TEST_DATA_DIR) + "/mpc.toml");
  EXPECT_EQ(c.horizon, 20);
  EXPECT_DOUBLE_EQ(c.stage_dt_s, 0.020);  // 20 ms
  EXPECT_DOUBLE_EQ(c.k0, 4.0);            // paper eq. 4
  EXPECT_DOUBLE_EQ(c.q_max_rad(1), 2.205);  // Gen3 J2: 2.24 (robots/gen3.toml) - 0.035 (the driver's margin)
  EXPECT_DOUBLE_EQ(c.q_max_rad(3), 2.535);  // Gen3 J4: 2.57 - 0.035
  EXPECT_DOUBLE_EQ(c.qd_max_rad_s(0), 1.3963);
  EXPECT_DOUBLE_EQ(c.u_max_rad_s2(2), 1.56);
  EXPECT_DOUBLE_EQ(c.q0_diag(6), 1000.0);  // wrist position x
  EXPECT_DOUBLE_EQ(c.q0_diag(3), 4.0);     // elbow velocity x
}

TEST(MpcConfig, UnitsAreConverted) {
  std::string t = ReadDefault();
  t = std::regex_replace(t, std::regex("angle = \"rad\""), "angle = \"deg\"");
  const MpcConfig c = ParseMpcConfig(t, "mpc.toml");
  EXPECT_NEAR(c.q_max_rad(1), 2.205 * 3.14159265358979 / 180.0, 1e-12);
}

TEST(MpcConfig, BadValuesNameTheField) {
  const std::string t = ReadDefault();
  EXPECT_NE(ErrorOf(With(t, "stage_dt", "-5")).find("horizon.stage_dt"), std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "stages", "0")).find("horizon.stages"), std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "floor", "0.0")).find("adaptation.floor"), std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "k0", "-4")).find("adaptation.k0"), std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "acceleration", "[0.01, 0.0, 0.01, 0.01]")).find("weights.acceleration"),
            std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "wrist_position", "[1.0, 2.0]")).find("weights.wrist_position"), std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "position_max", "[6.2832, -3.0, 6.2832, 2.66]")).find("limits.position_max"),
            std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "velocity_max", "[1.0, 1.0, -1.0, 1.0]")).find("limits.velocity_max"),
            std::string::npos);
  EXPECT_NE(ErrorOf(With(t, "max_iterations", "0")).find("solver.max_iterations"), std::string::npos);
  const std::string msg = ErrorOf(With(t, "stage_dt", "-5"));
  EXPECT_NE(msg.find("mpc.toml:"), std::string::npos) << msg;
}

TEST(MpcConfig, AdaptiveFactorsFollowEq4WithFloor) {
  MpcConfig c;
  c.k0 = 4.0;
  c.tracking_floor = 0.05;
  EXPECT_DOUBLE_EQ(TrackingFactor(c, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(TrackingFactor(c, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(EffortFactor(c, 1.0), 1.25);
  EXPECT_DOUBLE_EQ(TrackingFactor(c, 3.9), 0.05);  // 1 - 3.9/4 = 0.025 < floor
  EXPECT_DOUBLE_EQ(TrackingFactor(c, 10.0), 0.05);  // never negative
  EXPECT_DOUBLE_EQ(EffortFactor(c, 10.0), 3.5);
}

}  // namespace
}  // namespace slb::mpc
