#include "store/completeness.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "store/database.h"
#include "store/database_access.h"
#include "store/sqlite.h"

namespace slb::store {
namespace {

constexpr const char* kSelectStreams =
    "SELECT stream, expected, arrived, stored, gaps, longest_gap_ms, duplicates, refused_malformed, "
    "refused_implausible, refused_foreign, missing FROM stream_completeness WHERE trial_id = ?";
constexpr const char* kSelectSenders =
    "SELECT stream, sender, address, messages FROM stream_senders WHERE trial_id = ? ORDER BY stream, "
    "messages DESC";

std::string Hex(uint64_t id) {
  char s[17];
  std::snprintf(s, sizeof s, "%016" PRIx64, id);
  return s;
}

Stream StreamOf(Database* db, int64_t trial_id, const std::string& table) {
  for (std::size_t k = 0; k < kNumStreams; ++k) {
    if (table == StreamTable(static_cast<Stream>(k))) return static_cast<Stream>(k);
  }
  throw Error(db->path() + ": trial " + std::to_string(trial_id) + ": stream_completeness.stream '" + table +
              "' is not a stream's table");
}

}  // namespace

std::vector<StreamCompleteness> ReadCompleteness(Database* db, int64_t trial_id) {
  std::vector<StreamCompleteness> out;
  if (db->schema_version() < 4) return out;  // a file older than the counts, read as it is
  {
    Statement& s = DatabaseAccess::Prepared(db, kSelectStreams);
    ScopedReset reset(&s);
    s.Bind(1, trial_id);
    while (s.Step()) {
      StreamCompleteness c;
      c.stream = StreamOf(db, trial_id, s.ColumnText(0));
      c.expected = s.ColumnInt64(1);
      c.arrived = s.ColumnInt64(2);
      c.stored = s.ColumnInt64(3);
      c.gaps = s.ColumnInt64(4);
      c.longest_gap_ms = s.ColumnDouble(5);
      c.duplicates = s.ColumnInt64(6);
      c.refused_malformed = s.ColumnInt64(7);
      c.refused_implausible = s.ColumnInt64(8);
      c.refused_foreign = s.ColumnInt64(9);
      c.missing = s.ColumnText(10);
      out.push_back(std::move(c));
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.stream < b.stream; });
  Statement& s = DatabaseAccess::Prepared(db, kSelectSenders);
  ScopedReset reset(&s);
  s.Bind(1, trial_id);
  while (s.Step()) {
    const Stream stream = StreamOf(db, trial_id, s.ColumnText(0));
    const std::string hex = s.ColumnText(1);
    SenderCount sc;
    sc.sender_id = hex.empty() ? 0 : std::strtoull(hex.c_str(), nullptr, 16);
    sc.address = s.ColumnText(2);
    sc.messages = s.ColumnInt64(3);
    for (StreamCompleteness& c : out) {
      if (c.stream == stream) c.senders.push_back(sc);
    }
  }
  return out;
}

std::string NotWholeText(const std::vector<StreamCompleteness>& streams) {
  std::string text;
  for (const StreamCompleteness& c : streams) {
    if (!c.missing.empty())
      text += (text.empty() ? "" : "; ") + std::string(StreamTable(c.stream)) + ": " + c.missing;
  }
  return text;
}

void WriteCompleteness(Connection* db, int64_t trial_id, const std::vector<StreamCompleteness>& streams) {
  Statement row(
      db,
      "INSERT INTO stream_completeness(trial_id, stream, expected, arrived, stored, gaps, longest_gap_ms, "
      "duplicates, refused_malformed, refused_implausible, refused_foreign, senders, missing) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  Statement sender(
      db, "INSERT INTO stream_senders(trial_id, stream, sender, address, messages) VALUES (?, ?, ?, ?, ?)");
  for (const StreamCompleteness& c : streams) {
    row.Bind(1, trial_id);
    row.Bind(2, StreamTable(c.stream));
    row.Bind(3, c.expected);
    row.Bind(4, c.arrived);
    row.Bind(5, c.stored);
    row.Bind(6, c.gaps);
    row.Bind(7, std::isfinite(c.longest_gap_ms) ? c.longest_gap_ms : 0.0);
    row.Bind(8, c.duplicates);
    row.Bind(9, c.refused_malformed);
    row.Bind(10, c.refused_implausible);
    row.Bind(11, c.refused_foreign);
    row.Bind(12, static_cast<int64_t>(c.senders.size()));
    row.Bind(13, c.missing);
    row.Run();
    for (const SenderCount& sc : c.senders) {
      sender.Bind(1, trial_id);
      sender.Bind(2, StreamTable(c.stream));
      sender.Bind(3, sc.sender_id == 0 ? std::string() : Hex(sc.sender_id));
      sender.Bind(4, sc.address);
      sender.Bind(5, sc.messages);
      sender.Run();
    }
  }
}

}  // namespace slb::store
