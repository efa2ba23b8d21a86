// The bus options declared once (comm/bus_options.h): what the parser takes into BusOptions, and
// that slb-lab, slb-controller (and, for the key, `slb session run --lab lcm`) refuse the same bad
// bus option with the same message, before their start-up line.
#include "comm/bus_options.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::comm {
namespace {

const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

using testutil::ErrorOf;

TEST(BusOptions, TheParserFillsEveryBusOption) {
  BusOptions bus;
  Options o("test", "[options]");
  AddBusOptions(o, &bus, BusRole::kLabProcess);
  ASSERT_TRUE(
      o.Parse({"--lcm-url", "udpm://239.255.76.67:7001?ttl=1", "--allow-lcm-ttl", "--lab-key", "/x/lab.key",
               "--insecure-no-lab-key", "--test-clock-offset", "2500000", "--test-clock-drift", "-50"}));
  EXPECT_EQ(bus.lcm_url, "udpm://239.255.76.67:7001?ttl=1");
  EXPECT_TRUE(bus.allow_lcm_ttl);
  EXPECT_EQ(bus.lab_key.file, std::filesystem::path("/x/lab.key"));
  EXPECT_TRUE(bus.lab_key.insecure);
  EXPECT_EQ(bus.test_clock_offset_us, 2.5e6);
  EXPECT_EQ(bus.test_clock_drift_ppm, -50);
}

TEST(BusOptions, TheRangesAreChecked) {
  for (const auto& [name, value] :
       std::vector<std::pair<std::string, std::string>>{{"--test-clock-drift", "1000.5"},
                                                        {"--test-clock-drift", "-5000"},
                                                        {"--test-clock-offset", "2e12"}}) {
    BusOptions bus;
    Options o("test", "[options]");
    AddBusOptions(o, &bus, BusRole::kLabProcess);
    const std::string why = ErrorOf([&] { o.Parse({name, value}); });
    EXPECT_NE(why.find(name + ": '" + value + "'"), std::string::npos) << why;
  }
}

TEST(BusOptions, TheRunnerHasNoTestClock) {
  BusOptions bus;
  Options o("test", "[options]");
  AddBusOptions(o, &bus, BusRole::kRunner);
  EXPECT_NE(ErrorOf([&] {
              o.Parse({"--test-clock-offset", "1"});
            }).find("--test-clock-offset"),
            std::string::npos);
  EXPECT_EQ(o.Help().find("test-clock"), std::string::npos);
  EXPECT_NE(o.Help().find("--lab-key FILE"), std::string::npos);
}

// `out` with the program's own name ("slb-lab: error: ...") taken off.
std::string Message(const slb::testing::CommandResult& r, const std::string& program) {
  EXPECT_EQ(r.out.rfind(program + ": error: ", 0), 0u) << r.out;
  return r.out.substr(std::min(r.out.size(), program.size() + 2));
}

TEST(BusOptionsProcesses, BothProcessesRefuseAnOutOfRangeClockDriftAlike) {
  const auto lab = slb::testing::RunCommand(kApps + "slb-lab/slb-lab --test-clock-drift 5000");
  const auto ctl = slb::testing::RunCommand(kApps + "slb-controller/slb-controller --test-clock-drift 5000");
  EXPECT_EQ(lab.exit_code, 2) << lab.out;
  EXPECT_EQ(ctl.exit_code, 2) << ctl.out;
  const std::string m = Message(lab, "slb-lab");
  EXPECT_NE(m.find("--test-clock-drift: '5000'"), std::string::npos) << m;
  EXPECT_NE(m.find("-1000 .. 1000"), std::string::npos) << m;
  EXPECT_EQ(Message(ctl, "slb-controller"), m);
}

TEST(BusOptionsProcesses, AllThreeRefuseAGroupReadableKeyAlikeBeforeTheirStartUpLine) {
  testutil::TempDir dir;
  const std::string key = dir.File("lab.key");
  WriteNewLabKey(key);
  ASSERT_EQ(chmod(key.c_str(), 0640), 0);
  const std::string db = dir.File("study.db");
  ASSERT_EQ(slb::testing::RunCommand(kApps + "slb/slb participant add --db " + db +
                                     " --id P01 --height 1.7 --mass 70")
                .exit_code,
            0);
  const auto lab = slb::testing::RunCommand(kApps + "slb-lab/slb-lab --session --lab-key " + key);
  const auto ctl =
      slb::testing::RunCommand(kApps + "slb-controller/slb-controller --session --lab-key " + key);
  const auto run = slb::testing::RunCommand(kApps + "slb/slb session run --db " + db +
                                            " --participant P01 --lab lcm --lab-key " + key + " </dev/null");
  EXPECT_EQ(lab.exit_code, 2) << lab.out;
  EXPECT_EQ(ctl.exit_code, 2) << ctl.out;
  EXPECT_EQ(run.exit_code, 2) << run.out;
  const std::string m = Message(lab, "slb-lab");
  EXPECT_NE(m.find("'" + key + "' has mode 0640"), std::string::npos) << m;
  EXPECT_EQ(m.find("slb-lab ("), std::string::npos) << "the start-up line was printed: " << m;
  EXPECT_EQ(Message(ctl, "slb-controller"), m);
  EXPECT_EQ(Message(run, "slb session"), m);
}

}  // namespace
}  // namespace slb::comm
