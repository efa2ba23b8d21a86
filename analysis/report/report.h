// The automated report of a study database (`slb report`), the re-analysis (`slb reanalyze`) and
// the CSV export (`slb export csv`). Outputs of WriteReport in `out_dir`:
//   stats.json   statistics per task and metric (analysis/metrics/study_stats.h), metres;
//   figures/     <name>.png and <name>.svg of every figure (analysis/figures/study_figures.h);
//   report.md    tables and captions, images linked from figures/;
//   index.html   self-contained: the same content with every image embedded as a base64 PNG data
//                URI (no external src or href).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/figures/figure.h"
#include "analysis/metrics/params.h"
#include "analysis/metrics/study.h"

namespace slb::analysis {

struct ReportRequest {
  std::string db_path;
  std::filesystem::path out_dir;
  std::optional<std::int64_t> analysis_id;  // reuse this analysis's parameters
  RenderOptions render;
  /// A trial whose data do not verify (store/digests.h) is left out and listed instead of failing
  /// the report; nothing is then stored in the database.
  bool leave_out_damaged{false};
};

struct ReportSummary {
  std::optional<std::int64_t> analysis_id;  // the analysis the report shows (null: computed, not stored)
  bool stored_new{false};                   // a new analysis was stored by this run
  std::string provenance;                   // one sentence: where the parameters came from
  std::string database;                     // the database's file name, as the page names it
  int trials{0};
  int figures{0};
  double seconds{0.0};                      // wall time of GenerateReport
  double compute_seconds{0.0};              // of which: metrics from the raw streams (+ storing)
  double write_seconds{0.0};                // of which: statistics, figures (gnuplot), report files
  std::vector<std::string> notes;
};

/// `slb report`: with analysis_id, recomputes with that analysis's stored parameters (and checks the
/// stored per-participant means against the recomputation); without, computes with the default
/// parameters and, when the database has no analysis yet, stores the run as analysis 1 (opening it
/// read-write); when analyses exist it cites the latest one whose parameters are the defaults, or
/// says the run was not stored. Throws slb::Error for a missing or foreign database, an unknown id.
ReportSummary GenerateReport(const ReportRequest& request);

/// Writes stats.json, figures/, report.md and index.html for `study` into `out_dir`; returns the
/// number of figures. What gnuplot said (warnings) goes to `messages` as "gnuplot: ..." lines.
int WriteReport(const StudyMetrics& study, const nlohmann::json& stats, const ReportSummary& summary,
                const std::filesystem::path& out_dir, const RenderOptions& render,
                std::vector<std::string>* messages = nullptr);

/// `slb reanalyze`: recomputes from the raw streams with `params` and stores a new analysis;
/// returns its id. Earlier analyses are kept.
std::int64_t Reanalyze(const std::string& db_path, const MetricsParams& params);

/// `slb export csv`: metrics.csv (one row per completed trial, with duration_s and stop_reason),
/// trials/<participant>_<task>_<condition>_rep<N>.csv (t, SUP, CoM, CoP, distances, GRF per mocap
/// frame; empty cells where a value is invalid), participants.csv, participant_means.csv (wide:
/// participant x task_metric_condition), participant_means/<task>_<metric>.csv (participant x
/// condition, for `slb stats` and R) and data_dictionary.csv (file, column, unit, description);
/// numbers rounded to 1 µm, 1 mN, 1 ms (export_csv.cc). Uses the parameters of `analysis_id` when
/// given, else the defaults. Returns the number of trials written.
/// With DamagedTrials::kLeaveOut a trial whose data do not verify is left out, its reason added to
/// `left_out` (when given); with kRefuse the export stops there, removes what it wrote, and throws.
int ExportCsv(const std::string& db_path, const std::filesystem::path& out_dir,
              std::optional<std::int64_t> analysis_id, DamagedTrials damaged = DamagedTrials::kRefuse,
              std::vector<std::string>* left_out = nullptr);

/// RFC 4648 base64 of `bytes`.
std::string Base64(const std::string& bytes);

}  // namespace slb::analysis
