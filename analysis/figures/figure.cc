#include "analysis/figures/figure.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gnuplot-iostream.h>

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

std::string Number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

std::string GnuplotScript(const FigureSpec& f, int index) {
  std::ostringstream s;
  std::vector<std::string> blocks;
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    const Series& ser = f.series[k];
    const std::string name = "$f" + std::to_string(index) + "s" + std::to_string(k);
    s << name << " << EOD\n";
    bool any = false;
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (!std::isfinite(ser.x[i]) || !std::isfinite(ser.y[i])) {
        s << "\n";
        continue;
      }
      s << Number(ser.x[i]) << ' ' << Number(ser.y[i]) << '\n';
      any = true;
    }
    s << "EOD\n";
    if (any) blocks.push_back(name);
    else blocks.push_back("");
  }
  s << "reset\nset title " << Quote(f.title) << " noenhanced\n";
  s << "set xlabel " << Quote(f.xlabel) << " noenhanced\nset ylabel " << Quote(f.ylabel) << " noenhanced\n";
  s << "set grid\nset key outside right top noenhanced\n";
  if (!f.xtics.empty()) {
    s << "set xtics (";
    for (std::size_t i = 0; i < f.xtics.size(); ++i) s << (i ? ", " : "") << Quote(f.xtics[i]) << ' ' << i + 1;
    s << ")\nset xrange [0.5:" << f.xtics.size() + 0.5 << "]\n";
  }
  if (f.equal_axes) s << "set size ratio -1\n";
  std::string plot;
  for (std::size_t k = 0; k < f.series.size(); ++k) {
    if (blocks[k].empty()) continue;
    plot += (plot.empty() ? "" : ", ") + blocks[k] + " using 1:2 with " + f.series[k].style +
            (f.series[k].title.empty() ? " notitle" : " title " + Quote(f.series[k].title));
  }
  if (plot.empty()) {
    s << "set label 1 'no data' at graph 0.5, graph 0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
      << "plot NaN notitle\n";
  } else {
    s << "plot " << plot << "\n";
  }
  return s.str();
}

void RenderFigures(const std::vector<FigureSpec>& figures, const std::filesystem::path& dir,
                   const RenderOptions& options) {
  std::filesystem::create_directories(dir);
  for (const FigureSpec& f : figures) {
    for (const char* ext : {".png", ".svg"}) std::filesystem::remove(dir / (f.name + ext));
  }
  // Figures i = part, part + parts, ... in one gnuplot process (each script starts with reset).
  auto render = [&](std::size_t part, std::size_t parts) {
    Gnuplot gp(options.gnuplot);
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
  for (const FigureSpec& f : figures) {
    for (const char* ext : {".png", ".svg"}) {
      const auto path = dir / (f.name + ext);
      std::error_code ec;
      const auto size = std::filesystem::file_size(path, ec);
      if (ec || size == 0) {
        throw Error("gnuplot did not write " + path.string() + " (is gnuplot with the " + options.png_terminal +
                    " and svg terminals installed?)");
      }
    }
  }
}

}  // namespace slb::analysis
