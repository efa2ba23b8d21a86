// slb reanalyze: recompute the metrics from the raw streams with other parameters and store them as
// a new numbered analysis (analysis/report/report.h Reanalyze).
#include <charconv>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "analysis/metrics/params.h"
#include "analysis/report/report.h"
#include "command.h"
#include "common/error.h"

namespace {

constexpr const char* kUsage =
    "usage: slb reanalyze --db FILE [--cutoff HZ] [--order N] [--pad matlab|scipy] [--min-valid FRACTION]\n"
    "\n"
    "  Recomputes every completed trial's metrics from the raw streams and stores them with their\n"
    "  parameters as a new analysis (earlier analyses are kept); prints the new analysis id.\n"
    "  Defaults: --cutoff 2 --order 1 --pad matlab --min-valid 0.5\n";

double Number(const std::string& option, const std::string& text) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty()) {
    throw slb::Error(option + ": '" + text + "' is not a number");
  }
  return v;
}

int Run(const std::vector<std::string>& args) {
  std::map<std::string, std::string> o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    }
    if (a != "--db" && a != "--cutoff" && a != "--order" && a != "--pad" && a != "--min-valid") {
      throw slb::Error("unknown argument '" + a + "' (slb reanalyze --help)");
    }
    if (o.count(a)) throw slb::Error(a + " given twice");
    if (i + 1 >= args.size()) throw slb::Error(a + " needs a value");
    o[a] = args[++i];
  }
  if (!o.count("--db")) throw slb::Error("missing --db FILE (study database)");
  slb::analysis::MetricsParams params;
  if (o.count("--cutoff")) params.cutoff_hz = Number("--cutoff", o["--cutoff"]);
  if (o.count("--order")) {
    const double n = Number("--order", o["--order"]);
    if (n != static_cast<int>(n)) throw slb::Error("--order: '" + o["--order"] + "' is not an integer");
    params.order = static_cast<int>(n);
  }
  if (o.count("--pad")) params.pad = slb::analysis::ParsePadConvention(o["--pad"]);
  if (o.count("--min-valid")) params.min_valid_fraction = Number("--min-valid", o["--min-valid"]);
  params.Validate();  // before the database is opened
  const std::int64_t id = slb::analysis::Reanalyze(o["--db"], params);
  std::printf("%lld\n", static_cast<long long>(id));
  return 0;
}

const slb::cli::Registrar kRegistrar({"reanalyze", "recompute the metrics and store them as a new analysis", Run});

}  // namespace
