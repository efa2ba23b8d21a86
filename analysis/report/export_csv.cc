// ExportCsv: per-trial time series and a metrics table as CSV (analysis/io CsvWriter).
#include <cmath>
#include <fstream>

#include "analysis/io/csv.h"
#include "analysis/metrics/analysis_store.h"
#include "analysis/report/report.h"
#include "common/error.h"
#include "store/database.h"

namespace slb::analysis {
namespace {

// Empty cell for an invalid (NaN) value: never a made-up number.
std::vector<std::string> Cells(const std::vector<double>& v) {
  std::vector<std::string> out;
  out.reserve(v.size());
  for (double x : v) out.push_back(std::isfinite(x) ? FormatNumber(x) : "");
  return out;
}

void Write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw Error("cannot write " + path.string());
}

}  // namespace

int ExportCsv(const std::string& db_path, const std::filesystem::path& out_dir,
              std::optional<std::int64_t> analysis_id) {
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path, ro);
  const MetricsParams params = analysis_id ? AnalysisParams(&db, *analysis_id) : MetricsParams{};
  const StudyMetrics study = ComputeStudy(&db, params);
  std::filesystem::create_directories(out_dir / "trials");

  std::vector<std::string> participant, task, condition, excluded_com, excluded_cop, file;
  std::vector<double> trial_id, repetition, attempt, com_mean, cop_mean, com_max, cop_max, com_frac, cop_frac, frames;
  for (const TrialRecord& t : study.trials) {
    const TrialSeries& s = t.series;
    const std::string name = "trials/trial_" + std::to_string(t.trial_id) + ".csv";
    CsvWriter w({"t_s", "sup_x_m", "sup_y_m", "com_x_m", "com_y_m", "cop_x_m", "cop_y_m", "com_sup_m", "cop_sup_m",
                 "grf_x_n", "grf_y_n"});
    for (const auto* v : {&s.t_s, &s.sup_x, &s.sup_y, &s.com_x, &s.com_y, &s.cop_x, &s.cop_y, &s.com_sup_m,
                          &s.cop_sup_m, &s.grf_x_n, &s.grf_y_n}) {
      w.AddText(Cells(*v));
    }
    Write(out_dir / name, w.ToString());
    participant.push_back(t.participant);
    task.push_back(t.task);
    condition.push_back(t.condition);
    trial_id.push_back(static_cast<double>(t.trial_id));
    repetition.push_back(t.repetition);
    attempt.push_back(t.attempt);
    com_mean.push_back(s.com_sup_mean_m);
    cop_mean.push_back(s.cop_sup_mean_m);
    com_max.push_back(s.com_sup_max_m);
    cop_max.push_back(s.cop_sup_max_m);
    frames.push_back(s.frames);
    com_frac.push_back(s.frames ? static_cast<double>(s.com_valid) / s.frames : std::nan(""));
    cop_frac.push_back(s.frames ? static_cast<double>(s.cop_valid) / s.frames : std::nan(""));
    excluded_com.push_back(s.com_excluded ? s.com_reason : "");
    excluded_cop.push_back(s.cop_excluded ? s.cop_reason : "");
    file.push_back(name);
  }
  CsvWriter m({"participant", "task", "condition", "repetition", "attempt", "trial_id", "com_sup_mean_m",
               "cop_sup_mean_m", "com_sup_max_m", "cop_sup_max_m", "com_valid_fraction", "cop_valid_fraction", "frames",
               "com_excluded", "cop_excluded", "series_file"});
  m.AddText(participant);
  m.AddText(task);
  m.AddText(condition);
  for (const auto* v : {&repetition, &attempt, &trial_id, &com_mean, &cop_mean, &com_max, &cop_max, &com_frac,
                        &cop_frac, &frames}) {
    m.AddText(Cells(*v));
  }
  m.AddText(excluded_com);
  m.AddText(excluded_cop);
  m.AddText(file);
  Write(out_dir / "metrics.csv", m.ToString());
  return static_cast<int>(study.trials.size());
}

}  // namespace slb::analysis
