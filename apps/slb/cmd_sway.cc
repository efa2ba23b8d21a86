// `slb sway`: posturographic sway measures of a planar trajectory, from two columns of a CSV/TSV
// file or from the CoP of a stored trial's force plates. Maths and conventions:
// analysis/posturography/sway.h (also printed with the results).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "analysis/io/csv.h"
#include "analysis/posturography/plate_cop.h"
#include "analysis/posturography/sway.h"
#include "analysis/posturography/sway_json.h"
#include "analysis/posturography/sway_table.h"
#include "command.h"
#include "common/error.h"
#include "common/options.h"
#include "store/database.h"

namespace slb::cli {
namespace {

void PrintText(const nlohmann::json& j) {
  const nlohmann::json& u = j["units"];
  const std::string len = u["length"], area = u["area"], vel = u["velocity"];
  std::printf("samples            %d at %.6g Hz\n", j["n"].get<int>(), j["fs_hz"].get<double>());
  std::printf("path length        %.6g %s\n", j["path_length"].get<double>(), len.c_str());
  std::printf("mean velocity      %.6g %s\n", j["mean_velocity"].get<double>(), vel.c_str());
  std::printf("95%% pred. ellipse  %.6g %s\n", j["area_95_prediction"].get<double>(), area.c_str());
  std::printf("mean frequency     %.6g Hz\n", j["mean_frequency_hz"].get<double>());
  std::printf("rms x, y           %.6g, %.6g %s\n", j["rms"][0].get<double>(), j["rms"][1].get<double>(),
              len.c_str());
  std::printf("range x, y         %.6g, %.6g %s\n", j["range"][0].get<double>(), j["range"][1].get<double>(),
              len.c_str());
  std::printf("\nconventions: %s\n", j["conventions"].get<std::string>().c_str());
}

int RunSway(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  std::string x_col, y_col, db_path;
  std::optional<double> fs_hz, from_s, to_s;
  std::optional<std::int64_t> trial;
  bool json = false;
  Options o(
      "slb sway",
      "FILE --x COL --y COL --fs HZ [--json]\n       slb sway --db FILE --trial ID [--from S] [--to S] "
      "[--json]",
      "Posturographic sway (path length, mean velocity, 95% prediction-ellipse area, mean frequency,\n"
      "rms, range) of two columns of a delimited file (headers may carry units: COPx[cm]; tab, comma or\n"
      "semicolon as the header uses, any extension) in the file's unit, or of a stored trial's centre\n"
      "of pressure (force plates, unfiltered, world frame, m).");
  o.Positional("FILE", &files, "delimited text file (tab, comma or semicolon)", 0, 1)
      .Value("x", &x_col, "COL", "column of x (by header name)")
      .Value("y", &y_col, "COL", "column of y")
      .Value("fs", &fs_hz, "HZ", "sampling rate of the file, Hz")
      .Range(1e-6, 1e7)
      .Value("db", &db_path, "FILE", "study database")
      .Value("trial", &trial, "ID", "trial id in the database")
      .Range(1, 1e15)
      .Value("from", &from_s, "S", "window start, s from the trial start (default: the first sample)")
      .Value("to", &to_s, "S", "window end (exclusive), s from the trial start (default: the last sample)")
      .Flag("json", &json, "print JSON");
  if (!o.Parse(args)) return 0;
  const std::string file = files.empty() ? "" : files[0];
  nlohmann::json out;
  if (o.Given("db") || trial) {
    if (!file.empty() || o.Given("x") || o.Given("y") || fs_hz)
      throw Error("--db/--trial measure a stored trial: FILE, --x, --y and --fs are for files");
    if (!o.Given("db") || !trial) throw Error("a stored trial needs both --db FILE and --trial ID");
    analysis::TimeWindow window;
    window.from_s = from_s;
    window.to_s = to_s;
    store::OpenOptions read_only;
    read_only.read_only = true;
    store::Database db(db_path, read_only);
    const analysis::CopSeries cop = analysis::ReadTrialCop(&db, *trial, window);
    const analysis::SwayMetrics m = analysis::ComputeSway(cop.x_m, cop.y_m, cop.fs_hz);
    out = analysis::SwayJson(m, cop.fs_hz, "m",
                             {{"db", db_path},
                              {"trial", *trial},
                              {"signal",
                               "CoP of the force plates (model::CombinedCop, plates under 20 N left "
                               "out), unfiltered, world frame x, y"},
                              {"plates", cop.plates},
                              {"dropped_unloaded_edge_samples", cop.dropped_unloaded},
                              {"dropped_incomplete_samples", cop.dropped_incomplete}});
  } else {
    if (from_s || to_s) throw Error("--from/--to apply to a stored trial (--db, --trial)");
    if (file.empty()) throw Error("missing the FILE argument, or --db and --trial (see --help)");
    if (!o.Given("x") || !o.Given("y")) throw Error("--x COL and --y COL (column names) are required");
    if (!fs_hz) throw Error("--fs (sampling rate, Hz) is required");
    const analysis::CsvTable table = analysis::CsvTable::Read(file);
    const analysis::SwayColumns cols = analysis::ReadSwayColumns(table, x_col, y_col);
    const analysis::SwayMetrics m = analysis::ComputeSway(cols.x, cols.y, *fs_hz);
    out = analysis::SwayJson(m, *fs_hz, cols.unit,
                             {{"file", file}, {"x", cols.x_header}, {"y", cols.y_header}});
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    PrintText(out);
  }
  return 0;
}

const Registrar registrar({"sway", "posturographic sway measures of a CoP trajectory (file or stored trial)",
                           RunSway});

}  // namespace
}  // namespace slb::cli
