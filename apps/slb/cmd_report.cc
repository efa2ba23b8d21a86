// slb report: the statistics, figures and self-contained HTML report of a study database
// (analysis/report/report.h).
#include <charconv>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "analysis/report/report.h"
#include "command.h"
#include "common/error.h"

namespace {

constexpr const char* kUsage =
    "usage: slb report --db FILE --out DIR [--analysis ID] [--png-terminal pngcairo|png] [--gnuplot CMD]\n"
    "\n"
    "  Recomputes the metrics from the raw streams of FILE and writes DIR/index.html (self-contained),\n"
    "  DIR/report.md, DIR/stats.json and DIR/figures/*.png|svg.\n"
    "  --analysis ID  use the parameters of stored analysis ID (see slb reanalyze)\n"
    "  without it     default parameters (2 Hz, order 1, MATLAB padding); stored as analysis 1 when the\n"
    "                 database has no analysis yet\n"
    "  --gnuplot CMD  command that starts gnuplot (default: gnuplot)\n";

int Run(const std::vector<std::string>& args) {
  std::map<std::string, std::string> o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (a != "--db" && a != "--out" && a != "--analysis" && a != "--png-terminal" && a != "--gnuplot") {
      throw slb::Error("unknown argument '" + a + "' (slb report --help)");
    }
    if (o.count(a)) throw slb::Error(a + " given twice");
    if (i + 1 >= args.size()) throw slb::Error(a + " needs a value");
    o[a] = args[++i];
  }
  if (!o.count("--db")) throw slb::Error("missing --db FILE (study database)");
  if (!o.count("--out")) throw slb::Error("missing --out DIR (report folder)");
  slb::analysis::ReportRequest request;
  request.db_path = o["--db"];
  request.out_dir = o["--out"];
  if (o.count("--png-terminal")) request.render.png_terminal = o["--png-terminal"];
  if (o.count("--gnuplot")) request.render.gnuplot = o["--gnuplot"];
  if (o.count("--analysis")) {
    const std::string& text = o["--analysis"];
    std::int64_t id = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
    if (ec != std::errc() || ptr != text.data() + text.size() || id <= 0) {
      throw slb::Error("--analysis: '" + text + "' is not an analysis id (a positive integer)");
    }
    request.analysis_id = id;
  }
  const slb::analysis::ReportSummary s = slb::analysis::GenerateReport(request);
  for (const auto& note : s.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
  std::printf("report of %d trials, %d figures in %s (%.2f s: metrics %.2f s, statistics/figures/files %.2f s); "
              "analysis %s: %s\n",
              s.trials, s.figures, request.out_dir.c_str(), s.seconds, s.compute_seconds, s.write_seconds,
              s.analysis_id ? std::to_string(*s.analysis_id).c_str() : "-", s.provenance.c_str());
  return 0;
}

const slb::cli::Registrar kRegistrar({"report", "statistics, figures and HTML report of a study database", Run});

}  // namespace
