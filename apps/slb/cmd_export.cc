// slb export csv|bids|c3d: a study's trials as CSV (analysis/report/report.h ExportCsv), as a
// Motion-BIDS dataset (analysis/export/bids_export.h), or one trial as C3D (analysis/export/c3d_export.h).
#include <cstdio>

#include "analysis/export/bids_export.h"
#include "analysis/export/c3d_export.h"
#include "analysis/metrics/params.h"
#include "analysis/report/report.h"
#include "command.h"
#include "common/options.h"
#include "store/database.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb export csv  --db FILE --out DIR [--analysis ID] [--leave-out-damaged]\n"
    "       slb export bids --db FILE --out DIR [--leave-out-damaged]\n"
    "       slb export c3d  --db FILE --trial ID --out F.c3d\n"
    "  (slb export csv --help, slb export bids --help, slb export c3d --help)\n";

int Csv(const std::vector<std::string>& args) {
  std::string db, out;
  std::optional<long> analysis_id;
  bool leave_out = false;
  Options o("slb export csv", "--db FILE --out DIR [--analysis ID] [--leave-out-damaged]",
            "DIR/metrics.csv: one row per completed trial (participant, task, condition, repetition, duration_s,\n"
            "stop_reason, com_sup_mean_m, cop_sup_mean_m, valid fractions, exclusion reasons, ...).\n"
            "DIR/trials/<participant>_<task>_<condition>_rep<N>.csv: t_s, SUP, CoM, CoP (m), com_sup_m, cop_sup_m,\n"
            "GRF on the body (N) per mocap frame; empty cells where a value is invalid (occluded, unloaded).\n"
            "DIR/participants.csv; DIR/participant_means.csv (wide) and participant_means/<task>_<metric>.csv\n"
            "(participant x condition: slb stats friedman FILE, R friedman.test); DIR/data_dictionary.csv.\n"
            "Rounded to 1 um (m), 1 mN (N), 1 ms (s).");
  o.Value("db", &db, "FILE", "study database").Required()
      .Value("out", &out, "DIR", "output folder").Required()
      .Value("analysis", &analysis_id, "ID", "use the parameters of stored analysis ID").Range(1, 1e15)
      .Flag(kLeaveOutDamagedFlag, &leave_out, kLeaveOutDamagedHelp);
  if (!o.Parse(args)) return 0;
  std::optional<std::int64_t> id;
  if (analysis_id) id = *analysis_id;
  std::vector<std::string> left_out;
  const int n = analysis::ExportCsv(db, out, id,
                                    leave_out ? analysis::DamagedTrials::kLeaveOut : analysis::DamagedTrials::kRefuse,
                                    &left_out);
  for (const std::string& why : left_out) std::printf("left out: %s\n", why.c_str());
  std::printf("exported %d trials to %s%s\n", n, out.c_str(),
              left_out.empty() ? "" : (" (" + std::to_string(left_out.size()) + " damaged trial(s) left out)").c_str());
  return 0;
}

int Bids(const std::vector<std::string>& args) {
  std::string db_path, out;
  bool leave_out = false;
  Options o("slb export bids", "--db FILE --out DIR [--leave-out-damaged]",
            "A Motion-BIDS dataset (BIDS 1.9.0) of every trial with samples: per trial the tracking systems\n"
            "mocap (markers, m), forceplates (F on the plate, N; M about its origin, N.m), arms (joints, deg),\n"
            "treadmill (belt speed, m/s) and button; events.tsv per trial; scans.tsv per session with trial ids,\n"
            "conditions and acquisition times. DIR must be new or empty. Layout: analysis/export/README.md");
  o.Value("db", &db_path, "FILE", "study database").Required().Value("out", &out, "DIR", "dataset folder").Required()
      .Flag(kLeaveOutDamagedFlag, &leave_out, kLeaveOutDamagedHelp);
  if (!o.Parse(args)) return 0;
  store::OpenOptions read_only;
  read_only.read_only = true;
  store::Database db(db_path, read_only);
  const analysis::bids::ExportSummary s =
      analysis::bids::ExportBids(&db, out, analysis::SoftwareVersion(), leave_out);
  for (const std::string& note : s.notes) std::printf("note: %s\n", note.c_str());
  std::printf("exported %d participants, %d sessions, %d trials (%d files) to %s\n", s.participants, s.sessions,
              s.runs, s.files, out.c_str());
  return 0;
}

int C3d(const std::vector<std::string>& args) {
  std::string db_path, out;
  std::int64_t trial = 0;
  Options o("slb export c3d", "--db FILE --trial ID --out F.c3d",
            "One trial as a C3D file (Intel, float, mm): its markers at the mocap rate, its force plates as\n"
            "TYPE-2 plates (F on the plate, N; M about the surface centre, N mm; the corners the import recorded,\n"
            "else a 0.5 m square on the stored origin), its events. Layout: analysis/export/c3d_export.h");
  o.Value("db", &db_path, "FILE", "study database").Required()
      .Value("trial", &trial, "ID", "trial id").Required().Range(1, 1e15)
      .Value("out", &out, "F.c3d", "the C3D file to write (replaced)").Required();
  if (!o.Parse(args)) return 0;
  store::OpenOptions read_only;
  read_only.read_only = true;
  store::Database db(db_path, read_only);
  const analysis::C3dExportSummary s = analysis::ExportTrialC3d(&db, trial, out);
  if (s.samples_outside > 0) std::printf("note: %ld plate samples outside the frames left out\n", s.samples_outside);
  if (s.samples_missing > 0) std::printf("note: %ld plate sample times without a row written as 0\n", s.samples_missing);
  std::printf("exported trial %lld to %s: %d frames at %g Hz, %d points, %d plate(s) (%d samples per frame, %s "
              "corners), %d event(s)\n",
              static_cast<long long>(trial), out.c_str(), s.frames, s.point_rate_hz, s.points, s.plates,
              s.analog_per_frame, s.recorded_corners ? "recorded" : "nominal", s.events);
  return 0;
}

int Run(const std::vector<std::string>& args) {
  return RunSubcommands(args, "export", kUsage, {{"csv", Csv}, {"bids", Bids}, {"c3d", C3d}});
}

const Registrar kRegistrar({"export", "export per-trial time series and metrics as CSV, Motion-BIDS, or one trial as C3D", Run});

}  // namespace
}  // namespace slb::cli
