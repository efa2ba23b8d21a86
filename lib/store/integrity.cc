#include "store/integrity.h"

#include <filesystem>

#include "common/error.h"
#include "store/database.h"
#include "store/database_access.h"
#include "store/schema.h"
#include "store/sqlite.h"

namespace slb::store {
namespace {

OpenOptions Examine() {
  OpenOptions o;
  o.read_only = true;
  o.verify = false;  // examined here, trial by trial
  return o;
}

// Every trial id of the file, by plain SQL (not through a session: a damaged sessions table must
// not hide trials).
std::vector<int64_t> AllTrials(Database* db) {
  std::vector<int64_t> ids;
  Statement s(DatabaseAccess::ConnectionOf(db), "SELECT id FROM trials ORDER BY id");
  while (s.Step()) ids.push_back(s.ColumnInt64(0));
  return ids;
}

bool Running(Database* db, int64_t trial_id) {
  Statement s(DatabaseAccess::ConnectionOf(db), "SELECT status = 'running' FROM trials WHERE id = ?");
  s.Bind(1, trial_id);
  return s.Step() && s.ColumnInt64(0) != 0;
}

constexpr const char* kSampleTables[] = {"mocap_samples",      "force_plate_samples", "treadmill_samples",
                                         "button_samples",     "arm_status_samples",  "arm_command_samples",
                                         "controller_samples"};

}  // namespace

bool StoreVerification::whole() const {
  return damaged.empty() && (!full || (integrity_check.size() == 1 && integrity_check[0] == "ok"));
}

StoreVerification VerifyStore(const std::string& path, bool full) {
  Database db(path, Examine());
  StoreVerification out;
  out.path = path;
  out.schema_version = db.schema_version();
  out.full = full;
  for (const int64_t id : AllTrials(&db)) {
    ++out.trials;
    if (db.schema_version() < 3 || Running(&db, id)) {
      ++out.unverifiable;
      continue;
    }
    std::vector<StreamProblem> problems = VerifyTrial(&db, id);
    if (problems.empty()) {
      ++out.verified;
    } else {
      out.damaged.push_back(DamagedTrial{id, std::move(problems)});
    }
  }
  if (full) {
    try {
      Statement check(DatabaseAccess::ConnectionOf(&db), "PRAGMA integrity_check");
      while (check.Step()) out.integrity_check.push_back(check.ColumnText(0));
    } catch (const SqliteError& e) {
      out.integrity_check.push_back(std::string("integrity_check stopped: ") + e.what());
    }
  }
  return out;
}

StoreRecovery RecoverStore(const std::string& from, const std::string& to) {
  std::error_code ec;
  if (std::filesystem::exists(to, ec)) throw Error(to + ": exists; recover writes a new file only");
  StoreRecovery out;
  out.from = from;
  out.to = to;
  std::vector<int64_t> candidates;
  int bad_version = 0;
  {
    Database bad(from, Examine());
    bad_version = bad.schema_version();
    if (bad.schema_version() < 3) {
      throw Error(from + ": schema version " + std::to_string(bad.schema_version()) +
                  " has no stream digests to recover by (open it read-write once to migrate it, or copy it)");
    }
    for (const int64_t id : AllTrials(&bad)) {
      if (Running(&bad, id)) {
        out.left.push_back(DamagedTrial{id, {StreamProblem{Stream::kMocap, "running: no digest to verify it by"}}});
        continue;
      }
      std::vector<StreamProblem> problems = VerifyTrial(&bad, id);
      if (problems.empty()) {
        candidates.push_back(id);
      } else {
        out.left.push_back(DamagedTrial{id, std::move(problems)});
      }
    }
  }
  Database fresh(to);
  Connection* db = DatabaseAccess::ConnectionOf(&fresh);
  {
    Statement attach(db, "ATTACH DATABASE ? AS bad");
    attach.Bind(1, from);
    attach.Run();
  }
  auto count = [&](const char* sql) {
    Statement s(db, sql);
    return s.Step() ? static_cast<int>(s.ColumnInt64(0)) : 0;
  };
  {
    Transaction tx(db);
    db->Exec("INSERT INTO main.participants SELECT * FROM bad.participants", "copy participants");
    db->Exec("INSERT INTO main.sessions SELECT * FROM bad.sessions", "copy sessions");
    db->Exec("INSERT INTO main.markers SELECT * FROM bad.markers", "copy markers");
    db->Exec("INSERT INTO main.events SELECT * FROM bad.events WHERE trial_id IS NULL", "copy session events");
    tx.Commit();
  }
  for (const int64_t id : candidates) {
    Transaction tx(db);
    auto copy = [&](const std::string& sql) {
      Statement s(db, sql);
      s.Bind(1, id);
      s.Run();
    };
    copy("INSERT INTO main.trials SELECT * FROM bad.trials WHERE id = ?");
    for (const char* table : kSampleTables) {
      copy(std::string("INSERT INTO main.") + table + " SELECT * FROM bad." + table +
           " WHERE trial_id = ? ORDER BY utime, rowid");
    }
    copy("INSERT INTO main.events SELECT * FROM bad.events WHERE trial_id = ?");
    copy("INSERT INTO main.stream_digests SELECT * FROM bad.stream_digests WHERE trial_id = ?");
    if (bad_version >= 4) {  // the counts at the source (completeness.h), with the trial
      copy("INSERT INTO main.stream_completeness SELECT * FROM bad.stream_completeness WHERE trial_id = ?");
      copy("INSERT INTO main.stream_senders SELECT * FROM bad.stream_senders WHERE trial_id = ?");
    }
    tx.Commit();
    std::vector<StreamProblem> again = VerifyTrial(&fresh, id);
    if (again.empty()) {
      out.copied.push_back(id);
    } else {
      out.left.push_back(DamagedTrial{id, std::move(again)});  // kept in the new file, listed (not expected)
    }
  }
  db->Exec("DETACH DATABASE bad", "detach the damaged file");
  out.participants = count("SELECT count(*) FROM participants");
  out.sessions = count("SELECT count(*) FROM sessions");
  out.events = count("SELECT count(*) FROM events");
  return out;
}

}  // namespace slb::store
