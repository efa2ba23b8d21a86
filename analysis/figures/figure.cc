#include "analysis/figures/figure.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gnuplot-iostream.h>
#include <sys/statvfs.h>

#include "common/error.h"

namespace slb::analysis {
namespace {

// Quotes a string for gnuplot (single quotes; a quote is doubled).
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

// Quotes a word for /bin/sh (single quotes; a quote becomes '\\'').
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

Range PaddedRange(const std::vector<double>& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(lo <= hi)) return {0.0, 1.0};
  const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(0.05 * std::abs(lo), 1e-3);
  return {lo - pad, hi + pad};
}

namespace {

// Datablocks of one panel's series ($f<index>p<panel>s<k>); `names` gets the block name of each
// series, empty for a series without a finite point.
void Datablocks(const FigureSpec& f, const std::string& prefix, std::ostringstream* s, std::vector<std::string>* names) {
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    const Series& ser = f.series[k];
    const std::string name = prefix + "s" + std::to_string(k);
    std::ostringstream block;
    bool any = false;
    const bool band = !ser.y2.empty();
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      const bool finite = std::isfinite(ser.x[i]) && std::isfinite(ser.y[i]) &&
                          (!band || (i < ser.y2.size() && std::isfinite(ser.y2[i])));
      if (!finite) {
        block << "\n";
        continue;
      }
      block << Number(ser.x[i]) << ' ' << Number(ser.y[i]);
      if (band) block << ' ' << Number(ser.y2[i]);
      block << '\n';
      any = true;
    }
    if (any) *s << name << " << EOD\n" << block.str() << "EOD\n";
    names->push_back(any ? name : "");
  }
}

// The finite x (or y) values of every series of a panel.
std::vector<double> Values(const FigureSpec& f, bool x) {
  std::vector<double> out;
  for (const Series& ser : f.series) {
    const std::size_t n = std::min(ser.x.size(), ser.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(ser.x[i]) && std::isfinite(ser.y[i])) out.push_back(x ? ser.x[i] : ser.y[i]);
      if (!x && i < ser.y2.size() && std::isfinite(ser.x[i]) && std::isfinite(ser.y2[i]))
        out.push_back(ser.y2[i]);
    }
  }
  for (const Label& l : f.labels) {
    if (std::isfinite(l.x) && std::isfinite(l.y)) out.push_back(x ? l.x : l.y);
  }
  return out;
}

// The settings and plot command of one panel (after its datablocks); every setting a previous
// panel may have changed is set again.
void PanelCommands(const FigureSpec& f, const std::vector<std::string>& blocks, std::ostringstream* s) {
  if (f.title.empty() && f.xlabel.empty() && f.series.empty()) {
    *s << "set multiplot next\n";  // FigureSpec{}: an empty cell
    return;
  }
  *s << "unset label\nset title " << Quote(f.title) << " noenhanced\n";
  *s << "set xlabel " << Quote(f.xlabel) << " noenhanced\nset ylabel " << Quote(f.ylabel) << " noenhanced\n";
  *s << "set grid\n";
  if (f.key == "off") *s << "unset key\n";
  else *s << "set key " << f.key << " noenhanced samplen 2\n";
  Range xr = f.xrange.value_or(PaddedRange(Values(f, true)));
  Range yr = f.yrange.value_or(PaddedRange(Values(f, false)));
  if (!f.xtics.empty()) {
    *s << "set xtics (";
    for (std::size_t i = 0; i < f.xtics.size(); ++i) *s << (i ? ", " : "") << Quote(f.xtics[i]) << ' ' << i + 1;
    *s << ")\n";
    xr = {0.5, f.xtics.size() + 0.5};
  } else {
    *s << "set xtics autofreq\n";
  }
  if (f.equal_axes) {
    xr = yr = {std::min(xr.lo, yr.lo), std::max(xr.hi, yr.hi)};
    *s << "set size ratio -1\n";
  } else {
    *s << "set size noratio\n";
  }
  *s << "set xrange [" << Number(xr.lo) << ":" << Number(xr.hi) << "]\nset yrange [" << Number(yr.lo) << ":"
     << Number(yr.hi) << "]\n";
  for (std::size_t i = 0; i < f.labels.size(); ++i) {  // label 1 is "no data"
    *s << "set label " << i + 2 << " " << Quote(f.labels[i].text) << " at " << Number(f.labels[i].x) << ", "
       << Number(f.labels[i].y) << " center front noenhanced\n";
  }
  std::string plot;
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    if (blocks[k].empty()) continue;
    plot += (plot.empty() ? "" : ", ") + blocks[k] +
            (f.series[k].y2.empty() ? " using 1:2" : " using 1:2:3") + " with " + f.series[k].style +
            (f.series[k].title.empty() ? " notitle" : " title " + Quote(f.series[k].title));
  }
  if (plot.empty()) {
    // A constant far below the range: an empty frame without "undefined value" warnings.
    *s << "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot " << Number(yr.lo - 1e6 * (yr.hi - yr.lo + 1))
       << " notitle\n";
  } else {
    *s << "plot " << plot << "\n";
  }
}

}  // namespace

std::string GnuplotScript(const FigureSpec& f, int index) {
  std::ostringstream s;
  const std::string prefix = "$f" + std::to_string(index);
  s << "reset\n";
  if (f.panels.empty()) {
    std::vector<std::string> blocks;
    Datablocks(f, prefix + "p0", &s, &blocks);
    PanelCommands(f, blocks, &s);
    return s.str();
  }
  std::vector<std::vector<std::string>> blocks(f.panels.size());
  for (std::size_t p = 0; p < f.panels.size(); ++p) Datablocks(f.panels[p], prefix + "p" + std::to_string(p), &s, &blocks[p]);
  s << "set multiplot layout " << f.rows << "," << f.cols << " rowsfirst title " << Quote(f.title)
    << " noenhanced font ',12'\n";
  for (std::size_t p = 0; p < f.panels.size(); ++p) PanelCommands(f.panels[p], blocks[p], &s);
  s << "unset multiplot\n";
  return s.str();
}

std::vector<std::string> RenderFigures(const std::vector<FigureSpec>& figures, const std::filesystem::path& dir,
                                       const RenderOptions& options) {
  std::filesystem::create_directories(dir);
  for (const FigureSpec& f : figures) {
    for (const char* ext : {".png", ".svg"}) std::filesystem::remove(dir / (f.name + ext));
  }
  // Figures i = part, part + parts, ... in one gnuplot process (each script starts with reset).
  // gnuplot's stderr goes to a log per process (read back and removed below), never to ours.
  auto log_path = [&](std::size_t part) { return dir / (".gnuplot_" + std::to_string(part) + ".log"); };
  auto render = [&](std::size_t part, std::size_t parts) {
    Gnuplot gp(options.gnuplot + " 2>" + ShellQuote(log_path(part).string()));
    for (std::size_t i = part; i < figures.size(); i += parts) {
      const FigureSpec& f = figures[i];
      const std::string script = GnuplotScript(f, static_cast<int>(i));
      const std::string size = std::to_string(f.width_px) + "," + std::to_string(f.height_px);
      gp << "set terminal " << options.png_terminal << " size " << size << " font 'Sans,10'\n"
         << "set output " << Quote((dir / (f.name + ".png")).string()) << "\n"
         << script << "set output\n";
      gp << "set terminal svg size " << size << " dynamic font 'Sans,10'\n"
         << "set output " << Quote((dir / (f.name + ".svg")).string()) << "\n"
         << script << "set output\n";
    }
    gp << "exit\n";
    gp.flush();
  };  // ~Gnuplot waits for the process to finish
  // Two processes side by side when there is more than one figure (the rendering is CPU-bound).
  const std::size_t parts = figures.size() > 1 ? 2 : 1;
  std::string second_error;
  try {
    std::thread second;
    if (parts == 2) {
      second = std::thread([&] {
        try {
          render(1, 2);
        } catch (const std::exception& e) {
          second_error = e.what();
        }
      });
    }
    std::string first_error;
    try {
      render(0, parts);
    } catch (const std::exception& e) {
      first_error = e.what();
    }
    if (second.joinable()) second.join();
    if (!first_error.empty()) throw std::runtime_error(first_error);
    if (!second_error.empty()) throw std::runtime_error(second_error);
  } catch (const std::exception& e) {
    throw Error("gnuplot ('" + options.gnuplot + "'): " + e.what());
  }
  std::vector<std::string> messages;
  for (std::size_t part = 0; part < parts; ++part) {
    std::ifstream in(log_path(part));
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) messages.push_back(line);
    }
    in.close();
    std::filesystem::remove(log_path(part));
  }
  // gnuplot writes the files itself and exits 0 when the disk is full, leaving figures cut short or
  // of 0 bytes. A disk with less than one figure's room left (64 KiB) after rendering is full: every
  // figure of this render is removed and the error says "disk full". Otherwise a figure missing or of
  // 0 bytes is an error, and no 0-byte file is left.
  struct statvfs v {};
  const bool full = ::statvfs(dir.c_str(), &v) == 0 &&
                    static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize) < 64.0 * 1024.0;
  std::string missing;
  for (const FigureSpec& f : figures) {
    for (const char* ext : {".png", ".svg"}) {
      const auto path = dir / (f.name + ext);
      std::error_code ec;
      const auto size = std::filesystem::file_size(path, ec);
      if (ec || size == 0 || full) {
        if (missing.empty() && (ec || size == 0)) missing = path.string();
        std::filesystem::remove(path, ec);
      }
    }
  }
  if (full) {
    throw EnvironmentError("gnuplot could not write the figures into " + dir.string() +
                           ": disk full (none of them is kept: they may be cut short)");
  }
  if (!missing.empty()) {
    throw Error("gnuplot did not write " + missing + " (is gnuplot with the " + options.png_terminal +
                " and svg terminals installed?)" +
                (messages.empty() ? std::string() : "; gnuplot said: " + messages.front()));
  }
  return messages;
}

}  // namespace slb::analysis
