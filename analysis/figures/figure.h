// Figures as data (FigureSpec: titled series of points or lines) and their rendering through
// gnuplot (gnuplot-iostream pipe to the gnuplot-nox binary) into PNG (pngcairo, or png) and SVG.
// Data are sent as gnuplot datablocks so each figure is drawn once per terminal from the same
// numbers; a NaN y value breaks a line (written as a blank line), it is never joined over.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace slb::analysis {

struct Series {
  std::string title;   // legend entry; empty: no legend entry
  std::vector<double> x, y;
  std::string style{"lines"};  // gnuplot "with" clause, e.g. "lines lw 3 lc rgb '#1f77b4'", "points pt 7 ps 0.3"
};

struct FigureSpec {
  std::string name;     // file stem: <name>.png and <name>.svg
  std::string title;
  std::string caption;  // for the report (not drawn)
  std::string xlabel, ylabel;
  std::vector<Series> series;
  std::vector<std::string> xtics;  // category labels at x = 1, 2, ... (empty: numeric axis)
  bool equal_axes{false};          // same scale on x and y (force scatter)
  int width_px{900}, height_px{540};
};

struct RenderOptions {
  std::string gnuplot{"gnuplot"};   // command that starts gnuplot
  std::string png_terminal{"pngcairo"};  // or "png"
};

/// Renders every figure into `dir` (created if needed) with two gnuplot processes side by side. Throws
/// slb::Error when gnuplot cannot be started or a PNG/SVG file is missing or empty afterwards.
void RenderFigures(const std::vector<FigureSpec>& figures, const std::filesystem::path& dir,
                   const RenderOptions& options = {});

/// The gnuplot commands that draw `figure` on the current terminal (datablocks included).
std::string GnuplotScript(const FigureSpec& figure, int index);

}  // namespace slb::analysis
