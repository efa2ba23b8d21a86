// `slb participant`: runs the built binary (SLB_CLI_PATH) on temporary databases.
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/store/test_util.h"

namespace {

using slb::store::testing::ReadBytes;
using slb::store::testing::TempDir;
using slb::store::testing::WriteBytes;

struct Result {
  int exit_code{-1};
  std::string out;  // stdout and stderr
};

Result Slb(const std::string& args) {
  const std::string command = std::string(SLB_CLI_PATH) + " participant " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ParticipantCliTest, AddThenListAsTableAndJson) {
  TempDir dir;
  const std::string db = dir.File("study.db");
  EXPECT_EQ(Slb("add --db " + db + " --id P02 --height 1.65 --mass 61.5").exit_code, 0);
  const Result add = Slb("add --db " + db + " --id P01 --height 1.80 --mass 75 --age 29 --sex F");
  EXPECT_EQ(add.exit_code, 0) << add.out;
  const Result table = Slb("list --db " + db);
  EXPECT_EQ(table.exit_code, 0) << table.out;
  EXPECT_LT(table.out.find("P01"), table.out.find("P02")) << table.out;
  EXPECT_NE(table.out.find("2 participants"), std::string::npos) << table.out;
  const Result json = Slb("list --db " + db + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const auto parsed = nlohmann::json::parse(json.out);
  ASSERT_EQ(parsed.size(), 2u);
  EXPECT_EQ(parsed[0]["id"], "P01");
  EXPECT_DOUBLE_EQ(parsed[0]["height_m"].get<double>(), 1.80);
  EXPECT_DOUBLE_EQ(parsed[0]["mass_kg"].get<double>(), 75.0);
  EXPECT_DOUBLE_EQ(parsed[0]["age_y"].get<double>(), 29.0);
  EXPECT_EQ(parsed[0]["sex"], "F");
  EXPECT_TRUE(parsed[1]["age_y"].is_null());
  EXPECT_TRUE(parsed[1]["sex"].is_null());
}

TEST(ParticipantCliTest, BadInputExitsTwoAndLeavesTheDatabaseUnchanged) {
  TempDir dir;
  const std::string db = dir.File("study.db");
  ASSERT_EQ(Slb("add --db " + db + " --id P01 --height 1.70 --mass 60").exit_code, 0);
  ASSERT_EQ(Slb("list --db " + db).exit_code, 0);  // the writer has closed: -wal checkpointed
  const std::string before = ReadBytes(db);
  const std::pair<std::string, std::string> cases[] = {
      {"add --db " + db + " --id P01 --height 1.9 --mass 90", "already exists"},
      {"add --db " + db + " --id P02 --height 180 --mass 70", "height_m"},
      {"add --db " + db + " --id P02 --height 1.8m --mass 70", "not a number"},
      {"add --db " + db + " --id P02 --height 1.8 --mass 7", "mass_kg"},
      {"add --db " + db + " --id P02 --height 1.8 --mass 70 --age -3", "age_y"},
      {"add --db " + db + " --id P02 --height 1.8 --mass 70 --sex female", "sex"},
      {"add --db " + db + " --height 1.8 --mass 70", "missing --id"},
      {"add --db " + db + " --id P02 --height 1.8 --mass 70 --frobnicate 1", "unknown argument"},
      {"add --db " + db + " --id P02 --height", "needs a value"},
      {"remove --db " + db, "unknown sub-command"},
  };
  for (const auto& [args, needle] : cases) {
    const Result r = Slb(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << args << "\n" << r.out;
  }
  EXPECT_EQ(ReadBytes(db), before);
  const Result list = Slb("list --db " + db + " --json");
  EXPECT_EQ(nlohmann::json::parse(list.out).size(), 1u);
}

TEST(ParticipantCliTest, RefusesFilesThatAreNotOurDatabases) {
  TempDir dir;
  const std::string text = dir.File("notes.db");
  WriteBytes(text, "not a database\n");
  const Result r = Slb("add --db " + text + " --id P01 --height 1.7 --mass 60");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("file is not a database"), std::string::npos) << r.out;
  EXPECT_EQ(ReadBytes(text), "not a database\n");
  const Result missing = Slb("list --db " + dir.File("missing.db"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.File("missing.db")));
}

TEST(ParticipantCliTest, Help) {
  const Result help = Slb("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("slb participant add"), std::string::npos);
  EXPECT_EQ(Slb("").exit_code, 2);
  EXPECT_EQ(Slb("add --help").exit_code, 0);
}

}  // namespace
