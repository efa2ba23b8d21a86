// The TOML reader: SI conversion and messages "<file>:<line>: <field>: <what>".
#include "tests/support/test_files.h"
#include "common/data_file.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace slb {
namespace {

using testutil::ErrorOf;

constexpr const char* kText = R"([units]
length = "mm"
angle = "deg"

[arm]
reach = 900
tilt = 90
count = 3
name = "left"
offsets = [1, 2, 3]
bad = "x"
inf = inf

[[mount]]
xyz = [10, 20, 30]
[[mount]]
xyz = [1, 2]
)";

TEST(DataFile, ConvertsToSi) {
  const DataFile f = DataFile::FromString(kText, "cfg.toml");
  const TableView arm = f.root().Table("arm");
  EXPECT_DOUBLE_EQ(arm.Quantity("reach", Dimension::kLength), 0.9);
  EXPECT_DOUBLE_EQ(arm.Quantity("tilt", Dimension::kAngle), 1.5707963267948966);
  EXPECT_EQ(arm.Integer("count"), 3);
  EXPECT_EQ(arm.String("name"), "left");
  EXPECT_DOUBLE_EQ(arm.QuantityOr("absent", Dimension::kLength, 0.25), 0.25);
  EXPECT_DOUBLE_EQ(f.root().TableArray("mount")[0].Vector3("xyz", Dimension::kLength).z(), 0.03);
  EXPECT_EQ(arm.Numbers("offsets", Dimension::kLength).size(), 3u);
}

TEST(DataFile, ErrorsNameFileLineAndField) {
  const DataFile f = DataFile::FromString(kText, "cfg.toml");
  const TableView arm = f.root().Table("arm");
  EXPECT_EQ(ErrorOf([&] { arm.Number("missing"); }).find("cfg.toml:"), 0u);
  EXPECT_NE(ErrorOf([&] { arm.Number("missing"); }).find("arm.missing: missing field"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { arm.Number("bad"); }).find("cfg.toml:11: arm.bad"), std::string::npos)
      << ErrorOf([&] { arm.Number("bad"); });
  EXPECT_NE(ErrorOf([&] { arm.Number("inf"); }).find("arm.inf"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { arm.Quantity("reach", Dimension::kMass); }).find("units.mass"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { f.root().TableArray("mount")[1].Vector3("xyz", Dimension::kLength); }).find("mount[1].xyz"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { arm.Integer("name"); }).find("arm.name"), std::string::npos);
}

TEST(DataFile, SyntaxErrorsAndMissingFiles) {
  const std::string syntax = ErrorOf([] { DataFile::FromString("a = [1, 2\nb = 3\n", "broken.toml"); });
  EXPECT_EQ(syntax.find("broken.toml:"), 0u) << syntax;
  const std::string missing = ErrorOf([] { DataFile::Load("/no/such/file.toml"); });
  EXPECT_NE(missing.find("/no/such/file.toml"), std::string::npos) << missing;
}

TEST(DataFile, TextWithNumbersReplacesOnlyTheNamedNumbers) {
  const DataFile f = DataFile::FromString(kText, "cfg.toml");
  const DataFile changed =
      DataFile::FromString(f.TextWithNumbers({{"arm.reach", 0.25}, {"arm.count", 7.5}}), "new.toml");
  const TableView arm = changed.root().Table("arm");
  EXPECT_DOUBLE_EQ(arm.Quantity("reach", Dimension::kLength), 0.25e-3);  // in the file's unit, mm
  EXPECT_DOUBLE_EQ(arm.Number("count"), 7.5);
  EXPECT_DOUBLE_EQ(arm.Quantity("tilt", Dimension::kAngle), 1.5707963267948966);
  EXPECT_EQ(arm.String("name"), "left");
  EXPECT_EQ(changed.root().TableArray("mount").size(), 2u);
  EXPECT_EQ(ErrorOf([&] {
              f.TextWithNumbers({{"arm.name", 1.0}});
            }),
            "cfg.toml:9: arm.name: expected a number to replace, found a string");
  EXPECT_EQ(ErrorOf([&] {
              f.TextWithNumbers({{"arm.nope", 1.0}});
            }),
            "cfg.toml:1: arm.nope: missing field (expected a number to replace)");
  EXPECT_EQ(ErrorOf([&] {
              f.TextWithNumbers({{"no.such.table", 1.0}});
            }),
            "cfg.toml:1: no.such.table: missing field (expected a number to replace)");
}

TEST(DataFile, WrongDimensionUnit) {
  // Refused when the file is read, whether a field uses the dimension or not.
  const std::string msg =
      ErrorOf([] { DataFile::FromString("[units]\nlength = \"kg\"\n[a]\nx = 1\n", "u.toml"); });
  EXPECT_EQ(msg.find("u.toml:2: units.length: 'kg' is not a unit of length"), 0u) << msg;
}

TEST(DataFile, UnitsTablesRefuseKeysThatAreNotDimensions) {
  // Issue 22: a misspelt or unknown dimension was accepted in every data file, and noticed only if
  // a field asked for the dimension it meant.
  const std::string msg =
      ErrorOf([] { DataFile::FromString("[units]\nlength = \"mm\"\nlenght = \"m\"\n", "u.toml"); });
  EXPECT_EQ(msg.find("u.toml:3: units.lenght: unknown field (expected one of dimensionless, length, mass,"),
            0u)
      << msg;
  EXPECT_NE(ErrorOf([] {
              DataFile::FromString("units = 3\n", "v.toml");
            }).find("v.toml:1: units: expected a table"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              DataFile::FromString("[units]\ntime = 1\n", "w.toml");
            }).find("units.time: expected a string"),
            std::string::npos);
  EXPECT_NO_THROW(
      DataFile::FromString("[units]\ndimensionless = \"1\"\nangular_velocity = \"deg/s\"\n", "ok.toml"));
}

}  // namespace
}  // namespace slb
