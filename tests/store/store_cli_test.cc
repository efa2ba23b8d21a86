// The built `slb` (SLB_CLI_PATH) on the real study of tests/store/data (issue 9 items 7 and 8):
//  - a corrupt copy is refused by every command that reads or writes it (participant add and
//    list, session run and status, report, reanalyze, export), with the path and the read-only
//    recovery, and not a byte of it changes;
//  - a copy on read-only media (a folder nobody may write, checked as user nobody when the tests
//    run as root) can still be listed, its status shown, reported and exported. User nobody runs
//    a copy of slb and its data in a temporary folder, so where the checkout lies does not matter;
//    when nobody cannot enter even the temporary folder, the test skips and says so.
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/store/test_util.h"

namespace {

using slb::store::testing::kNobody;
using slb::store::testing::ReadBytes;
using slb::store::testing::TempDir;
using slb::store::testing::WriteBytes;

const std::string kStudy = std::string(SLB_STORE_DATA_DIR) + "/study_v1.db";
const std::string kProtocol = std::string(SLB_STORE_DATA_DIR) + "/tiny_v1.toml";

struct Result {
  int exit_code{-1};
  std::string out;  // stdout and stderr
};

// What user nobody runs: a copy of `slb` and of the data and protocol folders in a test folder,
// run with SLB_DATA_DIR and SLB_PROTOCOLS_DIR at the copies. The checkout's own build folder may
// lie under a folder nobody cannot enter (a checkout in /root or in a 0700 folder): the test
// arranges what that user can reach instead of failing on where the checkout is.
struct NobodysSlb {
  std::string binary, data_dir, protocols_dir;
};

// Runs `slb args...` (no shell); with `as_nobody`, its copy, as user nobody when this process is
// root.
Result Slb(const std::vector<std::string>& args, const NobodysSlb* as_nobody = nullptr) {
  int fds[2];
  Result r;
  if (::pipe(fds) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    std::string binary = SLB_CLI_PATH;
    if (as_nobody != nullptr) {
      binary = as_nobody->binary;
      ::setenv("SLB_DATA_DIR", as_nobody->data_dir.c_str(), 1);
      ::setenv("SLB_PROTOCOLS_DIR", as_nobody->protocols_dir.c_str(), 1);
      if (::geteuid() == 0 && (::setgid(kNobody) != 0 || ::setuid(kNobody) != 0)) ::_exit(126);
    }
    std::vector<char*> argv{binary.data()};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0) r.out.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Copies slb, data/ and protocols/ into `dir`/nobody (readable and executable by anyone). Empty
// when the copy cannot be run as nobody even so: then `why` says what that user cannot reach.
std::optional<NobodysSlb> CopyForNobody(const TempDir& dir, std::string* why) {
  namespace fs = std::filesystem;
  const fs::path root = dir.File("nobody");
  fs::create_directory(root);
  NobodysSlb copy{(root / "slb").string(), (root / "data").string(), (root / "protocols").string()};
  fs::copy_file(SLB_CLI_PATH, copy.binary);
  fs::copy(std::string(SLB_SOURCE_DIR) + "/data", copy.data_dir, fs::copy_options::recursive);
  fs::copy(std::string(SLB_SOURCE_DIR) + "/protocols", copy.protocols_dir, fs::copy_options::recursive);
  const auto everyone = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
  const auto enter = fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    fs::permissions(e.path(), everyone | (e.is_directory() ? enter : fs::perms::none), fs::perm_options::add);
  }
  fs::permissions(root, everyone | enter, fs::perm_options::add);
  fs::permissions(copy.binary, enter, fs::perm_options::add);
  const Result probe = Slb({"--help"}, &copy);
  if (probe.exit_code == 127 || probe.exit_code == 126) {
    *why = "user nobody cannot run " + copy.binary + " (exit " + std::to_string(probe.exit_code) +
           "): the temporary folder " + fs::temp_directory_path().string() + " is closed to that user";
    return std::nullopt;
  }
  return copy;
}

// Sets the page type byte of the root page of `table` to a value no b-tree page has.
void DamageRootPage(const std::string& path, const char* table) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  const std::string sql =
      std::string("SELECT (SELECT page_size FROM pragma_page_size), rootpage FROM sqlite_schema WHERE name = '") +
      table + "'";
  ASSERT_EQ(sqlite3_prepare_v2(raw, sql.c_str(), -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  const std::int64_t page_size = sqlite3_column_int64(st, 0), root = sqlite3_column_int64(st, 1);
  sqlite3_finalize(st);
  sqlite3_close(raw);
  ASSERT_GT(root, 1);
  std::string bytes = ReadBytes(path);
  bytes[static_cast<std::size_t>((root - 1) * page_size)] = static_cast<char>(0x7f);
  WriteBytes(path, bytes);
}

TEST(StoreCliTest, ACorruptStudyIsRefusedByEveryCommandAndLeftUnchanged) {
  TempDir dir;
  const std::string db = dir.File("study.db");
  std::filesystem::copy_file(kStudy, db);
  DamageRootPage(db, "sessions");
  const std::string bytes = ReadBytes(db);
  const std::vector<std::vector<std::string>> commands = {
      {"participant", "add", "--db", db, "--id", "P09", "--height", "1.7", "--mass", "70"},
      {"participant", "list", "--db", db},
      {"session", "status", "--db", db, "--participant", "P01"},
      {"session", "run", "--db", db, "--participant", "P01", "--protocol", kProtocol, "--fast", "--yes"},
      {"report", "--db", db, "--out", dir.File("report")},
      {"reanalyze", "--db", db},
      {"export", "csv", "--db", db, "--out", dir.File("export")},
  };
  for (const auto& args : commands) {
    const Result r = Slb(args);
    const std::string what = args[0] + " " + args[1];
    EXPECT_NE(r.exit_code, 0) << what << ":\n" << r.out;
    EXPECT_NE(r.out.find(db + ": the database is corrupt"), std::string::npos) << what << ":\n" << r.out;
    EXPECT_NE(r.out.find("sqlite3 -readonly '" + db + "' .dump"), std::string::npos) << what << ":\n" << r.out;
    EXPECT_TRUE(ReadBytes(db) == bytes) << what << " changed the corrupt file";
  }
  EXPECT_FALSE(std::filesystem::exists(db + ".v1.bak"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("report") + "/report.md"));
}

// In `dir`: "media" (the test makes it read-only once the study is in it) and "out", writable by
// anyone (the checks may run as an unprivileged user).
std::pair<std::string, std::string> MediaAndOut(const TempDir& dir) {
  const std::string media = dir.File("media"), out = dir.File("out");
  std::filesystem::create_directory(media);
  std::filesystem::create_directory(out);
  ::chmod(dir.File("").c_str(), 0755);
  ::chmod(out.c_str(), 0777);
  return {media, out};
}

TEST(StoreCliTest, AStudyOnReadOnlyMediaCanBeListedReportedAndExported) {
  TempDir dir;
  const auto [media, out] = MediaAndOut(dir);
  const std::string db = media + "/study.db";
  std::filesystem::copy_file(kStudy, db);
  const std::string bytes = ReadBytes(db);
  ::chmod(db.c_str(), 0444);
  ::chmod(media.c_str(), 0555);
  std::string why;
  const std::optional<NobodysSlb> nobody = CopyForNobody(dir, &why);
  if (!nobody) GTEST_SKIP() << why;

  const Result list = Slb({"participant", "list", "--db", db}, &*nobody);
  EXPECT_EQ(list.exit_code, 0) << list.out;
  EXPECT_NE(list.out.find("P02"), std::string::npos) << list.out;
  const Result status = Slb({"session", "status", "--db", db, "--participant", "P02"}, &*nobody);
  EXPECT_EQ(status.exit_code, 0) << status.out;
  EXPECT_NE(status.out.find("3 of 3 completed"), std::string::npos) << status.out;
  const Result report = Slb({"report", "--db", db, "--out", out + "/report"}, &*nobody);
  EXPECT_EQ(report.exit_code, 0) << report.out;
  EXPECT_NE(report.out.find("report of 5 trials"), std::string::npos) << report.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/report/stats.json"));
  const Result exported = Slb({"export", "csv", "--db", db, "--out", out + "/csv"}, &*nobody);
  EXPECT_EQ(exported.exit_code, 0) << exported.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/csv/metrics.csv"));
  // Writing is refused with the reason.
  const Result add =
      Slb({"participant", "add", "--db", db, "--id", "P09", "--height", "1.7", "--mass", "70"}, &*nobody);
  EXPECT_NE(add.exit_code, 0) << add.out;
  EXPECT_NE(add.out.find("read-only"), std::string::npos) << add.out;

  std::vector<std::string> entries;
  for (const auto& e : std::filesystem::directory_iterator(media)) entries.push_back(e.path().filename().string());
  EXPECT_EQ(entries, std::vector<std::string>{"study.db"});
  EXPECT_TRUE(ReadBytes(db) == bytes);
  ::chmod(media.c_str(), 0755);
}

// A study that has no stored analysis yet, on read-only media: `slb report` cannot store analysis 1,
// so it reports with the default parameters, says so, and leaves the file as it was.
TEST(StoreCliTest, AReportOnReadOnlyMediaWithoutAStoredAnalysisIsWrittenNotStored) {
  TempDir dir;
  const auto [media, out] = MediaAndOut(dir);
  const std::string db = media + "/study.db";
  ASSERT_EQ(Slb({"participant", "add", "--db", db, "--id", "P01", "--height", "1.74", "--mass", "73.7"}).exit_code, 0);
  const Result run = Slb({"session", "run", "--db", db, "--participant", "P01", "--yes", "--fast", "--protocol",
                          std::string(SLB_TEST_PROTOCOLS_DIR) + "/short_demo.toml"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  const std::string bytes = ReadBytes(db);
  ::chmod(db.c_str(), 0444);
  ::chmod(media.c_str(), 0555);
  std::string why;
  const std::optional<NobodysSlb> nobody = CopyForNobody(dir, &why);
  if (!nobody) GTEST_SKIP() << why;
  const Result report = Slb({"report", "--db", db, "--out", out + "/report"}, &*nobody);
  EXPECT_EQ(report.exit_code, 0) << report.out;
  EXPECT_NE(report.out.find("not stored (the database cannot be written"), std::string::npos) << report.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/report/index.html"));
  EXPECT_TRUE(ReadBytes(db) == bytes);
  ::chmod(media.c_str(), 0755);
}

}  // namespace
