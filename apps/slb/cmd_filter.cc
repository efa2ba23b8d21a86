// `slb filter`: zero-phase Butterworth low-pass of every numeric column of a CSV (paper section
// III: order 1, 2 Hz at 100 Hz). Prints the CSV with every number at full (round-trip) precision.
// Conventions: analysis/filter/README.md.
#include <algorithm>
#include <iostream>

#include "analysis/filter/butterworth.h"
#include "analysis/io/csv.h"
#include "analysis/report/csv_stats.h"
#include "command.h"
#include "common/options.h"

namespace slb::cli {
namespace {

int RunFilter(const std::vector<std::string>& args) {
  double fs_hz = 0.0, cutoff_hz = 0.0;
  int order = 1;
  analysis::PadConvention pad_convention = analysis::PadConvention::kMatlab;
  std::string keep_list;
  std::vector<std::string> files;
  Options o("slb filter", "FILE --fs HZ --cutoff HZ [--order N] [--pad matlab|scipy] [--keep A,B,...]",
            "Zero-phase (forward-backward) Butterworth low-pass of every numeric column of a CSV; text columns\n"
            "and --keep columns are copied. Prints CSV (numbers at full, round-trip precision).");
  o.Positional("FILE", &files, "CSV file", 1, 1)
      .Value("fs", &fs_hz, "HZ", "sampling rate, Hz").Required().Range(1e-6, 1e9)
      .Value("cutoff", &cutoff_hz, "HZ", "cutoff (-3 dB of one pass), Hz, below fs/2").Required().Range(1e-9, 1e9)
      .Value("order", &order, "N", "Butterworth order").Range(1, 10)
      .Choice("pad", &pad_convention, analysis::kPadConventions, analysis::PadConventionName,
              "edge handling: matlab = odd reflection of 3*order samples; scipy = 3*(order+1)")
      .Value("keep", &keep_list, "A,B,...", "numeric columns copied unfiltered, e.g. time");
  if (!o.Parse(args)) return 0;
  const std::string& file = files.at(0);
  std::vector<std::string> keep;
  if (o.Given("keep")) keep = analysis::SplitColumnList(keep_list, "--keep");
  const analysis::TransferFunction tf = analysis::ButterworthLowPass(order, cutoff_hz, fs_hz);
  const analysis::CsvTable t = analysis::CsvTable::Read(file);
  for (const auto& k : keep) t.ColumnIndex(k);  // unknown names are errors
  t.RequireRows(analysis::FiltFiltPadLength(tf, pad_convention) + 1,
                std::string("zero-phase filtering with ") + analysis::PadConventionName(pad_convention) + " padding");
  analysis::DelimitedWriter out(t.names());
  std::string copied;
  for (int c = 0; c < t.num_columns(); ++c) {
    const bool kept = std::find(keep.begin(), keep.end(), t.names()[c]) != keep.end();
    // Label columns are copied; a column that looks numeric but is not fails in Numeric().
    if (kept || t.ColumnKind(c) == analysis::CsvTable::Kind::kLabels) {
      copied += (copied.empty() ? "" : ", ") + t.names()[c];
      std::vector<std::string> cells(t.num_rows());
      for (int r = 0; r < t.num_rows(); ++r) cells[r] = t.Cell(r, c);
      out.AddText(std::move(cells));
    } else {
      out.AddNumeric(analysis::FiltFilt(tf, t.Numeric(c), pad_convention));
    }
  }
  if (!copied.empty()) std::cerr << "slb filter: " << file << ": copied unfiltered: " << copied << "\n";
  std::cout << out.ToString();
  return 0;
}

const Registrar registrar({"filter", "zero-phase Butterworth low-pass of the numeric columns of a CSV", RunFilter});

}  // namespace
}  // namespace slb::cli
