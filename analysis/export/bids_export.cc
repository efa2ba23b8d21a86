#include "analysis/export/bids_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <optional>
#include <set>

#include "analysis/export/motion_table.h"
#include "analysis/export/trial_tables.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/text.h"
#include "model/study.h"
#include "store/digests.h"
#include "store/sample_io.h"

namespace slb::analysis::bids {
namespace {

namespace fs = std::filesystem;

constexpr const char* kBidsVersion = "1.9.0";

// Text for a TSV cell: tabs and line breaks become spaces, empty becomes n/a.
std::string Text(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return out.empty() ? "n/a" : out;
}

std::string TaskLabel(model::Task task) { return BidsLabel(std::string(model::TaskName(task)), "task"); }

std::string ConditionLabel(model::Condition condition) { return Lower(std::string(model::ConditionName(condition))); }

std::string TaskDescription(model::Task t) {
  if (t == model::Task::kFrontalBow)
    return "frontal bow: standing at the front of the treadmill, right index finger on a button, while the "
           "belt "
           "moves backward; ends at the time limit, a foot lift or the button's release";
  if (t == model::Task::kLateralBow)
    return "lateral bow: rotated 90 degrees left, feet in line, button to the right, while the belt moves "
           "backward; ends at the time limit, a foot lift or the button's release";
  return std::string(model::TaskName(t));
}

// "2026-12-13T08:00:00.123Z" -> microseconds since the epoch; nullopt when it does not parse.
std::optional<std::int64_t> ParseUtcUs(const std::string& text) {
  std::tm tm{};
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, consumed = 0;
  double second = 0.0;
  if (std::sscanf(text.c_str(), "%d-%d-%dT%d:%d:%lf%n", &year, &month, &day, &hour, &minute, &second,
                  &consumed) != 6)
    return std::nullopt;
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = 0;
  const std::time_t t = ::timegm(&tm);
  return static_cast<std::int64_t>(t) * 1'000'000 + static_cast<std::int64_t>(std::llround(second * 1e6));
}

// BIDS datetime: YYYY-MM-DDThh:mm:ss.000000 (UTC).
std::string FormatUtc(std::int64_t us) {
  std::int64_t secs = us / 1'000'000, frac = us % 1'000'000;
  if (frac < 0) {
    frac += 1'000'000;
    --secs;
  }
  const std::time_t t = static_cast<std::time_t>(secs);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06lld", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<long long>(frac));
  return buf;
}

std::string SexLevel(const std::optional<std::string>& sex) {
  if (!sex) return "n/a";
  if (*sex == "F") return "F";
  if (*sex == "M") return "M";
  return "O";  // stored "X"
}

void EnsureEmptyFolder(const fs::path& out) {
  CheckOutputFolder(out);  // `/` and system folders refused
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) throw Error(out.string() + ": exists and is not a folder");
    if (!fs::is_empty(out, ec))
      throw Error(out.string() + ": folder is not empty; a BIDS export writes into a new or empty folder");
  }
  fs::create_directories(out, ec);
  if (ec) throw Error(out.string() + ": cannot create folder: " + ec.message());
}

nlohmann::json ParticipantsSidecar() {
  return {
      {"participant_id", {{"Description", "BIDS label: the stored participant id, letters and digits only"}}},
      {"source_id", {{"Description", "participant id in the slbalance database"}}},
      {"age", {{"Description", "age"}, {"Units", "year"}}},
      {"sex",
       {{"Description", "sex as recorded"}, {"Levels", {{"F", "female"}, {"M", "male"}, {"O", "other"}}}}},
      {"height", {{"Description", "body height"}, {"Units", "m"}}},
      {"weight", {{"Description", "body mass"}, {"Units", "kg"}}}};
}

// The condition's levels for the scans sidecar: each word of the vocabulary with its sentence.
nlohmann::json ConditionLevels() {
  nlohmann::json levels = nlohmann::json::object();
  for (const model::Condition c : model::kConditions) {
    levels[std::string(model::ConditionName(c))] = model::ConditionDescription(c);
  }
  return levels;
}

nlohmann::json ScansSidecar() {
  return {
      {"filename", {{"Description", "the recording, relative to the session folder"}}},
      {"acq_time", {{"Description", "UTC time of the file's first sample"}}},
      {"trial_id", {{"Description", "trials.id in the slbalance database"}}},
      {"task", {{"Description", "task of the protocol"}}},
      {"condition",
       {{"Description", "experimental condition"},
        {"Levels", ConditionLevels()}}},
      {"repetition", {{"Description", "repetition of the task and condition in the protocol, 1-based"}}},
      {"attempt", {{"Description", "attempt of this repetition: 1, then +1 for every redo"}}},
      {"status", {{"Description", "trial status (completed, incomplete, aborted)"}}},
      {"stop_reason",
       {{"Description", "why the trial ended (timeout, button_release, foot_lift, operator_abort, fault)"}}}};
}

struct EventRow {
  double onset_s;
  std::string duration, trial_type, value;
};

// A participant's visits: the sessions (oldest first) of one protocol that follow each other
// within 12 h of the previous one's end (its start when it was never ended), so a quit and its
// resume, or a crash and its recovery, are one visit; another protocol or a later day is another.
std::vector<std::vector<store::Session>> Visits(const std::vector<store::Session>& sessions) {
  constexpr std::int64_t kSameVisitUs = 12LL * 3600 * 1000000;
  std::vector<std::vector<store::Session>> visits;
  std::optional<std::int64_t> last_end_us;
  for (const store::Session& s : sessions) {
    const std::optional<std::int64_t> start_us = ParseUtcUs(s.started_utc);
    const bool same = !visits.empty() && visits.back().back().info.protocol_name == s.info.protocol_name &&
                      start_us && last_end_us && *start_us - *last_end_us <= kSameVisitUs;
    if (!same) visits.emplace_back();
    visits.back().push_back(s);
    const std::optional<std::int64_t> end_us = s.ended_utc ? ParseUtcUs(*s.ended_utc) : std::nullopt;
    last_end_us = end_us ? end_us : start_us;
  }
  return visits;
}

}  // namespace

std::string BidsLabel(const std::string& id, const std::string& what) {
  std::string label;
  for (const unsigned char c : id)
    if (std::isalnum(c)) label.push_back(static_cast<char>(c));
  if (label.empty()) throw Error(what + " '" + id + "' has no letters or digits for a BIDS label");
  return label;
}

ExportSummary ExportBids(store::Database* db, const fs::path& out_dir, const std::string& software_version,
                         bool leave_out_damaged) {
  EnsureEmptyFolder(out_dir);
  ExportSummary summary;
  const std::vector<store::Participant> participants = db->ListParticipants();
  std::map<std::string, std::string> label_owner;
  for (const store::Participant& p : participants) {
    const std::string label = BidsLabel(p.id, "participant id");
    const auto [it, fresh] = label_owner.emplace(label, p.id);
    if (!fresh)
      throw Error(db->path() + ": participants '" + it->second + "' and '" + p.id + "' both map to sub-" +
                  label);
  }

  const auto write_json = [&](const fs::path& path, const nlohmann::json& j) {
    WriteJsonFile(path, j);
    ++summary.files;
  };
  const auto write_tsv = [&](const fs::path& path, const std::vector<std::string>& header,
                             const std::vector<std::vector<std::string>>& rows) {
    WriteTsv(path, header, rows);
    ++summary.files;
  };

  write_json(out_dir / "dataset_description.json",
             {{"Name", "slbalance study " + fs::path(db->path()).filename().string()},
              {"BIDSVersion", kBidsVersion},
              {"DatasetType", "raw"},
              {"GeneratedBy",
               {{{"Name", "slbalance"},
                 {"Version", software_version},
                 {"Description",
                  "slb export bids from the study database " + fs::path(db->path()).filename().string()}}}}});
  {
    WriteFile(
        out_dir / "README",
        "Balance-augmentation study exported by slbalance (slb export bids) from the study database " +
            fs::path(db->path()).filename().string() +
            ".\n\n"
            "One session (ses-1, ses-2, ...) per visit of a participant: the sessions of one protocol that "
            "follow each other within 12 h, a quit and its resume included. Superseded attempts (a trial "
            "redone) are left out; the attempt that replaced them is the run.\n\n"
            "Per trial (run) up to five tracking systems: mocap (marker positions, m), forceplates (force "
            "on the plate and moment about its origin, N and N.m), arms (Gen3 joint angles, deg), "
            "treadmill (belt speed, m/s) and button (held = 1). World frame: x forward, y left, z up "
            "(ALS), origin on the belt surface. The acq entity is the experimental condition (honly, "
            "nocomp, comp); scans.tsv lists trial ids, repetitions, attempts, status and stop reasons. "
            "Missing samples are n/a.\n");
    ++summary.files;
  }
  std::vector<std::vector<std::string>> participant_rows;
  for (const store::Participant& p : participants) {
    participant_rows.push_back({"sub-" + BidsLabel(p.id, "participant id"), Text(p.id),
                                p.age_y ? Cell(*p.age_y) : "n/a", SexLevel(p.sex), Cell(p.height_m),
                                Cell(p.mass_kg)});
  }
  write_tsv(out_dir / "participants.tsv", {"participant_id", "source_id", "age", "sex", "height", "weight"},
            participant_rows);
  write_json(out_dir / "participants.json", ParticipantsSidecar());
  summary.participants = static_cast<int>(participants.size());

  for (const store::Participant& p : participants) {
    const std::string sub = "sub-" + BidsLabel(p.id, "participant id");
    const std::vector<std::vector<store::Session>> visits = Visits(db->ListSessions(p.id));
    for (std::size_t v = 0; v < visits.size(); ++v) {
      const std::string ses = "ses-" + std::to_string(v + 1);
      const fs::path ses_dir = out_dir / sub / ses;
      std::vector<std::vector<std::string>> scans;
      std::map<std::pair<model::Task, model::Condition>, int> runs;  // (task, condition) -> last run
      for (const store::Session& session : visits[v]) {
        const std::vector<store::Event> events = db->ListEvents(session.id);
        for (const store::Trial& trial : db->ListTrials(session.id)) {
          if (trial.status == model::TrialStatus::kSkipped) continue;
          if (trial.status == model::TrialStatus::kSuperseded) {
            summary.notes.push_back("trial " + std::to_string(trial.id) +
                                    ": superseded by a redo, not exported");
            continue;
          }
          const std::int64_t id = trial.id;
          int incomplete_plates = 0, incomplete_arms = 0;
          std::vector<MotionTable> tables;
          try {
            tables.push_back(MocapTable(store::ReadMocapFrames(db, id)));
            tables.push_back(ForcePlateTable(store::ReadForcePlate(db, id), &incomplete_plates));
            tables.push_back(ArmTable(store::ReadArmStatus(db, id), &incomplete_arms));
            tables.push_back(TreadmillTable(store::ReadTreadmill(db, id)));
            tables.push_back(ButtonTable(store::ReadButton(db, id)));
          } catch (const store::DigestMismatch& e) {
            if (!leave_out_damaged) throw;
            summary.notes.push_back("trial " + std::to_string(id) + ": left out, its data do not verify: " + e.what());
            continue;
          }
          const bool any =
              std::any_of(tables.begin(), tables.end(), [](const MotionTable& t) { return !t.empty(); });
          if (!any) {
            summary.notes.push_back("trial " + std::to_string(id) + ": no samples, not exported");
            continue;
          }
          if (incomplete_plates > 0)
            summary.notes.push_back("trial " + std::to_string(id) + ": " + std::to_string(incomplete_plates) +
                                    " force-plate sample times without every plate left out");
          if (incomplete_arms > 0)
            summary.notes.push_back("trial " + std::to_string(id) + ": " + std::to_string(incomplete_arms) +
                                    " arm sample times without every arm left out");
          const std::string task = TaskLabel(trial.spec.task), acq = ConditionLabel(trial.spec.condition);
          const int run = ++runs[{trial.spec.task, trial.spec.condition}];
          const std::string prefix = sub + "_" + ses + "_task-" + task;
          const std::string suffix = "_acq-" + acq + "_run-" + std::to_string(run);
          const fs::path motion_dir =
              MakeOutputSubfolder(out_dir, fs::path(sub) / ses / "motion");  // no link followed
          const std::optional<std::int64_t> started_us = ParseUtcUs(trial.started_utc);
          const std::int64_t start_utime =
              trial.spec.start_utime.value_or(tables[0].empty() ? 0 : tables[0].utime.front());
          for (const MotionTable& t : tables) {
            if (t.empty()) continue;
            const std::string stem = prefix + "_tracksys-" + t.tracksys + suffix;
            WriteMotionTable(t, motion_dir / stem, std::string(model::TaskName(trial.spec.task)),
                             TaskDescription(trial.spec.task));
            summary.files += 3;
            const std::string acq_time =
                started_us ? FormatUtc(*started_us + (t.utime.front() - start_utime)) : std::string("n/a");
            scans.push_back(
                {"motion/" + stem + "_motion.tsv", acq_time, std::to_string(id),
                 std::string(model::TaskName(trial.spec.task)),
                 std::string(model::ConditionName(trial.spec.condition)),
                 std::to_string(trial.spec.repetition), std::to_string(trial.spec.attempt),
                 std::string(model::TrialStatusName(trial.status)),
                 trial.stop_reason ? std::string(model::StopReasonName(*trial.stop_reason)) : "n/a"});
          }
          // Events, relative to the first mocap sample (or the trial start without mocap).
          const std::int64_t ref = tables[0].empty() ? start_utime : tables[0].utime.front();
          std::vector<EventRow> rows;
          if (trial.spec.start_utime)
            rows.push_back(
                {1e-6 * static_cast<double>(*trial.spec.start_utime - ref),
                 trial.duration_s ? Cell(*trial.duration_s) : "n/a", "trial",
                 std::string(model::TrialStatusName(trial.status)) +
                     (trial.stop_reason ? " " + std::string(model::StopReasonName(*trial.stop_reason))
                                        : "")});
          for (const store::Event& e : events) {
            if (e.trial_id != id) continue;
            rows.push_back({1e-6 * static_cast<double>(e.utime - ref), "0", Text(e.kind), Text(e.detail)});
          }
          std::stable_sort(rows.begin(), rows.end(),
                           [](const EventRow& a, const EventRow& b) { return a.onset_s < b.onset_s; });
          std::vector<std::vector<std::string>> cells;
          for (const EventRow& r : rows)
            cells.push_back({Cell(r.onset_s), r.duration, r.trial_type, r.value});
          write_tsv(motion_dir / (prefix + "_tracksys-mocap" + suffix + "_events.tsv"),
                    {"onset", "duration", "trial_type", "value"}, cells);
          ++summary.runs;
        }
      }
      if (scans.empty()) continue;
      ++summary.sessions;
      write_tsv(ses_dir / (sub + "_" + ses + "_scans.tsv"),
                {"filename", "acq_time", "trial_id", "task", "condition", "repetition", "attempt", "status",
                 "stop_reason"},
                scans);
      write_json(ses_dir / (sub + "_" + ses + "_scans.json"), ScansSidecar());
    }
  }
  return summary;
}

}  // namespace slb::analysis::bids
