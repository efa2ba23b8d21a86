#include "analysis/report/report.h"

#include <chrono>
#include <cmath>
#include <map>

#include "analysis/metrics/analysis_store.h"
#include "analysis/metrics/study_stats.h"
#include "common/error.h"
#include "common/file_write.h"
#include "store/database.h"

namespace slb::analysis {
namespace {

store::OpenOptions ReadOnly() {
  store::OpenOptions o;
  o.read_only = true;
  return o;
}

// Compares the stored per participant x condition means of analysis `id` with `study`.
void CheckStored(store::Database* db, std::int64_t id, const StudyMetrics& study, std::vector<std::string>* notes) {
  int compared = 0, differing = 0;
  for (const store::AnalysisResult& r : db->ReadAnalysisResults(id)) {
    if (!r.participant_id || !r.task || !r.condition || !r.value) continue;
    const std::string metric = r.metric == "com_sup_mean_m" ? kComSup : r.metric == "cop_sup_mean_m" ? kCopSup : "";
    if (metric.empty()) continue;
    ++compared;
    const auto t = study.means.find(*r.task);
    double now = std::nan("");
    if (t != study.means.end() && t->second.count(metric) && t->second.at(metric).count(*r.participant_id) &&
        t->second.at(metric).at(*r.participant_id).count(*r.condition)) {
      now = t->second.at(metric).at(*r.participant_id).at(*r.condition);
    }
    if (!(std::abs(now - *r.value) <= 1e-9 * std::max(1.0, std::abs(*r.value)))) ++differing;
  }
  if (differing > 0) {
    notes->push_back("warning: " + std::to_string(differing) + " of " + std::to_string(compared) +
                     " stored per-participant means of analysis " + std::to_string(id) +
                     " differ from the recomputation (raw data changed since the analysis?); the report shows the "
                     "recomputed values");
  }
}

DamagedTrials Damaged(const ReportRequest& request) {
  return request.leave_out_damaged ? DamagedTrials::kLeaveOut : DamagedTrials::kRefuse;
}

}  // namespace

ReportSummary GenerateReport(const ReportRequest& request) {
  CheckOutputFolder(request.out_dir);  // `/` and system folders refused before any work
  const auto start = std::chrono::steady_clock::now();
  ReportSummary summary;
  summary.database = std::filesystem::path(request.db_path).filename().string();
  StudyMetrics study;
  {
    std::unique_ptr<store::Database> db = std::make_unique<store::Database>(request.db_path, ReadOnly());
    const std::vector<AnalysisInfo> analyses = ListAnalyses(db.get());
    if (request.analysis_id) {
      const MetricsParams params = AnalysisParams(db.get(), *request.analysis_id);
      study = ComputeStudy(db.get(), params, Damaged(request));
      summary.analysis_id = *request.analysis_id;
      summary.provenance = "parameters of stored analysis " + std::to_string(*request.analysis_id) + " (created " +
                           GetAnalysis(db.get(), *request.analysis_id).created_utc + ")";
      CheckStored(db.get(), *request.analysis_id, study, &summary.notes);
    } else {
      const MetricsParams defaults;
      study = ComputeStudy(db.get(), defaults, Damaged(request));
      if (analyses.empty() && !study.damaged.empty()) {
        // Never an analysis stored into a database that fails its digests.
        summary.provenance = "default parameters; not stored (" + std::to_string(study.damaged.size()) +
                             " trial(s) of the database do not verify)";
      } else if (analyses.empty()) {
        db.reset();  // reopen read-write to store the first analysis
        try {
          store::Database rw(request.db_path);
          summary.analysis_id = StoreAnalysis(&rw, study);
          summary.stored_new = true;
          summary.provenance = "default parameters; stored as analysis " + std::to_string(*summary.analysis_id) +
                               " (the database had none)";
        } catch (const Error& e) {
          // Read-only media or permissions: the report is still computed and written; nothing stored.
          summary.provenance = "default parameters; not stored (the database cannot be written: " +
                               std::string(e.what()) + ")";
          summary.notes.push_back("analysis not stored: " + std::string(e.what()));
        }
      } else {
        const std::string wanted = defaults.ToJson().dump();
        for (const AnalysisInfo& a : analyses) {
          try {
            if (MetricsParams::FromJson(nlohmann::json::parse(a.params_json), "").ToJson().dump() == wanted) {
              summary.analysis_id = a.id;
            }
          } catch (const std::exception&) {
            // an analysis with unreadable parameters is simply not a match
          }
        }
        summary.provenance = summary.analysis_id
                                 ? "default parameters, as stored analysis " + std::to_string(*summary.analysis_id)
                                 : "default parameters; not stored (the database already has " +
                                       std::to_string(analyses.size()) +
                                       " analyses; use slb reanalyze to store one, or --analysis ID)";
      }
    }
  }
  const auto computed = std::chrono::steady_clock::now();
  summary.compute_seconds = std::chrono::duration<double>(computed - start).count();
  summary.trials = static_cast<int>(study.trials.size());
  summary.notes.insert(summary.notes.end(), study.notes.begin(), study.notes.end());
  const nlohmann::json stats = StatsJson(study, summary.analysis_id);
  std::vector<std::string> gnuplot;
  summary.figures = WriteReport(study, stats, summary, request.out_dir, request.render, &gnuplot);
  summary.notes.insert(summary.notes.end(), gnuplot.begin(), gnuplot.end());
  const auto end = std::chrono::steady_clock::now();
  summary.seconds = std::chrono::duration<double>(end - start).count();
  summary.write_seconds = std::chrono::duration<double>(end - computed).count();
  return summary;
}

std::int64_t Reanalyze(const std::string& db_path, const MetricsParams& params) {
  params.Validate();
  if (!std::filesystem::is_regular_file(db_path)) throw Error(db_path + ": no such database file");
  store::Database db(db_path);
  return StoreAnalysis(&db, ComputeStudy(&db, params));
}

}  // namespace slb::analysis
