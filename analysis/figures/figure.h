// Figures as data (FigureSpec: titled series of points or lines) and their rendering through
// gnuplot (gnuplot-iostream pipe to the gnuplot-nox binary) into PNG (pngcairo, or png) and SVG.
// Data are sent as gnuplot datablocks so each figure is drawn once per terminal from the same
// numbers; a NaN y value breaks a line (written as a blank line), it is never joined over.
// A figure is one plot or a grid of panels (gnuplot multiplot, the paper's "A-E" figures). Every
// axis gets an explicit range (the given one, or the data's padded extent), so gnuplot never has
// to adjust an empty range; its messages are collected, never printed (RenderFigures).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace slb::analysis {

struct Series {
  std::string title;   // legend entry; empty: no legend entry
  std::vector<double> x, y;
  std::string style{"lines"};  // gnuplot "with" clause, e.g. "lines lw 3 lc rgb '#1f77b4'", "points pt 7 ps 0.3"
  std::vector<double> y2{};    // not empty: a band from y to y2 (gnuplot `using 1:2:3`, e.g. filledcurves)
};

/// A text drawn centred at (x, y) in the panel's data coordinates (e.g. the p over a bracket).
struct Label {
  double x{0.0}, y{0.0};
  std::string text;
};

struct Range {
  double lo{0.0}, hi{1.0};
};

struct FigureSpec {
  std::string name;     // file stem: <name>.png and <name>.svg
  std::string title;    // a panel's title starts with its letter: "A  HOnly"
  std::string caption;  // for the report (not drawn)
  std::string xlabel, ylabel;
  std::vector<Series> series;
  std::vector<Label> labels;       // inside the range the axes get (their y counts in the data's extent)
  std::vector<std::string> xtics;  // category labels at x = 1, 2, ... (empty: numeric axis)
  bool equal_axes{false};          // same range and scale on x and y (force scatter): a square plot
  std::optional<Range> xrange, yrange;  // empty: the data's extent, padded by 5 %
  std::string key{"top left"};          // gnuplot key position ("off": no key)
  // A grid of panels (rows x cols, filled row by row; fewer panels leave cells empty). When
  // `panels` is not empty the figure's own series are ignored and `title` is the figure's title;
  // a default FigureSpec{} panel leaves its cell empty.
  std::vector<FigureSpec> panels;
  int rows{1}, cols{1};
  int width_px{900}, height_px{540};
};

struct RenderOptions {
  std::string gnuplot{"gnuplot"};   // command that starts gnuplot
  std::string png_terminal{"pngcairo"};  // or "png"
};

/// Renders every figure into `dir` (created if needed) with two gnuplot processes side by side and
/// returns what gnuplot wrote on its stderr (warnings), one entry per line; nothing is printed.
/// Throws slb::Error when gnuplot cannot be started or a PNG/SVG file is missing or empty afterwards.
std::vector<std::string> RenderFigures(const std::vector<FigureSpec>& figures, const std::filesystem::path& dir,
                                       const RenderOptions& options = {});

/// The padded extent of the finite values (5 % of the span on each side; a single value v gets
/// v +/- max(0.05 |v|, 1e-3), no value [0, 1]).
Range PaddedRange(const std::vector<double>& values);

/// The gnuplot commands that draw `figure` on the current terminal (datablocks included).
std::string GnuplotScript(const FigureSpec& figure, int index);

}  // namespace slb::analysis
