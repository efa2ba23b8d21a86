// WriteReport: stats.json, figures, report.md and the self-contained index.html.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

#include "analysis/figures/study_figures.h"
#include "analysis/metrics/study_stats.h"
#include "analysis/report/report.h"
#include "analysis/stats/results_text.h"
#include "analysis/stats/wilcoxon.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/numbers.h"
#include "common/options.h"

namespace slb::analysis {
namespace {

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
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

std::string Plural(std::size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// A table as rows of cells; rendered as Markdown or HTML (numbers right-aligned, the first column
// and `text` tables left-aligned; wide tables scroll inside their box, never the page).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  bool text{false};
  std::string Markdown() const {
    std::string s = "|";
    for (const auto& h : header) s += " " + h + " |";
    s += "\n|";
    for (std::size_t i = 0; i < header.size(); ++i) s += (i == 0 || text) ? " --- |" : " ---: |";
    s += "\n";
    for (const auto& r : rows) {
      s += "|";
      for (const auto& c : r) s += " " + c + " |";
      s += "\n";
    }
    return s + "\n";
  }
  std::string ToHtml() const {
    std::string s = std::string("<div class=\"table\"><table") + (text ? " class=\"text\"" : "") + "><tr>";
    for (const auto& h : header) s += "<th>" + Html(h) + "</th>";
    s += "</tr>\n";
    for (const auto& r : rows) {
      s += "<tr>";
      for (const auto& c : r) s += "<td>" + Html(c) + "</td>";
      s += "</tr>\n";
    }
    return s + "</table></div>\n";
  }
};

// The report's content, written once to both formats; figures numbered in order.
struct Doc {
  std::string md, html;
  int figure_number{0};
  void Heading(int level, const std::string& text) {
    md += std::string(level, '#') + " " + text + "\n\n";
    html += "<h" + std::to_string(level) + ">" + Html(text) + "</h" + std::to_string(level) + ">\n";
  }
  void Para(const std::string& text, const char* html_class = nullptr) {
    md += text + "\n\n";
    html += std::string("<p") + (html_class ? std::string(" class=\"") + html_class + "\"" : "") + ">" + Html(text) + "</p>\n";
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
    const std::string number = "Figure " + std::to_string(++figure_number) + ".";
    md += "![" + number + " " + f.title + "](figures/" + f.name + ".png)\n\n**" + number + "** " + f.caption +
          " ([SVG](figures/" + f.name + ".svg))\n\n";
    html += "<figure id=\"figure-" + std::to_string(figure_number) + "\"><img alt=\"" + Html(number + " " + f.title) +
            "\" src=\"data:image/png;base64," + Base64(ReadFile(figures_dir / (f.name + ".png"))) +
            "\"><figcaption><b>" + Html(number) + "</b> " + Html(f.caption) + "</figcaption></figure>\n";
  }
};

std::string Mm(const nlohmann::json& d, const char* key) {
  return d.contains(key) && d[key].is_number() ? Fmt(nlohmann::json(1000.0 * d[key].get<double>()), "%.2f") : "-";
}

// The smallest two-sided p the signed-rank test (the report's convention, stats.json "wilcoxon")
// can give for n pairs: that of n distinct differences of one sign (V = n(n + 1)/2; exact:
// 2 / 2^n), computed by the test itself.
double SmallestSignedRankP(int n) {
  std::vector<double> a(static_cast<std::size_t>(n)), b(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) a[static_cast<std::size_t>(i)] = i + 1.0;
  return WilcoxonSignedRank(a, b).p;
}

// Holm multiplies the smallest of m p-values by m (holm.h), so no pair of n participants can be
// significant when m x SmallestSignedRankP(n) > alpha, whatever the data. Said, with the n that
// would be needed, so that a significant Friedman test without a significant pair is not misread.
void PosthocFloor(Doc* doc, int n, int pairs) {
  if (n < 1 || pairs < 1) return;
  const double p_min = SmallestSignedRankP(n);
  const double holm_min = std::min(1.0, pairs * p_min);
  if (holm_min <= kAlpha) return;
  int needed = n + 1;
  while (needed < 50 && pairs * SmallestSignedRankP(needed) > kAlpha) ++needed;
  doc->Para(
      "With n = " + std::to_string(n) + " and " + std::to_string(pairs) +
          " post-hoc pairs no pair can reach \u03b1 = .05 after Holm's correction, whatever the data: the "
          "smallest p a Wilcoxon signed-rank test can give for " +
          std::to_string(n) + " pairs is p " + FormatP(p_min) +
          " (every difference of one sign), and Holm's smallest adjusted p is " + std::to_string(pairs) +
          " \u00d7 that, p " + FormatP(holm_min) +
          ". A pair can reach .05 from n = " + std::to_string(needed) + ".",
      "warning");
}

void MetricSection(Doc* doc, const std::string& label, const nlohmann::json& m, const std::vector<std::string>& conditions) {
  doc->Heading(3, label);
  const std::size_t n = m["participants"].size();
  // Descriptive statistics of the complete cases, mm.
  Table desc;
  desc.header = {"condition", "n", "mean \u00b1 SD (mm)", "median [IQR] (mm)"};
  for (const auto& c : conditions) {
    if (!m["descriptives"].contains(c)) continue;
    const nlohmann::json& d = m["descriptives"][c];
    desc.rows.push_back({c, std::to_string(d["n"].get<int>()), Mm(d, "mean") + " \u00b1 " + Mm(d, "sd"),
                         Mm(d, "median") + " [" + Mm(d, "q1") + ", " + Mm(d, "q3") + "]"});
  }
  if (!desc.rows.empty()) doc->Add(desc);
  const std::string who = Plural(n, "participant") + " with every condition";
  if (!m["incomplete_participants"].empty()) {
    std::string left;
    for (const auto& pid : m["incomplete_participants"]) left += (left.empty() ? "" : ", ") + pid.get<std::string>();
    doc->Para("Left out of the tests (missing a condition): " + left + ".");
  }
  const nlohmann::json& f = m["friedman"];
  const bool significant = !f.contains("error") && f["significant"].get<bool>();
  if (f.contains("error")) {
    doc->Para("Friedman test not computed (" + who + "): " + f["error"].get<std::string>() + ".");
  } else {
    doc->Para("Friedman test, " + who + ": " +
              FriedmanSentence(f["df"].get<int>(), f["chi2"].get<double>(), f["p"].get<double>(),
                               f["kendall_w"].get<double>()) +
              (f["kendall_w_ci"].is_array() ? ", " + FormatCi(f["kendall_w_ci"][0].get<double>(),
                                                                f["kendall_w_ci"][1].get<double>())
                                            : "") +
              (significant ? " (significant at \u03b1 = .05)." : " (not significant at \u03b1 = .05)."));
  }
  for (const auto& w : m["warnings"]) doc->Para("Warning: " + w.get<std::string>() + ".", "warning");
  PosthocFloor(doc, static_cast<int>(n), static_cast<int>(m["posthoc"].size()));
  // Post-hoc pairs that were computed; none: a sentence instead of an empty table.
  Table posthoc;
  // r_rb's CI is in the sentences: one more column would not fit a 600 px page.
  posthoc.header = {"pair", "V", "p", "p (Holm)", "r_rb", "d_av", "d_z", "method"};
  std::vector<std::string> sentences, errors;
  for (const auto& r : m["posthoc"]) {
    const std::string pair = r["a"].get<std::string>() + " vs " + r["b"].get<std::string>();
    if (!r["p"].is_number()) {
      errors.push_back(pair + ": " + (r.contains("error") ? r["error"].get<std::string>() : "not computed"));
      continue;
    }
    const bool has_r = r.contains("r_rb_ci") && r["r_rb_ci"].is_array();
    posthoc.rows.push_back({pair, Fmt(r["v"]), Fmt(r["p"]), Fmt(r["p_holm"]), Fmt(r["r_rb"], "%.2f"),
                            Fmt(r["d_av"], "%.3f"),
                            Fmt(r["d_z"], "%.3f"), r["method"].is_string() ? r["method"].get<std::string>() : "-"});
    // "V = 0, p = .250, Holm-adjusted p = .750, d_av = −1.20"
    std::string s = WilcoxonSentence(r["v"].get<double>(), r["p"].get<double>());
    if (r["p_holm"].is_number()) s += ", Holm-adjusted p " + FormatP(r["p_holm"].get<double>());
    if (has_r) {
      s += ", r_rb = " + FormatStat(r["r_rb"].get<double>()) + ", " +
           FormatCi(r["r_rb_ci"][0].get<double>(), r["r_rb_ci"][1].get<double>());
    }
    if (r["d_av"].is_number()) s += ", d_av = " + FormatStat(r["d_av"].get<double>());
    sentences.push_back(pair + ": " + s);
    if (r.contains("error")) errors.push_back(pair + ": " + r["error"].get<std::string>());  // e.g. d undefined
  }
  if (!posthoc.rows.empty()) {
    doc->Para(std::string("Post-hoc Wilcoxon signed-rank tests") +
              (significant ? ":" : " (for completeness only: the Friedman test is not significant):"));
    doc->List(sentences);
    doc->Add(posthoc);
  }
  if (!f.contains("error")) {
    doc->Para("Effect sizes: Kendall's W with its 95 % CI by percentile bootstrap over the participants (B = " +
              std::to_string(BootstrapOptions{}.resamples) +
              " resamples, fixed seed); r_rb, the matched-pairs rank-biserial correlation of the pair's first "
              "condition minus its second, with its 95 % Fisher-z CI (as R effectsize); at r_rb = \u00b11 (every "
              "difference of one sign) that interval is the point.");
  }
  if (!errors.empty()) {
    doc->Para(posthoc.rows.empty() ? "No post-hoc comparison could be computed:" : "Not computed:");
    doc->List(errors);
  }
  Table means;
  means.header = {"participant"};
  for (const auto& c : conditions) means.header.push_back(c + " (mm)");
  for (const auto& [pid, by_condition] : m["means"].items()) {
    std::vector<std::string> row{pid};
    for (const auto& c : conditions) {
      row.push_back(by_condition.contains(c) && by_condition[c].is_number()
                        ? Fmt(nlohmann::json(1000.0 * by_condition[c].get<double>()), "%.2f")
                        : "-");
    }
    means.rows.push_back(row);
  }
  doc->Para("Per-participant means (mean of the participant's trial means):");
  doc->Add(means);
  Table shapiro;
  shapiro.header = {"condition", "Shapiro-Wilk W", "p", "n", "note"};
  for (const auto& c : conditions) {
    const nlohmann::json& s = m["shapiro"][c];
    if (s.contains("error")) shapiro.rows.push_back({c, "-", "-", std::to_string(n), s["error"].get<std::string>()});
    else shapiro.rows.push_back({c, Fmt(s["w"]), Fmt(s["p"]), std::to_string(s["n"].get<int>()), ""});
  }
  doc->Add(shapiro);
}

// Now in UTC, "2026-12-24 03:20 UTC".
std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M UTC", &utc);
  return text;
}

// Parameters (one row each) and conventions, as text tables.
void ParametersSection(Doc* doc, const nlohmann::json& stats) {
  doc->Heading(2, "Parameters and conventions");
  Table params;
  params.text = true;
  params.header = {"parameter", "value"};
  for (const auto& [key, value] : stats["parameters"].items()) {
    params.rows.push_back({key, value.is_string()   ? value.get<std::string>()
                                : value.is_number() ? slb::FormatNumber(value.get<double>())
                                                    : value.dump()});
  }
  doc->Add(params);
  Table conventions;
  conventions.text = true;
  conventions.header = {"convention", "what is done"};
  for (const auto& [key, value] : stats["conventions"].items()) {
    conventions.rows.push_back({key, value.is_string() ? value.get<std::string>() : value.dump()});
  }
  doc->Add(conventions);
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
                const std::filesystem::path& out_dir, const RenderOptions& render, std::vector<std::string>* messages) {
  MakeOutputFolder(out_dir);
  WriteJsonFile(out_dir / "stats.json", stats);
  const std::vector<FigureSpec> figures = StudyFigures(study);
  const std::filesystem::path figures_dir = MakeOutputSubfolder(out_dir, "figures");  // no link followed
  const std::vector<std::string> gnuplot = RenderFigures(figures, figures_dir, render);
  if (messages) {
    for (const std::string& g : gnuplot) messages->push_back("gnuplot: " + g);
  }

  Doc doc;
  doc.Heading(1, "Balance study report");
  // What the page is of: the software, when, the database and the analysis; then the results, and
  // the parameter tables last.
  doc.Para(slb::VersionText() + ", written " + UtcNow() + "; database " + summary.database + "; analysis " +
           (summary.analysis_id ? std::to_string(*summary.analysis_id) : std::string("not stored")) + " (" +
           summary.provenance + ").");
  doc.Para(Plural(study.trials.size(), "completed trial") + ", " +
           Plural(study.participants.size(), "participant") +
           ". Distances in the tables and figures in mm (stats.json: m).");
  if (!summary.notes.empty()) {
    doc.Heading(2, "Excluded data and warnings");
    doc.List(summary.notes);
  }
  std::vector<std::string> conditions;  // the words stats.json is keyed by
  for (const model::Condition c : study.conditions) conditions.emplace_back(model::ConditionName(c));
  for (const model::Task t_enum : study.tasks) {
    const std::string task(model::TaskName(t_enum));
    doc.Heading(2, "Task " + task);
    const nlohmann::json& t = stats["tasks"][task];
    MetricSection(&doc, "CoM-SUP distance", t[kComSup], conditions);
    MetricSection(&doc, "CoP-SUP distance", t[kCopSup], conditions);
    for (const FigureSpec& f : figures) {
      if (f.name == task + "_fig3") doc.Figure(f, figures_dir);
    }
  }
  if (!study.tasks.empty()) doc.Heading(2, "CoP-SUP distance, all tasks");
  for (const FigureSpec& f : figures) {
    if (f.name == "cop_sup_fig4") doc.Figure(f, figures_dir);
  }
  ParametersSection(&doc, stats);
  WriteFile(out_dir / "report.md", doc.md);
  const std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>Balance study report</title>\n"
      "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em;line-height:1.4}"
      // Numbers are never broken: a long word breaks only when it cannot fit a line (break-word,
      // which leaves a table's minimum widths alone; `anywhere` shrank cells to a digit); number
      // cells do not wrap; a table wider than the page scrolls in its own box.
      "p,li,figcaption,table.text td{overflow-wrap:break-word}"
      "div.table{overflow-x:auto;max-width:100%}table{border-collapse:collapse;margin:0.5em 0}"
      "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right;vertical-align:top;white-space:nowrap}"
      "th,table.text td{white-space:normal}"
      "@media (max-width:700px){td,th{padding:2px 4px}table{font-size:90%}}"
      "td:first-child,th:first-child,table.text td,table.text th{text-align:left}"
      "th{background:#eee}p.warning{color:#8a4b00}figure{margin:1em 0}img{max-width:100%;height:auto}"
      "figcaption{font-size:90%;color:#333}</style>\n"
      "</head><body>\n" +
      doc.html + "</body></html>\n";
  WriteFile(out_dir / "index.html", html);
  return static_cast<int>(figures.size());
}

}  // namespace slb::analysis
