// Bad data files are rejected with a message naming the file and the field.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/test_files.h"
#include "common/data_file.h"
#include "common/error.h"
#include "model/anthropometrics.h"
#include "model/arm_model.h"
#include "model/backpack.h"
#include "model/marker_set.h"
#include "test_paths.h"

namespace slb::model {
namespace {

using testutil::ErrorOf;
using testutil::ReadBytes;

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

// Writes `text` to a temporary file named `name` and returns its path.
std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "slb_model_files_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

void ExpectNames(const std::string& message, const std::filesystem::path& file, const std::string& field) {
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find(field), std::string::npos) << message;
}

class BadRobotFile : public ::testing::Test {
 protected:
  std::string good_ = ReadBytes(test::Data("robots/gen3.toml"));
};

TEST_F(BadRobotFile, MissingField) {
  const auto p = Write("missing.toml", Replace(good_, "child_mass = 1.1636\nchild_com = [-4.4e-5, -0.09958", "child_com = [-4.4e-5, -0.09958"));
  const std::string msg = ErrorOf([&] { LoadArmModel(p); });
  ExpectNames(msg, p, "joint[1].child_mass");
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST_F(BadRobotFile, WrongUnit) {
  const auto p = Write("unit.toml", Replace(good_, "length = \"m\"", "length = \"kg\""));
  ExpectNames(ErrorOf([&] { LoadArmModel(p); }), p, "units.length");
}

TEST_F(BadRobotFile, UnknownUnit) {
  const auto p = Write("unit2.toml", Replace(good_, "length = \"m\"", "length = \"furlong\""));
  ExpectNames(ErrorOf([&] { LoadArmModel(p); }), p, "units.length");
}

TEST_F(BadRobotFile, NonNumericValue) {
  const auto p = Write("text.toml", Replace(good_, "child_mass = 0.9302", "child_mass = \"heavy\""));
  const std::string msg = ErrorOf([&] { LoadArmModel(p); });
  ExpectNames(msg, p, "joint[3].child_mass");
}

TEST_F(BadRobotFile, NegativeMassAndWrongLimits) {
  auto p = Write("neg.toml", Replace(good_, "child_mass = 0.9302", "child_mass = -0.9302"));
  ExpectNames(ErrorOf([&] { LoadArmModel(p); }), p, "joint[3].child_mass");
  p = Write("lim.toml", Replace(good_, "lower = -2.57", "lower = 2.7"));
  ExpectNames(ErrorOf([&] { LoadArmModel(p); }), p, "joint[3].upper");
  p = Write("vec.toml", Replace(good_, "origin_xyz = [0.0, 0.0, 0.15643]", "origin_xyz = [0.0, 0.15643]"));
  ExpectNames(ErrorOf([&] { LoadArmModel(p); }), p, "joint[0].origin_xyz");
}

TEST_F(BadRobotFile, MillimetresAreConverted) {
  std::string mm = Replace(good_, "length = \"m\"", "length = \"mm\"");
  mm = Replace(mm, "origin_xyz = [0.0, 0.0, 0.15643]", "origin_xyz = [0.0, 0.0, 156.43]");
  const ArmModel m = LoadArmModel(Write("mm.toml", mm));
  EXPECT_NEAR(m.joint_origin[0].translation().z(), 0.15643, 1e-12);
  EXPECT_NEAR(m.joint_origin[1].translation().z(), -0.12838e-3, 1e-15) << "the other lengths are now mm too";
}

TEST(BadDataFiles, WinterTableThatDoesNotSumToOne) {
  const std::string good = ReadBytes(test::Data("anthropometrics/winter.toml"));
  const auto p = Write("winter.toml", Replace(good, "mass_fraction = 0.497", "mass_fraction = 0.597"));
  ExpectNames(ErrorOf([&] { LoadAnthropometricTable(p); }), p, "segment");
}

TEST(BadDataFiles, MarkerSetWithoutHips) {
  const std::string good = ReadBytes(test::Data("markersets/muve.toml"));
  const auto p = Write("markers.toml", Replace(good, "role = \"hip_left\"", "role = \"hip_lft\""));
  ExpectNames(ErrorOf([&] { LoadMarkerSet(p); }), p, "marker[0].role");
}

TEST(BadDataFiles, MissingFileIsNamed) {
  const std::filesystem::path p = "/nonexistent/robot.toml";
  EXPECT_NE(ErrorOf([&] { LoadArmModel(p); }).find(p.string()), std::string::npos);
}

TEST(BadDataFiles, BackpackWithTooManyArms) {
  std::string text = ReadBytes(test::Data("backpack.toml"));
  const auto mount = text.substr(text.find("\n[[mount]]"));
  for (int i = 0; i < 2; ++i) text += "\n" + mount;  // 6 mounts
  const auto p = Write("backpack_too_many.toml", text);
  std::filesystem::create_directories(p.parent_path() / "robots");
  std::filesystem::copy_file(test::Data("robots/gen3.toml"), p.parent_path() / "robots/gen3.toml",
                             std::filesystem::copy_options::overwrite_existing);
  const std::string msg = ErrorOf([&] { LoadBackpack(p); });
  ExpectNames(msg, p, "mount");
  EXPECT_EQ(LoadBackpack(test::Data("backpack.toml"), 1).arms.size(), 1u);
  EXPECT_THROW(LoadBackpack(test::Data("backpack.toml"), 3), Error);
  EXPECT_NE(msg.find("mount"), std::string::npos) << msg;
}

// Issue 9 item 10: a misspelt field, a physically absurd value, a path out of the data folder and a
// file that is not a small regular file are refused, each naming the file and the field.
TEST_F(BadRobotFile, UnknownFieldIsRefusedNotIgnored) {
  const auto p = Write("misspelt.toml", Replace(good_, "effort_limit = 39\nchild_mass = 1.3773", "efort_limit = 39\nchild_mass = 1.3773"));
  const std::string msg = ErrorOf([&] { LoadArmModel(p); });
  ExpectNames(msg, p, "joint[0].efort_limit");
  EXPECT_NE(msg.find("unknown field"), std::string::npos) << msg;
}

TEST_F(BadRobotFile, PhysicallyAbsurdValuesAreRefused) {
  const auto fast = Write("fast.toml", Replace(good_, "velocity_limit = 1.3963", "velocity_limit = 1e9"));
  const std::string v = ErrorOf([&] { LoadArmModel(fast); });
  ExpectNames(v, fast, "joint[0].velocity_limit");
  EXPECT_NE(v.find("1e+09"), std::string::npos) << v;
  const auto heavy = Write("heavy.toml", Replace(good_, "child_mass = 1.3773", "child_mass = 1e6"));
  ExpectNames(ErrorOf([&] { LoadArmModel(heavy); }), heavy, "joint[0].child_mass");
  const auto far = Write("far.toml", Replace(good_, "origin_xyz = [0.0, 0.0, 0.15643]", "origin_xyz = [0.0, 0.0, 150.0]"));
  ExpectNames(ErrorOf([&] { LoadArmModel(far); }), far, "joint[0].origin_xyz");
  // The shipped file loads: the bounds are physical, not the robot's own limits.
  EXPECT_NO_THROW(LoadArmModel(test::Data("robots/gen3.toml")));
}

TEST(BadDataFiles, BackpackRobotPathStaysInsideTheDataFolder) {
  const std::string good = ReadBytes(test::Data("backpack.toml"));
  const std::string robot = "robot = \"robots/gen3.toml\"";
  ASSERT_NE(good.find(robot), std::string::npos);
  for (const std::string bad : {"/dev/zero", "../../etc/passwd", "robots/../../x.toml", ""}) {
    const auto p = Write("backpack_path.toml", Replace(good, robot, "robot = \"" + bad + "\""));
    const std::string msg = ErrorOf([&] { LoadBackpack(p); });
    ExpectNames(msg, p, "mount[0].robot");
  }
}

TEST(BadDataFiles, OnlySmallRegularFilesAreRead) {
  EXPECT_NE(ErrorOf([] { LoadArmModel("/dev/zero"); }).find("not a regular file"), std::string::npos);
  const auto dir = std::filesystem::temp_directory_path() / "slb_model_files_test";
  std::filesystem::create_directories(dir);
  EXPECT_NE(ErrorOf([&] { LoadArmModel(dir); }).find("not a regular file"), std::string::npos);
  const auto big = Write("big.toml", std::string(DataFile::kMaxBytes + 1, '#'));
  EXPECT_NE(ErrorOf([&] { LoadArmModel(big); }).find("MiB limit"), std::string::npos);
}

TEST(BadDataFiles, UnknownFieldsInEveryModelFile) {
  const auto table = Write("winter_extra.toml", ReadBytes(test::Data("anthropometrics/winter.toml")) + "\n[extra]\nx = 1\n");
  ExpectNames(ErrorOf([&] { LoadAnthropometricTable(table); }), table, "extra");
  const auto markers = Write("markers_extra.toml", Replace(ReadBytes(test::Data("markersets/muve.toml")), "role = \"hip_left\"",
                                                          "role = \"hip_left\"\nin_backpak = [0, 0, 0]"));
  ExpectNames(ErrorOf([&] { LoadMarkerSet(markers); }), markers, "in_backpak");
  std::string bp = ReadBytes(test::Data("backpack.toml"));
  bp = Replace(bp, "frame_mass", "frame_mas = 1\nframe_mass");
  const auto backpack = Write("backpack_extra.toml", bp);
  ExpectNames(ErrorOf([&] { LoadBackpack(backpack); }), backpack, "frame_mas");
}

}  // namespace
}  // namespace slb::model
