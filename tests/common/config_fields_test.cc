// The field archive (common/config_fields.h): a format declared once by its visits gives the
// parsing, the refusal of unknown keys (with the list of the visited keys), the defaults of
// optional fields and every message "<file>:<line>: <path>: <what>". The expected messages are
// written out by hand.
#include "common/config_fields.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "tests/support/test_files.h"

namespace slb {
namespace {

using testutil::ErrorOf;

enum class Mode { kFast, kSlow };
constexpr std::array<Word<Mode>, 2> kModes{{{"fast", Mode::kFast}, {"slow", Mode::kSlow}}};

struct Trait {
  double mean{0}, sd{0};
  template <class Archive>
  void Visit(Archive* a) {
    a->Visit("mean", &mean, {.unit = Dimension::kLength});
    a->Visit("sd", &sd, {.unit = Dimension::kLength, .bound = NonNegative()});
  }
};

struct Config {
  double rate_hz{100};
  double delay_s{0.01};
  int stages{20};
  bool warm{true};
  Mode mode{Mode::kFast};
  std::string name{"default"};
  Eigen::Vector3d xyz{Eigen::Vector3d::Zero()};
  Trait height;
  std::vector<Trait> parts;
  std::map<std::string, double> fractions;

  template <class Archive>
  void Visit(Archive* a) {
    a->Table("timing", [&](auto* t) {
      t->Visit("rate", &rate_hz, {.unit = Dimension::kFrequency, .bound = Positive()});
      t->Visit("delay", &delay_s, {.unit = Dimension::kTime, .bound = Closed(0.0, 0.5), .optional = true});
    });
    a->Visit("stages", &stages, {.bound = Closed(1, 128)});
    a->Visit("warm", &warm, {.optional = true});
    a->Visit("mode", &mode, kModes, {.optional = true});
    a->Visit("name", &name, {.optional = true, .printable = true});
    a->Visit("xyz", &xyz, {.unit = Dimension::kLength, .bound = Closed(-1.0, 1.0), .optional = true});
    a->Visit("height", &height);
    a->Visit("part", &parts, {.optional = true});
    a->Table("fraction",
             [&](auto* t) {
               for (const std::string& key : t->Keys())
                 t->Visit(key, &fractions[key], {.bound = OpenClosed(0.0, 1.0)});
               t->Check("trunk", fractions.count("trunk") > 0, "missing field");
             },
             {.optional = true});
    a->Check("stages", stages % 2 == 0, "expected an even number of stages");
  }
};

constexpr const char* kGood = R"(stages = 10
mode = "slow"
xyz = [10, 0, -20]

[units]
length = "cm"
time = "ms"
frequency = "Hz"

[timing]
rate = 200

[height]
mean = 174
sd = 9

[[part]]
mean = 1
sd = 0

[[part]]
mean = 2
sd = 1

[fraction]
trunk = 0.5
leg = 0.25
)";

Config Read(const std::string& text) {
  const DataFile f = DataFile::FromString(text, "c.toml");
  Config c;
  ReadFields(f, [&](FieldReader* a) { c.Visit(a); });
  return c;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(ConfigFields, ReadsEveryFieldInSiAndKeepsTheDefaultsOfOptionalOnesLeftOut) {
  const Config c = Read(kGood);
  EXPECT_DOUBLE_EQ(c.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(c.delay_s, 0.01);  // left out: the default
  EXPECT_EQ(c.stages, 10);
  EXPECT_TRUE(c.warm);  // left out
  EXPECT_EQ(c.mode, Mode::kSlow);
  EXPECT_EQ(c.name, "default");  // left out
  EXPECT_DOUBLE_EQ(c.xyz.x(), 0.1);
  EXPECT_DOUBLE_EQ(c.xyz.z(), -0.2);
  EXPECT_DOUBLE_EQ(c.height.mean, 1.74);
  ASSERT_EQ(c.parts.size(), 2u);
  EXPECT_DOUBLE_EQ(c.parts[1].sd, 0.01);
  EXPECT_EQ(c.fractions.size(), 2u);
  EXPECT_DOUBLE_EQ(c.fractions.at("leg"), 0.25);
}

TEST(ConfigFields, AnUnknownKeyIsRefusedWithTheVisitedKeysEvenWhenItsFieldIsMissing) {
  // "rat" for "rate": the unknown key, not the missing rate, is what the message says.
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "rate = 200", "rat = 200")); }),
            "c.toml:11: timing.rat: unknown field (expected one of rate, delay)");
  EXPECT_EQ(
      ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 10\nstage = 3")); }),
      "c.toml:2: stage: unknown field (expected one of timing, stages, warm, mode, name, xyz, height, part, "
      "fraction, units)");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "mean = 2\n", "mean = 2\nmedian = 3\n")); }),
            "c.toml:23: part[1].median: unknown field (expected one of mean, sd)");
  // An unknown key wins over an error in another field of its table.
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "sd = 9", "sd = -9\nsdd = 1")); }),
            "c.toml:16: height.sdd: unknown field (expected one of mean, sd)");
}

TEST(ConfigFields, MissingAndMistypedFieldsNameTheirPath) {
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "[height]\nmean = 174\n", "[height]\n")); }),
            "c.toml:13: height.mean: missing field");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "[height]\nmean = 174\nsd = 9\n", "")); }),
            "c.toml:1: height: missing field");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 10.5")); }),
            "c.toml:1: stages: expected an integer, found a number");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 10\nwarm = \"yes\"")); }),
            "c.toml:2: warm: expected true or false, found a string");
}

TEST(ConfigFields, BoundsAreCheckedAndStatedInTheFilesUnit) {
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "rate = 200", "rate = 0")); }),
            "c.toml:11: timing.rate: expected a value > 0, got 0");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "rate = 200", "rate = 200\ndelay = 600")); }),
            "c.toml:12: timing.delay: expected a value in 0 .. 500 (in the file's time unit), got 600");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 200")); }),
            "c.toml:1: stages: expected an integer in 1 .. 128, got 200");
  EXPECT_EQ(
      ErrorOf([] { Read(Replace(kGood, "xyz = [10, 0, -20]", "xyz = [10, 0, -200]")); }),
      "c.toml:3: xyz: element 2: expected a value in -100 .. 100 (in the file's length unit), got -200");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "xyz = [10, 0, -20]", "xyz = [10, 0]")); }),
            "c.toml:3: xyz: expected 3 numbers, found 2");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "leg = 0.25", "leg = 1.5")); }),
            "c.toml:27: fraction.leg: expected a value in (0, 1], got 1.5");
  // A table whose keys are data takes any key, and its rules name the key they need.
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "trunk = 0.5", "arm = 0.5")); }),
            "c.toml:25: fraction.trunk: missing field");
}

TEST(ConfigFields, WordsTextAndRulesBetweenFields) {
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "mode = \"slow\"", "mode = \"medium\"")); }),
            "c.toml:2: mode: unknown mode 'medium' (expected fast or slow)");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "mode = \"slow\"", "name = \"a\\u001b[31m\"")); }).substr(0, 22),
            "c.toml:2: name: 'a\\x1b");
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 11")); }),
            "c.toml:1: stages: expected an even number of stages");
  // A rule is not checked after a field of its table failed: the first error is the one said.
  EXPECT_EQ(ErrorOf([] { Read(Replace(kGood, "stages = 10", "stages = 11\nwarm = 1")); }),
            "c.toml:2: warm: expected true or false, found an integer");
}

// The values in memory, held to the same visits (what a struct's Validate does).
struct Limits {
  double rate_hz{100};
  int stages{20};
  Eigen::Vector3d xyz{Eigen::Vector3d::Zero()};
  Trait height;
  template <class Archive>
  void Visit(Archive* a) {
    a->Table("timing", [&](auto* t) {
      t->Visit("rate", &rate_hz, {.unit = Dimension::kFrequency, .bound = Positive()});
    });
    a->Visit("stages", &stages, {.bound = Closed(1, 128)});
    a->Visit("xyz", &xyz, {.unit = Dimension::kLength, .bound = Closed(-1.0, 1.0)});
    a->Visit("height", &height);
    a->Check("stages", stages % 2 == 0, "expected an even number of stages");
  }
};

std::string CheckError(Limits l) {
  return ErrorOf([&] {
    FieldChecker check("--override");
    l.Visit(&check);
  });
}

TEST(ConfigFields, TheCheckerHoldsValuesInMemoryToTheSameBoundsInSi) {
  EXPECT_EQ(CheckError(Limits{}), "");
  Limits l;
  l.rate_hz = -1;
  EXPECT_EQ(CheckError(l), "--override: timing.rate: expected a value > 0, got -1");
  l = Limits{};
  l.rate_hz = std::numeric_limits<double>::infinity();
  EXPECT_EQ(CheckError(l), "--override: timing.rate: expected a finite value, got inf");
  l = Limits{};
  l.stages = 129;
  EXPECT_EQ(CheckError(l), "--override: stages: expected an integer in 1 .. 128, got 129");
  l = Limits{};
  l.xyz.y() = 2.0;  // m: the bounds are SI in memory
  EXPECT_EQ(CheckError(l), "--override: xyz: element 1: expected a value in -1 .. 1, got 2");
  l = Limits{};
  l.height.sd = std::nan("");
  EXPECT_EQ(CheckError(l), "--override: height.sd: expected a finite value, got nan");
  l = Limits{};
  l.stages = 21;
  EXPECT_EQ(CheckError(l), "--override: stages: expected an even number of stages");
}

}  // namespace
}  // namespace slb
