// protocols/lcm/README.md cannot drift from the code: its channel table equals the one in
// lib/comm/channels.h row for row, every channel constant of channels.h has a row, and every type
// named has its .lcm file (and every .lcm file is used by a channel).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/test_files.h"
#include "comm/channels.h"

namespace {

const std::filesystem::path kProtocols = SLB_TEST_PROTOCOLS_DIR;
const std::filesystem::path kChannelsHeader = kProtocols.parent_path() / "lib" / "comm" / "channels.h";

using slb::testutil::ReadBytes;

std::string Trim(std::string s) {
  const auto not_space = [](char c) { return c != ' ' && c != '`'; };
  while (!s.empty() && !not_space(s.front())) s.erase(0, 1);
  while (!s.empty() && !not_space(s.back())) s.pop_back();
  return s;
}

// The trimmed cells of the table rows "| SLB_... | ... |" of `text`, each line read after `prefix`.
std::vector<std::vector<std::string>> Rows(const std::string& text, const std::string& prefix) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(prefix + "|", 0) != 0) continue;
    std::stringstream cells_text(line.substr(prefix.size() + 1));
    std::vector<std::string> cells;
    for (std::string cell; std::getline(cells_text, cell, '|');) cells.push_back(Trim(cell));
    while (!cells.empty() && cells.back().empty()) cells.pop_back();
    if (!cells.empty() && cells[0].rfind("SLB_", 0) == 0) rows.push_back(cells);
  }
  return rows;
}

TEST(LcmReadmeTest, TableEqualsChannelsHeader) {
  const auto header = Rows(ReadBytes(kChannelsHeader), "// ");
  const auto readme = Rows(ReadBytes(kProtocols / "lcm" / "README.md"), "");
  ASSERT_GE(header.size(), 9u) << kChannelsHeader;
  ASSERT_EQ(readme.size(), header.size());
  for (std::size_t i = 0; i < header.size(); ++i) EXPECT_EQ(readme[i], header[i]) << "row " << i;
}

TEST(LcmReadmeTest, EveryChannelConstantHasARowAndEveryTypeItsFile) {
  const auto readme = Rows(ReadBytes(kProtocols / "lcm" / "README.md"), "");
  std::set<std::string> channels, types;
  for (const auto& row : readme) {
    ASSERT_GE(row.size(), 4u);
    channels.insert(row[0]);
    types.insert(row[1]);
  }
  for (const char* c : {slb::comm::kMocapChannel, slb::comm::kForcePlateChannel, slb::comm::kTreadmillStatusChannel,
                        slb::comm::kTreadmillCommandChannel, slb::comm::kButtonChannel, slb::comm::kArmStatusChannel,
                        slb::comm::kArmCommandChannel, slb::comm::kControllerStatusChannel, slb::comm::kTrialEventChannel,
                        slb::comm::kClockChannel}) {
    EXPECT_EQ(channels.count(c), 1u) << c << " has no row in protocols/lcm/README.md";
  }
  // Every `inline constexpr const char* k...Channel` of channels.h is among those listed above.
  const std::string header = ReadBytes(kChannelsHeader);
  std::size_t constants = 0;
  for (std::size_t at = header.find("Channel = \""); at != std::string::npos; at = header.find("Channel = \"", at + 1)) ++constants;
  EXPECT_EQ(constants, 10u) << "a channel was added to channels.h: add it to this test and to the README";
  std::set<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(kProtocols / "lcm")) {
    if (e.path().extension() == ".lcm") files.insert(e.path().stem().string());
  }
  EXPECT_EQ(types, files) << "types in the table vs .lcm files";
}

}  // namespace
