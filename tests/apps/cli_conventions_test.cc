// The command-line conventions of slb, slb-lab and slb-controller, checked on the built binaries
// with stdout and stderr captured apart (tests/apps/README.md).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/lab_key_env.h"
#include "tests/support/test_files.h"

namespace {

// The unauthenticated bus (no lab key: SLB_INSECURE_NO_LAB_KEY=1): what this test measures lies
// behind the MAC (tests/lab/lab_key_safety_test.cc measures the key).
const slb::testing::WithoutLabKey kWithoutLabKey;


const std::string kBin = SLB_BINARY_DIR "/apps";
const std::string kSlb = kBin + "/slb/slb";
const std::string kLab = kBin + "/slb-lab/slb-lab";
const std::string kController = kBin + "/slb-controller/slb-controller";

struct Outcome {
  int exit_code{-1};
  std::string out, err;
};

using slb::testutil::ReadBytes;

using slb::testutil::TempDir;

// Runs `command` (a shell line, stdin from /dev/null) with stdout and stderr in separate files.
Outcome Execute(const std::string& command) {
  TempDir s;
  const std::string out = s.File("out"), err = s.File("err");
  const int status = std::system((command + " </dev/null >" + out + " 2>" + err).c_str());
  Outcome r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadBytes(out);
  r.err = ReadBytes(err);
  return r;
}

std::string LcmUrl() {
  return "udpm://239.255.76.67:" + std::to_string(12000 + static_cast<int>(::getpid() % 1000)) + "?ttl=0";
}

// The commands `slb --help` lists (the first word of each line under "commands:").
std::vector<std::string> SlbCommands() {
  const Outcome help = Execute(kSlb + " --help");
  std::vector<std::string> names;
  std::istringstream lines(help.out);
  bool in_list = false;
  for (std::string line; std::getline(lines, line);) {
    if (line == "commands:") {
      in_list = true;
      continue;
    }
    if (in_list && line.empty()) break;
    if (in_list) {
      std::istringstream words(line);
      std::string name;
      words >> name;
      names.push_back(name);
    }
  }
  return names;
}

TEST(CliConventionsTest, EveryBinaryAnswersVersionOnStdout) {
  for (const std::string& bin : {kSlb, kLab, kController}) {
    const Outcome r = Execute(bin + " --version");
    EXPECT_EQ(r.exit_code, 0) << bin;
    EXPECT_EQ(r.out, std::string(SLB_VERSION_TEXT) + "\n") << bin;
    EXPECT_EQ(r.err, "") << bin;
  }
}

TEST(CliConventionsTest, EverySlbCommandAnswersVersionAndHelp) {
  const std::vector<std::string> commands = SlbCommands();
  ASSERT_GE(commands.size(), 10u);  // participant, session, report, stats, ...
  for (const std::string& c : commands) {
    const Outcome v = Execute(kSlb + " " + c + " --version");
    EXPECT_EQ(v.exit_code, 0) << "slb " << c << " --version: " << v.err;
    EXPECT_EQ(v.out, std::string(SLB_VERSION_TEXT) + "\n") << "slb " << c;
    const Outcome h = Execute(kSlb + " " + c + " --help");
    EXPECT_EQ(h.exit_code, 0) << "slb " << c << " --help";
    EXPECT_EQ(h.out.rfind("usage: slb " + c, 0), 0u) << "slb " << c << " --help starts with:\n" << h.out.substr(0, 80);
    EXPECT_EQ(h.err, "") << "slb " << c;
  }
}

TEST(CliConventionsTest, ErrorsGoToStderrWithNonZeroExit) {
  const std::vector<std::string> bad = {
      kSlb,                                   // no command: usage is an error
      kSlb + " no-such-command",
      kSlb + " session",                      // no sub-command
      kSlb + " participant",
      kSlb + " session run --bogus",
      kSlb + " session run --db x.db",        // --participant missing
      kSlb + " participant add --db x.db --id P01 --height tall --mass 70",
      kLab + " --bogus",
      kLab + " --height 9",
      kController + " --bogus",
      kController + " --horizon 1000",
  };
  for (const std::string& command : bad) {
    const Outcome r = Execute(command);
    EXPECT_NE(r.exit_code, 0) << command;
    EXPECT_EQ(r.out, "") << command << " wrote on stdout";
    EXPECT_FALSE(r.err.empty()) << command << " said nothing on stderr";
  }
  const Outcome unknown = Execute(kLab + " --bogus");
  EXPECT_NE(unknown.err.find("unknown argument '--bogus'"), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("slb-lab --help"), std::string::npos) << unknown.err;
}

TEST(CliConventionsTest, HelpHasOneStyle) {
  for (const std::string& command : {kSlb + " --help", kLab + " --help", kController + " --help"}) {
    const Outcome r = Execute(command);
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_EQ(r.out.rfind("usage: ", 0), 0u) << command;
    EXPECT_NE(r.out.find("\noptions:\n"), std::string::npos) << command;
    EXPECT_NE(r.out.find("--version"), std::string::npos) << command;
    EXPECT_EQ(r.out.find("0000000"), std::string::npos) << command << ": a default printed with float noise";
  }
}

TEST(CliConventionsTest, ProcessesPrintAStartUpLineWithoutCarriageReturns) {
  const std::string url = LcmUrl();
  const Outcome lab = Execute(kLab + " --lcm-url '" + url + "' --duration 0.05");
  ASSERT_EQ(lab.exit_code, 0) << lab.err;
  EXPECT_EQ(lab.out, "");  // no --summary-json: nothing on stdout
  EXPECT_NE(lab.err.find("slb-lab (" SLB_VERSION_TEXT "): one trial"), std::string::npos) << lab.err;
  EXPECT_NE(lab.err.find(url), std::string::npos) << lab.err;
  EXPECT_NE(lab.err.find("listens to SLB_TRIAL_EVENT, SLB_ARM_COMMAND, SLB_TREADMILL_COMMAND"), std::string::npos) << lab.err;
  EXPECT_NE(lab.err.find("publishes SLB_MOCAP"), std::string::npos) << lab.err;
  EXPECT_NE(lab.err.find("INSECURE: no lab key"), std::string::npos) << lab.err;  // run without a key: said
  EXPECT_EQ(lab.err.find('\r'), std::string::npos);

  const Outcome controller = Execute(kController + " --lcm-url '" + url + "' --duration 0.05");
  ASSERT_EQ(controller.exit_code, 0) << controller.err;
  EXPECT_EQ(controller.out, "");
  EXPECT_NE(controller.err.find("slb-controller (" SLB_VERSION_TEXT "): one trial"), std::string::npos) << controller.err;
  EXPECT_NE(controller.err.find("listens to SLB_MOCAP, SLB_ARM_STATUS, SLB_TRIAL_EVENT"), std::string::npos)
      << controller.err;
  EXPECT_NE(controller.err.find("publishes SLB_ARM_COMMAND, SLB_CONTROLLER_STATUS"), std::string::npos)
      << controller.err;
  EXPECT_NE(controller.err.find("INSECURE: no lab key"), std::string::npos) << controller.err;
  EXPECT_EQ(controller.err.find('\r'), std::string::npos);
}

TEST(CliConventionsTest, UnprintableNamesAreRefusedAtInput) {
  TempDir s;
  const std::string db = s.File("study.db");
  // An ANSI escape (red text) and a C1 control in a participant id: refused, shown escaped, no file.
  // (printf in the shell makes the bytes: \033 = ESC, \302\233 = U+009B, the 8-bit CSI)
  for (const std::string& id : {std::string("\"$(printf 'P01\\033[31m')\""), std::string("\"$(printf 'P\\302\\2332J')\"")}) {
    const Outcome r = Execute(kSlb + " participant add --db " + db + " --id " + id + " --height 1.7 --mass 70");
    EXPECT_EQ(r.exit_code, 2) << id;
    EXPECT_NE(r.err.find("--id: 'P"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("\\x"), std::string::npos) << r.err;  // shown escaped
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << "the raw escape reached the terminal";
    EXPECT_FALSE(std::filesystem::exists(db));
  }
  const Outcome ok = Execute(kSlb + " participant add --db " + db + " --id P01 --height 1.7 --mass 70");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const std::string before = ReadBytes(db);
  const Outcome run = Execute(kSlb + " session run --db " + db + " --participant \"$(printf 'P\\033]0;x\\007')\" --fast --yes");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.find('\x1b'), std::string::npos);
  EXPECT_NE(run.err.find("--participant"), std::string::npos) << run.err;
  EXPECT_EQ(ReadBytes(db), before);
}

}  // namespace
