// slb report: the statistics, figures and self-contained HTML report of a study database
// (analysis/report/report.h).
#include <cstdio>

#include "analysis/report/report.h"
#include "command.h"
#include "common/options.h"

namespace slb::cli {
namespace {

int Run(const std::vector<std::string>& args) {
  analysis::ReportRequest request;
  std::string db, out;
  std::optional<long> analysis_id;
  Options o("slb report", "--db FILE --out DIR [--analysis ID] [--leave-out-damaged] [--png-terminal pngcairo|png] [--gnuplot CMD]",
            "Recomputes the metrics from the raw streams of FILE and writes DIR/index.html (self-contained),\n"
            "DIR/report.md, DIR/stats.json and DIR/figures/*.png|svg. Without --analysis: default parameters\n"
            "(2 Hz, order 1, MATLAB padding), stored as analysis 1 when the database has no analysis yet.");
  o.Value("db", &db, "FILE", "study database").Required()
      .Value("out", &out, "DIR", "report folder").Required()
      .Value("analysis", &analysis_id, "ID", "use the parameters of stored analysis ID (see slb reanalyze)").Range(1, 1e15)
      .Value("png-terminal", &request.render.png_terminal, "NAME", "gnuplot PNG terminal")
      .Value("gnuplot", &request.render.gnuplot, "CMD", "command that starts gnuplot")
      .Flag(kLeaveOutDamagedFlag, &request.leave_out_damaged, kLeaveOutDamagedHelp);
  if (!o.Parse(args)) return 0;
  request.db_path = db;
  request.out_dir = out;
  if (analysis_id) request.analysis_id = *analysis_id;
  const analysis::ReportSummary s = analysis::GenerateReport(request);
  for (const auto& note : s.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("report of %d trials, %d figures in %s (%.2f s: metrics %.2f s, statistics/figures/files %.2f s); "
              "analysis %s: %s\n",
              s.trials, s.figures, request.out_dir.c_str(), s.seconds, s.compute_seconds, s.write_seconds,
              s.analysis_id ? std::to_string(*s.analysis_id).c_str() : "-", s.provenance.c_str());
  return 0;
}

const Registrar kRegistrar({"report", "statistics, figures and HTML report of a study database", Run});

}  // namespace
}  // namespace slb::cli
