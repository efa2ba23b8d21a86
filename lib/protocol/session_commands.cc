#include "protocol/session_commands.h"

#include "store/digests.h"

#include <cstdio>

#include "common/data_file.h"
#include "common/error.h"
#include "common/realtime.h"
#include "common/text.h"
#include "lab/executors.h"
#include "protocol/progress.h"
#include "protocol/protocol.h"
#include "protocol/terminal_console.h"
#include "store/database.h"
#include "store/digests.h"
#include "store/file_lock.h"
#include "store/recorder.h"

namespace slb::protocol {
namespace {

std::filesystem::path DefaultProtocol() { return ProtocolsDir() / "balance_study.toml"; }

// One session per participant at a time: the database is free between trials (another writer may
// add participants or run another participant's session meanwhile), so this lock, held for the
// whole run, keeps a second session of the same participant from offering the same trials.
// "<db>.lock.<participant id in hex>" (any id makes a file name), left in place like the writer lock.
store::FileLock LockParticipant(const std::string& db_path, const std::string& participant) {
  std::string hex;
  for (const unsigned char c : participant) {
    static const char kDigits[] = "0123456789abcdef";
    hex += kDigits[c >> 4];
    hex += kDigits[c & 15];
  }
  const std::string path = store::LockPathFor(db_path) + "." + hex;
  store::FileLock lock = store::FileLock::TryAcquire(path);
  if (!lock.held()) {
    const std::string holder = store::LockHolder(path);
    throw Error(db_path + ": participant '" + participant +
                "' already has a session running on this database (" +
                (holder.empty() ? "its lock " + path + " is held" : holder) +
                "): one session per participant at a time; quit that one (q at its prompt) to go on here");
  }
  return lock;
}

void RequireDatabaseFile(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw Error(path + ": no such database (create it and add participants with `slb participant add`)");
  }
}

}  // namespace

RunSummary RunSession(const SessionRunRequest& r, const std::function<void(const std::string&)>& on_start) {
  const std::filesystem::path protocol_path = r.protocol_path.empty() ? DefaultProtocol() : r.protocol_path;
  // Everything that can be refused is checked before the database is opened for writing.
  if (r.yes && r.lab == lab::LabKind::kLcm) {
    throw Error(
        "--yes is refused with --lab lcm: the lab's processes drive a real belt and real arms, and a real "
        "lab "
        "is never unattended (each trial starts with the experimenter's Enter at the prompt); --yes is for "
        "the "
        "virtual lab (--lab sim)");
  }
  RequirePrintable(r.participant, "--participant");
  const Protocol protocol = LoadProtocol(protocol_path);
  RequireDatabaseFile(r.db_path);
  {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database check(r.db_path, ro);
    if (!check.GetParticipant(r.participant)) {
      throw Error(r.db_path + ": no participant '" + r.participant + "' (add it with `slb participant add`)");
    }
    ReadProgress(&check, r.participant, protocol);  // the stored trials fit the protocol
  }
  const std::unique_ptr<lab::TrialExecutor> executor =
      lab::MakeExecutor(lab::ExecutorRequest{r.lab, r.fast, r.seed, r.lcm_url, r.allow_lcm_ttl, r.lab_key});
  // The lab must answer before the first prompt (and before the database is opened for writing).
  if (const std::string missing = executor->Preflight(nullptr); !missing.empty()) {
    throw Error("--lab " + std::string(lab::LabKindName(r.lab)) + ": " + missing);
  }

  // Ctrl-C, SIGTERM and SIGHUP are handled for the whole run (session_runner.h says how); from
  // here on no signal can end the process with the session open.
  InstallStopHandlers();
  const store::FileLock participant_lock = LockParticipant(r.db_path, r.participant);
  store::Database db(r.db_path);
  store::Recorder recorder(&db);
  // Said before the console takes the terminal (the fixed screen), so it stays on the normal screen.
  if (on_start) {
    on_start(r.db_path + ": protocol " + protocol.name + " (" + protocol_path.string() + "), participant " +
             r.participant + ", lab " + executor->backend());
  }
  TerminalConsole console(protocol, !r.yes, StopFlag(), 0, stdout, r.line_mode);
  console.SetTitle("participant " + r.participant + ", lab " + executor->backend());
  RunnerOptions options;
  options.real_time = !r.fast;
  options.seed = static_cast<std::int64_t>(r.seed);
  options.abort = StopFlag();
  options.terminate = TerminateFlag();
  options.release_lock_between_trials = true;  // slb participant add works while the session waits
  SessionRunner runner(&db, &recorder, executor.get(), &console, options);
  const RunSummary s = runner.Run(protocol, r.participant);
  recorder.Close();
  return s;
}

std::string SummaryLine(const RunSummary& s) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "session %lld: %d trial(s) run, %d completed, %d faulted, %d aborted, %d skipped, %d redone; "
                "%d recovered as incomplete; %d remaining%s",
                static_cast<long long>(s.session_id), s.trials_run, s.completed, s.faults, s.aborted, s.skipped,
                s.redos, s.recovered, s.remaining,
                s.terminated ? " (ended by a signal, session closed; run the same command to resume)"
                : s.quit     ? " (quit; run the same command to resume)"
                             : "");
  return line;
}

int ExitCode(const RunSummary& s) {
  if (s.terminated) return 128 + (s.stop_signal > 0 ? s.stop_signal : 15);
  return (s.remaining == 0 || s.quit) ? 0 : 1;
}

SessionStatusReport SessionStatus(const SessionStatusRequest& r) {
  RequirePrintable(r.participant, "--participant");
  RequireDatabaseFile(r.db_path);
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(r.db_path, ro);
  if (!db.GetParticipant(r.participant)) throw Error(r.db_path + ": no participant '" + r.participant + "'");
  std::optional<Protocol> protocol;
  if (!r.protocol_path.empty()) {
    protocol = LoadProtocol(r.protocol_path);
  } else {
    const auto sessions = db.ListSessions(r.participant);
    if (!sessions.empty()) {
      const auto& last = sessions.back();
      protocol = ParseProtocol(last.info.protocol_toml, r.db_path + " (protocol of session " + std::to_string(last.id) + ")");
    } else {
      protocol = LoadProtocol(DefaultProtocol());
    }
  }
  const auto progress = ReadProgress(&db, r.participant, *protocol);
  SessionStatusReport out;
  out.participant = r.participant;
  out.protocol = protocol->name;
  out.completed = progress.completed;
  out.skipped = progress.skipped;
  out.incomplete = progress.incomplete;
  out.remaining = progress.remaining;
  for (const auto& t : progress.trials) {
    TrialIndexStatus row;
    row.index = t.plan.index;
    row.task = t.plan.task;
    row.condition = t.plan.condition;
    row.repetition = t.plan.repetition;
    row.attempt = t.max_attempt;
    if (t.latest) {
      row.status = t.latest->status;
      row.stop_reason = t.latest->stop_reason;
      row.duration_s = t.latest->duration_s;
      // Every stream of the attempt against its digest: a status never vouches for damaged data.
      row.not_whole = store::NotWholeText(store::ReadCompleteness(&db, t.latest->id));
      const std::vector<store::StreamProblem> problems = store::VerifyTrial(&db, t.latest->id);
      if (!problems.empty()) {
        row.damaged = problems.front().message;
        ++out.damaged;
      }
    }
    out.trials.push_back(row);
  }
  return out;
}

nlohmann::json SessionStatusReport::ToJson() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const TrialIndexStatus& t : trials) {
    nlohmann::json row{{"index", t.index},
                       {"trial", t.index + 1},
                       {"task", model::TaskName(t.task)},
                       {"condition", model::ConditionName(t.condition)},
                       {"repetition", t.repetition},
                       {"attempt", t.attempt},
                       {"status", t.status ? model::TrialStatusName(*t.status) : "pending"},
                       {"stop_reason", nullptr},
                       {"duration_s", nullptr}};
    if (t.stop_reason) row["stop_reason"] = model::StopReasonName(*t.stop_reason);
    if (t.duration_s) row["duration_s"] = *t.duration_s;
    row["not_whole"] = t.not_whole.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.not_whole);
    row["damaged"] = t.damaged.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.damaged);
    rows.push_back(std::move(row));
  }
  return nlohmann::json{{"participant", participant},
                        {"protocol", protocol},
                        {"total", trials.size()},
                        {"completed", completed},
                        {"skipped", skipped},
                        {"incomplete", incomplete},
                        {"remaining", remaining},
                        {"damaged", damaged},
                        {"trials", rows}};
}

std::string SessionStatusText(const SessionStatusReport& s) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof(line), "participant %s, protocol %s: %d of %zu completed, %d skipped, %d incomplete, %d remaining\n",
                s.participant.c_str(), s.protocol.c_str(), s.completed, s.trials.size(), s.skipped, s.incomplete,
                s.remaining);
  out += line;
  std::snprintf(line, sizeof(line), "%5s %-12s %-7s %4s %7s %-11s %-15s %s\n", "trial", "task", "cond", "rep",
                "attempt", "status", "stop_reason", "duration_s");
  out += line;
  for (const TrialIndexStatus& t : s.trials) {
    const std::string reason = t.stop_reason ? std::string(model::StopReasonName(*t.stop_reason)) : "-";
    const std::string status = t.status ? std::string(model::TrialStatusName(*t.status)) : "pending";
    std::string duration = "-";
    if (t.duration_s) {
      char text[32];
      std::snprintf(text, sizeof(text), "%.3f", *t.duration_s);
      duration = text;
    }
    std::snprintf(line, sizeof(line), "%5d %-12s %-7s %4d %7d %-11s %-15s %s\n", t.index + 1,
                  std::string(model::TaskName(t.task)).c_str(),
                  std::string(model::ConditionName(t.condition)).c_str(), t.repetition, t.attempt,
                  status.c_str(), reason.c_str(), duration.c_str());
    out += line;
  }
  for (const TrialIndexStatus& t : s.trials) {
    if (!t.not_whole.empty())
      out += "not whole: trial " + std::to_string(t.index + 1) + ": " + t.not_whole + "\n";
  }
  for (const TrialIndexStatus& t : s.trials) {
    if (!t.damaged.empty()) out += "damaged: index " + std::to_string(t.index) + ": " + t.damaged + "\n";
  }
  return out;
}

}  // namespace slb::protocol
