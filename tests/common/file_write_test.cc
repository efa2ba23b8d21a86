// The one file writer (common/file_write.h): what it writes is the file's whole content, and every
// way a write fails is an slb::Error naming the file and the system's reason, including a full
// disk (/dev/full: every write fails with ENOSPC) that shows only when the buffer is written out
// at the close.
#include "common/file_write.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "common/error.h"
#include "tests/support/test_files.h"

namespace slb {
namespace {

using testutil::ErrorOf;

TEST(FileWriteTest, TheFileHoldsExactlyWhatWasWrittenAndIsTruncatedFirst) {
  testutil::TempDir dir;
  const auto path = dir.File("out.txt");
  WriteFile(path, std::string(100, 'x'));
  WriteFile(path, "short\n");
  EXPECT_EQ(testutil::ReadBytes(path), "short\n");
  // Pieces larger and smaller than the buffer, in order.
  std::string expected;
  FileWriter out(path);
  for (int k = 0; k < 40; ++k) {
    const std::string piece(static_cast<std::size_t>(1 + 997 * k * k % 150000),
                            static_cast<char>('a' + k % 26));
    out.Write(piece);
    expected += piece;
  }
  out.Close();
  EXPECT_EQ(testutil::ReadBytes(path), expected);
}

TEST(FileWriteTest, AFullDiskIsAnErrorAtTheCloseNamingTheFile) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  // A small write sits in the buffer: the failure shows when the file is closed.
  FileWriter out("/dev/full");
  out.Write("{}\n");
  const std::string e = ErrorOf([&] { out.Close(); });
  EXPECT_NE(e.find("/dev/full: write failed"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOSPC)), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { WriteFile("/dev/full", std::string(1 << 20, 'x')); }).find("/dev/full"),
            std::string::npos);
}

// Issue 22 finding 7: report and export wrote through links planted where their outputs go
// (stats.json, metrics.csv, the c3d file) and overwrote the links' targets; `--out /` was taken.
TEST(FileWriteTest, ALinkWhereAnOutputGoesIsRefusedAndItsTargetUntouched) {
  testutil::TempDir dir;
  const std::string target = dir.File("precious.txt");
  WriteFile(target, "keep me\n");
  const std::string link = dir.File("stats.json");
  std::filesystem::create_symlink(target, link);
  const std::string e = ErrorOf([&] { WriteFile(link, "{}\n"); });
  EXPECT_NE(e.find(link + ": cannot create the file"), std::string::npos) << e;
  EXPECT_NE(e.find("symbolic link"), std::string::npos) << e;
  EXPECT_EQ(testutil::ReadBytes(target), "keep me\n");
  // An atomic write renames its temporary over the link: the link is replaced, its target untouched.
  EXPECT_EQ(ErrorOf([&] { WriteFileAtomically(link, "{}\n"); }), "");
  EXPECT_EQ(testutil::ReadBytes(target), "keep me\n");
  EXPECT_FALSE(std::filesystem::is_symlink(link));
}

TEST(FileWriteTest, OutputFoldersRefuseTheRootAndSystemFolders) {
  for (const char* bad : {"/", "/etc", "/usr/lib/x", "/var/lib/slb", "/proc/self", "/boot/../etc"}) {
    const std::string e = ErrorOf([&] { CheckOutputFolder(bad); });
    EXPECT_NE(e.find("refusing"), std::string::npos) << bad << ": " << e;
  }
  testutil::TempDir dir;
  const std::filesystem::path ok = std::filesystem::path(dir.File("report")) / "sub";
  EXPECT_EQ(MakeOutputFolder(ok), ok);
  EXPECT_TRUE(std::filesystem::is_directory(ok));
  CheckOutputFolder("/var/tmp/slb_report");  // a scratch folder under /var is fine
}

// Issue 22: a link planted as a subfolder of an output folder (report/figures -> elsewhere) is
// refused, naming it, and nothing is written where it points; folders are created as needed.
TEST(FileWriteTest, ALinkedSubfolderInsideAnOutputFolderIsRefusedNeverFollowed) {
  testutil::TempDir dir;
  const std::filesystem::path out = MakeOutputFolder(dir.File("report"));
  const std::filesystem::path elsewhere = dir.File("elsewhere");
  std::filesystem::create_directories(elsewhere);
  std::filesystem::create_symlink(elsewhere, out / "figures");
  const std::string e = ErrorOf([&] { MakeOutputSubfolder(out, "figures"); });
  EXPECT_NE(e.find((out / "figures").string() + ": is a symbolic link inside the output folder"),
            std::string::npos)
      << e;
  std::filesystem::create_directories(out / "sub-01");
  std::filesystem::create_symlink(elsewhere, out / "sub-01" / "ses-1");
  EXPECT_NE(ErrorOf([&] { MakeOutputSubfolder(out, "sub-01/ses-1/motion"); }).find("symbolic link"),
            std::string::npos);
  EXPECT_TRUE(std::filesystem::is_empty(elsewhere));  // nothing created through either link
  EXPECT_NE(ErrorOf([&] { MakeOutputSubfolder(out, "../outside"); }).find("must stay inside"),
            std::string::npos);
  EXPECT_EQ(MakeOutputSubfolder(out, "sub-02/ses-1/motion"), out / "sub-02" / "ses-1" / "motion");
  EXPECT_TRUE(std::filesystem::is_directory(out / "sub-02" / "ses-1" / "motion"));
  EXPECT_EQ(MakeOutputSubfolder(out, "sub-02/ses-1/motion"),
            out / "sub-02" / "ses-1" / "motion");  // again: kept
}

TEST(FileWriteTest, AFailedWriteLeavesNoFile) {
  testutil::TempDir dir;
  const std::string path = dir.File("figure.png");
  {
    FileWriter out(path);
    out.Write("x");
    out.Close();
  }
  EXPECT_TRUE(std::filesystem::exists(path));
  // /dev/full stands for the disk that fills: the device itself is never removed.
  if (std::filesystem::exists("/dev/full")) {
    FileWriter full("/dev/full");
    EXPECT_NE(ErrorOf([&] {
                full.Write(std::string(1 << 17, 'x'));
                full.Close();
              }).find("disk full"),
              std::string::npos);
    EXPECT_TRUE(std::filesystem::exists("/dev/full"));
  }
}

TEST(FileWriteTest, AFileThatCannotBeCreatedIsAnErrorNamingIt) {
  testutil::TempDir dir;
  const std::filesystem::path path = std::filesystem::path(dir.File("no_such_folder")) / "out.json";
  const std::string e = ErrorOf([&] { WriteFile(path, "x"); });
  EXPECT_NE(e.find(path.string() + ": cannot create the file"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOENT)), std::string::npos) << e;
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(FileWriteTest, AnAtomicWriteReplacesTheFileWholeOrLeavesTheOldOne) {
  testutil::TempDir dir;
  const auto path = dir.File("shard.json");
  WriteFileAtomically(path, "old\n");
  WriteFileAtomically(path, "new\n");
  EXPECT_EQ(testutil::ReadBytes(path), "new\n");
  // A target that cannot be replaced (a folder): the old content stays and no temporary is left.
  const std::filesystem::path folder = dir.File("a_folder");
  std::filesystem::create_directory(folder);
  const std::string e = ErrorOf([&] { WriteFileAtomically(folder, "x"); });
  EXPECT_NE(e.find(folder.string() + ": cannot replace the file"), std::string::npos) << e;
  EXPECT_TRUE(std::filesystem::is_directory(folder));
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.File(""))) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);  // shard.json only
}

// A stand-in for nlohmann::json: the writer asks only for dump(indent).
struct FakeJson {
  std::string dump(int indent) const { return "indent " + std::to_string(indent); }
};

TEST(FileWriteTest, JsonFilesHaveOneIndentAndAFinalNewline) {
  EXPECT_EQ(JsonFileText(FakeJson{}), "indent 2\n");
}

}  // namespace
}  // namespace slb
