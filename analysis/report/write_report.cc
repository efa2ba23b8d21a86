// WriteReport: stats.json, figures, report.md and the self-contained index.html.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "analysis/figures/study_figures.h"
#include "analysis/metrics/study_stats.h"
#include "analysis/report/report.h"
#include "common/error.h"

namespace slb::analysis {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw Error("cannot write " + path.string());
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Fmt(const nlohmann::json& v, const char* format = "%.4g") {
  if (!v.is_number()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v.get<double>());
  return buf;
}
std::string Mm(const nlohmann::json& v) {
  return v.is_number() ? Fmt(nlohmann::json(1000.0 * v.get<double>()), "%.2f") : "-";
}

// A table as rows of cells; rendered as Markdown or HTML.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Markdown() const {
    std::string s = "|";
    for (const auto& h : header) s += " " + h + " |";
    s += "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) s += " --- |";
    s += "\n";
    for (const auto& r : rows) {
      s += "|";
      for (const auto& c : r) s += " " + c + " |";
      s += "\n";
    }
    return s + "\n";
  }
  std::string ToHtml() const {
    std::string s = "<table><tr>";
    for (const auto& h : header) s += "<th>" + Html(h) + "</th>";
    s += "</tr>\n";
    for (const auto& r : rows) {
      s += "<tr>";
      for (const auto& c : r) s += "<td>" + Html(c) + "</td>";
      s += "</tr>\n";
    }
    return s + "</table>\n";
  }
};

// The report's content, written once to both formats.
struct Doc {
  std::string md, html;
  void Heading(int level, const std::string& text) {
    md += std::string(level, '#') + " " + text + "\n\n";
    html += "<h" + std::to_string(level) + ">" + Html(text) + "</h" + std::to_string(level) + ">\n";
  }
  void Para(const std::string& text) {
    md += text + "\n\n";
    html += "<p>" + Html(text) + "</p>\n";
  }
  void List(const std::vector<std::string>& items) {
    html += "<ul>\n";
    for (const auto& i : items) {
      md += "- " + i + "\n";
      html += "<li>" + Html(i) + "</li>\n";
    }
    md += "\n";
    html += "</ul>\n";
  }
  void Add(const Table& t) {
    md += t.Markdown();
    html += t.ToHtml();
  }
  void Figure(const FigureSpec& f, const std::filesystem::path& figures_dir) {
    md += "![" + f.title + "](figures/" + f.name + ".png)\n\n*" + f.caption + "* ([SVG](figures/" + f.name + ".svg))\n\n";
    html += "<figure><img alt=\"" + Html(f.title) + "\" src=\"data:image/png;base64," +
            Base64(ReadFile(figures_dir / (f.name + ".png"))) + "\"><figcaption>" + Html(f.caption) +
            "</figcaption></figure>\n";
  }
};

void MetricSection(Doc* doc, const std::string& label, const nlohmann::json& m, const std::vector<std::string>& conditions) {
  Table means;
  means.header = {"participant"};
  for (const auto& c : conditions) means.header.push_back(c + " (mm)");
  for (const auto& [pid, by_condition] : m["means"].items()) {
    std::vector<std::string> row{pid};
    for (const auto& c : conditions) row.push_back(by_condition.contains(c) ? Mm(by_condition[c]) : "-");
    means.rows.push_back(row);
  }
  doc->Heading(3, label);
  doc->Add(means);
  const nlohmann::json& f = m["friedman"];
  if (f.contains("error")) {
    doc->Para("Friedman test not computed: " + f["error"].get<std::string>());
  } else {
    doc->Para("Friedman: chi2(" + std::to_string(f["df"].get<int>()) + ") = " + Fmt(f["chi2"]) + ", p = " +
              Fmt(f["p"]) + ", Kendall's W = " + Fmt(f["kendall_w"], "%.3f") + ", n = " +
              std::to_string(f["n"].get<int>()) + (f["significant"].get<bool>() ? " (significant)" : " (not significant)") +
              ".");
  }
  Table posthoc;
  posthoc.header = {"pair", "V", "p", "p (Holm)", "d_av", "d_z", "method"};
  for (const auto& r : m["posthoc"]) {
    posthoc.rows.push_back({r["a"].get<std::string>() + " vs " + r["b"].get<std::string>(), Fmt(r["v"]), Fmt(r["p"]),
                            Fmt(r["p_holm"]), Fmt(r["d_av"], "%.3f"), Fmt(r["d_z"], "%.3f"),
                            r["method"].is_string() ? r["method"].get<std::string>()
                                                    : (r.contains("error") ? r["error"].get<std::string>() : "-")});
  }
  doc->Add(posthoc);
  Table shapiro;
  shapiro.header = {"condition", "Shapiro-Wilk W", "p", "n"};
  for (const auto& c : conditions) {
    const nlohmann::json& s = m["shapiro"][c];
    if (s.contains("error")) shapiro.rows.push_back({c, "-", "-", s["error"].get<std::string>()});
    else shapiro.rows.push_back({c, Fmt(s["w"]), Fmt(s["p"]), std::to_string(s["n"].get<int>())});
  }
  doc->Add(shapiro);
}

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += kTable[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

int WriteReport(const StudyMetrics& study, const nlohmann::json& stats, const ReportSummary& summary,
                const std::filesystem::path& out_dir, const RenderOptions& render) {
  std::filesystem::create_directories(out_dir);
  WriteFile(out_dir / "stats.json", stats.dump(2) + "\n");
  const std::vector<FigureSpec> figures = StudyFigures(study);
  const std::filesystem::path figures_dir = out_dir / "figures";
  RenderFigures(figures, figures_dir, render);

  Doc doc;
  doc.Heading(1, "Balance study report");
  doc.Para("Analysis: " + (summary.analysis_id ? std::to_string(*summary.analysis_id) : std::string("not stored")) +
           " - " + summary.provenance + ". " + std::to_string(study.trials.size()) + " completed trials, " +
           std::to_string(study.participants.size()) + " participants. Distances in the tables in mm (stats.json: m).");
  doc.Heading(2, "Parameters and conventions");
  std::vector<std::string> items;
  items.push_back("parameters: " + stats["parameters"].dump());
  for (const auto& [key, value] : stats["conventions"].items()) {
    items.push_back(key + ": " + (value.is_string() ? value.get<std::string>() : value.dump()));
  }
  doc.List(items);
  if (!summary.notes.empty()) {
    doc.Heading(2, "Excluded data and warnings");
    doc.List(summary.notes);
  }
  std::size_t next = 0;
  for (const std::string& task : study.tasks) {
    doc.Heading(2, "Task " + task);
    const nlohmann::json& t = stats["tasks"][task];
    MetricSection(&doc, "CoM-SUP distance", t[kComSup], study.conditions);
    MetricSection(&doc, "CoP-SUP distance", t[kCopSup], study.conditions);
    doc.Heading(3, "Figures");
    for (; next < figures.size() && figures[next].name.rfind(task + "_", 0) == 0; ++next) {
      doc.Figure(figures[next], figures_dir);
    }
  }
  WriteFile(out_dir / "report.md", doc.md);
  const std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Balance study report</title>\n"
      "<style>body{font-family:sans-serif;max-width:1000px;margin:auto;padding:1em}"
      "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
      "th{background:#eee}figure{margin:1em 0}img{max-width:100%}figcaption{font-size:90%;color:#333}</style>\n"
      "</head><body>\n" + doc.html + "</body></html>\n";
  WriteFile(out_dir / "index.html", html);
  return static_cast<int>(figures.size());
}

}  // namespace slb::analysis
