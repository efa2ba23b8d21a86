// `slb import lcm|c3d ...`: recordings made by other tools into the study database
// (lib/ingest/lcm_import.h, lib/ingest/c3d_import.h).
#include <cstdio>
#include <string>
#include <vector>

#include "analysis/metrics/params.h"
#include "command.h"
#include "comm/lab_key.h"
#include "common/error.h"
#include "common/options.h"
#include "ingest/c3d_import.h"
#include "ingest/lcm_import.h"
#include "model/study.h"
#include "store/database.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb import lcm LOG --db FILE --participant ID [--protocol NAME] [--partial] [--key FILE | --insecure-no-lab-key]\n"
    "       slb import c3d FILE... --db FILE --participant ID --task T --condition C [--map MAP.toml]\n"
    "  (slb import lcm --help, slb import c3d --help)\n";

int RunImportLcm(const std::vector<std::string>& args) {
  std::vector<std::string> logs;
  std::string db_path;
  ingest::LcmImportOptions options;
  comm::LabKeyChoice key;
  std::string key_file;
  Options o(
      "slb import lcm", "LOG --db FILE --participant ID [--protocol NAME] [--partial]",
      "An lcm-logger log of the lab's channels into the study database: one new session, a trial for\n"
      "every trial_start ... treadmill_on ... trial_end of the participant on SLB_TRIAL_EVENT, with every\n"
      "sample channel recorded between treadmill_on and trial_end (the lab's utimes). The participant is\n"
      "created from the log's height and mass if the database lacks it. Messages that do not decode or\n"
      "fail their checks are counted and listed, never stored. With the lab key (--key), a message whose MAC\n"
      "or sequence number fails is counted per channel, listed and left out.");
  o.Positional("LOG", &logs, "the lcm-logger file", 1, 1)
      .Value("db", &db_path, "FILE", "study database")
      .Required()
      .Value("participant", &options.participant, "ID", "whose trials to import")
      .Required()
      .Value("protocol", &options.protocol_name, "NAME", "the session's protocol name")
      .Flag("partial", &options.partial,
            "a damaged or cut log: import the events before the damage (the trial it cuts incomplete) "
            "instead of refusing the log")
      .Value("key", &key_file, "FILE", "the lab key the log was signed with (empty: --lab-key, then $SLB_LAB_KEY)")
      .Value("lab-key", &key_file, "FILE", "the same as --key")
      .Flag("insecure-no-lab-key", &key.insecure, "import a log of an unauthenticated lab (no key; also SLB_INSECURE_NO_LAB_KEY=1)");
  if (!o.Parse(args)) return 0;
  key.file = key_file;
  options.key = comm::ResolveLabKey(key);
  options.software_version = analysis::SoftwareVersion();
  store::Database db(db_path);
  db.RecoverInterruptedTrials();
  const ingest::LcmImportSummary s = ingest::ImportLcmLog(logs[0], &db, options);
  std::printf("%s: %ld events; session %lld: %zu trial(s) of %s%s\n", logs[0].c_str(), s.events,
              static_cast<long long>(s.session_id), s.trial_ids.size(), options.participant.c_str(),
              s.participant_created ? " (participant created from the log)" : "");
  for (const auto& [channel, c] : s.channels)
    std::printf("  %-24s %8ld messages %9ld rows stored %6ld malformed %6ld unauthentic\n", channel.c_str(),
                c.messages, c.stored, c.malformed, c.unauthentic);
  if (s.other_participant_trials > 0)
    std::printf("  %ld trial(s) of other participants left out\n", s.other_participant_trials);
  constexpr std::size_t kShown = 20;  // a flood of bad packets must not flood the terminal
  for (std::size_t i = 0; i < s.problems.size() && i < kShown; ++i)
    std::printf("  problem: %s\n", s.problems[i].c_str());
  if (s.problems.size() > kShown) std::printf("  ... and %zu more problems\n", s.problems.size() - kShown);
  for (const ingest::TrialImport& t : s.trials) {
    std::printf("  trial %lld: %s%s%s\n", static_cast<long long>(t.trial_id),
                std::string(model::TrialStatusName(t.status)).c_str(),
                t.not_whole.empty() ? "" : ", not whole: ", t.not_whole.c_str());
  }
  if (!s.damage.empty()) {  // --partial: what came before the damage is stored; the rest is not read
    std::fprintf(stderr, "slb import lcm: %s is damaged at %s; --partial: the events before it were imported\n",
                 logs[0].c_str(), s.damage.c_str());
  }
  return 0;
}

int RunImportC3d(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  std::string db_path, map_path;
  ingest::C3dImportOptions options;
  Options o(
      "slb import c3d", "FILE... --db FILE --participant ID --task T --condition C [--map MAP.toml] [--partial]",
      "C3D files into the study database, one trial per file in one new session: every point at its own\n"
      "rate (invalid points occluded), every computable force plate per analog sample as the force on\n"
      "the plate and its moment about the surface centre, the events. --map names the marker set's\n"
      "markers (hips, ...) as means of the file's labels and the world axes (example:\n"
      "data/markersets/c3d_map_eb015.toml). The participant must exist (slb participant add). All files\n"
      "are read first: a bad one changes nothing. Details: lib/ingest/c3d_import.h");
  o.Positional("FILE", &files, "C3D files", 1)
      .Value("db", &db_path, "FILE", "study database")
      .Required()
      .Value("participant", &options.participant, "ID", "participant id")
      .Required()
      .Choice("task", &options.task, model::kTasks, model::TaskName, "the files' task")
      .Required()
      .Choice("condition", &options.condition, model::kConditions, model::ConditionName, "the files' condition")
      .Required()
      .Value("map", &map_path, "MAP.toml", "label mapping file")
      .Value("protocol", &options.protocol_name, "NAME", "the session's protocol name")
      .Flag("partial", &options.partial,
            "a file cut short: import the frames present as an incomplete trial instead of refusing it");
  if (!o.Parse(args)) return 0;
  if (!map_path.empty()) options.map = ingest::LoadC3dMap(map_path);
  options.software_version = analysis::SoftwareVersion();
  store::Database db(db_path);
  db.RecoverInterruptedTrials();
  const ingest::C3dImportSummary s = ingest::ImportC3dFiles(files, &db, options);
  std::printf("session %lld: %zu trial(s) of %s\n", static_cast<long long>(s.session_id), s.trials.size(),
              options.participant.c_str());
  for (const ingest::C3dTrialImport& tr : s.trials) {
    std::printf(
        "  trial %lld  %s: %d frames at %g Hz, %ld marker rows (%ld occluded), %d plate(s), %ld plate rows "
        "at %g Hz, %d event(s)%s\n",
        static_cast<long long>(tr.trial_id), tr.file.c_str(), tr.frames, tr.point_rate_hz, tr.marker_rows,
        tr.occluded_rows, tr.plates, tr.plate_rows, tr.analog_rate_hz, tr.events,
        tr.rejected_rows ? (", " + std::to_string(tr.rejected_rows) + " rows refused").c_str() : "");
    for (const std::string& w : tr.warnings) std::printf("    warning: %s\n", w.c_str());
  }
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return RunSubcommands(args, "import", kUsage, {{"lcm", RunImportLcm}, {"c3d", RunImportC3d}});
}

const Registrar registrar(
    {"import", "import recordings of other tools (lcm-logger logs, C3D files) into a study database", Run});

}  // namespace
}  // namespace slb::cli
