#include "analysis/figures/study_figures.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <tuple>

#include "analysis/metrics/study_stats.h"
#include "analysis/metrics/time_normalise.h"
#include "analysis/stats/results_text.h"
#include "model/study.h"

namespace slb::analysis {
namespace {

constexpr std::size_t kMaxScatterPoints = 1000;

constexpr double kMmPerM = 1000.0;

// What the brackets of the condition-means panels are (AddSignificanceBrackets), for the captions.
constexpr const char* kBrackets =
    "brackets: the pairs of conditions whose Wilcoxon signed-rank test is significant after Holm's "
    "correction over the pairs (adjusted p < .05, written on the bracket); pairs without a bracket "
    "are not.";

std::string Letter(std::size_t i) { return std::string(1, static_cast<char>('A' + i)); }

std::string Word(model::Task t) { return std::string(model::TaskName(t)); }
std::string Word(model::Condition c) { return std::string(model::ConditionName(c)); }
// A task as a reader writes it: "frontal_bow" -> "Frontal bow".
std::string Human(model::Task t) {
  std::string text = Word(t);
  for (char& ch : text) ch = ch == '_' ? ' ' : ch;
  if (!text.empty()) text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  return text;
}

std::vector<std::string> Words(const std::vector<model::Condition>& conditions) {
  std::vector<std::string> out;
  for (const model::Condition c : conditions) out.push_back(Word(c));
  return out;
}

// Significance brackets over a panel of condition means (x = 1, 2, ... in `conditions`' order):
// one per post-hoc pair whose Holm-adjusted Wilcoxon p (study_stats.h, the tests of stats.json)
// is below alpha, none for the others; the shorter pairs lower, stacked above the data (level l
// at top + (0.08 + 0.18 l) h, h the data's span), tips 0.03 h down, the adjusted p written 0.07 h
// above its bar; the first bracket's legend entry says what they are.
void AddSignificanceBrackets(const ParticipantMeans& means, const std::vector<model::Condition>& conditions,
                             FigureSpec* f) {
  const MetricStats stats = ComputeMetricStats(means, conditions);
  double top = -INFINITY, bottom = INFINITY;
  for (const Series& ser : f->series) {
    for (double y : ser.y) {
      if (std::isfinite(y)) top = std::max(top, y), bottom = std::min(bottom, y);
    }
  }
  if (!std::isfinite(top)) return;
  const double h = std::max({top - bottom, 0.25 * std::abs(top), 1e-6});
  auto x_of = [&](model::Condition c) {
    return static_cast<double>(std::find(conditions.begin(), conditions.end(), c) - conditions.begin() + 1);
  };
  std::vector<std::tuple<double, double, double>> pairs;  // span, x_a, p_holm (x_b = x_a + span)
  for (const PosthocRow& row : stats.posthoc) {
    if (std::isfinite(row.p_holm) && row.p_holm < kAlpha) {
      pairs.emplace_back(x_of(row.b) - x_of(row.a), x_of(row.a), row.p_holm);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const auto& l, const auto& r) {
    return std::tie(std::get<0>(l), std::get<1>(l)) < std::tie(std::get<0>(r), std::get<1>(r));
  });
  int level = 0;
  for (const auto& [span, xa, p_holm] : pairs) {
    const double y = top + (0.08 + 0.18 * level++) * h, xb = xa + span;
    Series bracket;
    bracket.title = level == 1 ? "Holm-adjusted Wilcoxon p < .05" : "";
    bracket.style = "lines lw 1.5 lc rgb '#000000'";
    bracket.x = {xa, xa, xb, xb};
    bracket.y = {y - 0.03 * h, y, y, y - 0.03 * h};
    f->series.push_back(std::move(bracket));
    f->labels.push_back(Label{0.5 * (xa + xb), y + 0.07 * h, "p " + FormatP(p_holm)});
  }
}

FigureSpec MeansPanel(const StudyMetrics& study, model::Task task, const char* metric, const std::string& title,
                      const std::string& label) {
  FigureSpec f;
  f.title = title;
  f.xlabel = "condition";
  f.ylabel = label + " (mm)";
  f.xtics = Words(study.conditions);
  f.key = "outside below horizontal center";  // legends outside the data
  const auto t = study.means.find(task);
  if (t == study.means.end() || !t->second.count(metric)) return f;
  const ParticipantMeans& means = t->second.at(metric);
  std::vector<double> sum(study.conditions.size(), 0.0);
  std::vector<int> count(study.conditions.size(), 0);
  for (const auto& [pid, by_condition] : means) {
    Series s;
    s.style = "linespoints lw 1 pt 7 ps 0.6 lc rgb '#999999'";
    for (std::size_t c = 0; c < study.conditions.size(); ++c) {
      const auto it = by_condition.find(study.conditions[c]);
      const double v = it == by_condition.end() ? std::nan("") : kMmPerM * it->second;
      s.x.push_back(static_cast<double>(c + 1));
      s.y.push_back(v);
      if (std::isfinite(v)) {
        sum[c] += v;
        ++count[c];
      }
    }
    f.series.push_back(std::move(s));
  }
  if (!f.series.empty()) f.series.front().title = "participants";
  Series mean;
  mean.title = "mean";
  mean.style = "linespoints lw 3 pt 5 ps 1.2 lc rgb '#000000'";
  for (std::size_t c = 0; c < study.conditions.size(); ++c) {
    mean.x.push_back(static_cast<double>(c + 1));
    mean.y.push_back(count[c] ? sum[c] / count[c] : std::nan(""));
  }
  f.series.push_back(std::move(mean));
  AddSignificanceBrackets(means, study.conditions, &f);
  return f;
}

// Fig. 3A-C of one condition: per participant the mean of its trials' time-normalised CoM-SUP
// curves, and the population mean of those; `durations` collects the trials' lengths, s.
FigureSpec TimeCoursePanel(const StudyMetrics& study, model::Task task, std::size_t ci,
                           std::vector<double>* durations) {
  const model::Condition condition = study.conditions[ci];
  FigureSpec f;
  f.title = Letter(ci) + "  " + Word(condition);
  f.xlabel = "time (% of trial)";
  f.ylabel = "CoM-SUP distance (mm)";
  f.xrange = Range{0.0, 100.0};
  f.key = "outside below horizontal center";  // legends outside the data
  std::map<std::string, std::vector<std::vector<double>>> by_participant;
  for (const TrialRecord& t : study.trials) {
    if (t.task != task || t.condition != condition || t.series.com_excluded || t.com_sup_normalised.empty()) continue;
    by_participant[t.participant].push_back(t.com_sup_normalised);
    durations->push_back(t.span_s);
  }
  std::vector<double> percent(kNormalisedPoints);
  for (int i = 0; i < kNormalisedPoints; ++i) percent[i] = 100.0 * i / (kNormalisedPoints - 1);
  auto series = [&](const std::vector<double>& curve_m, const std::string& title, const std::string& style) {
    Series s;
    s.title = title;
    s.style = style;
    s.x = percent;
    for (double v : curve_m) s.y.push_back(kMmPerM * v);
    return s;
  };
  std::vector<std::vector<double>> participant_curves;
  for (const auto& [pid, curves] : by_participant) participant_curves.push_back(MeanOfAvailable(curves).mean);
  if (participant_curves.empty()) return f;
  // Drawn in this order: the band (behind), the participants' thin lines, the mean on top.
  const PointwiseStats population = MeanOfAvailable(participant_curves);
  std::vector<double> low(population.mean.size()), high(population.mean.size());
  for (std::size_t i = 0; i < low.size(); ++i) {
    low[i] = population.mean[i] - population.sd[i];  // NaN (no band) where fewer than 2 participants
    high[i] = population.mean[i] + population.sd[i];
  }
  Series band =
      series(low, "\u00b11 SD",
             "filledcurves fs transparent solid 0.25 noborder lc rgb '" + ConditionColor(condition) + "'");
  for (double v : high) band.y2.push_back(kMmPerM * v);
  f.series.push_back(std::move(band));
  for (std::size_t p = 0; p < participant_curves.size(); ++p) {
    f.series.push_back(
        series(participant_curves[p], p == 0 ? "participants" : "", "lines lw 1 lc rgb '#aaaaaa'"));
  }
  f.series.push_back(
      series(population.mean, "population mean", "lines lw 3 lc rgb '" + ConditionColor(condition) + "'"));
  return f;
}

FigureSpec GrfPanel(const StudyMetrics& study, model::Task task, const std::string& title,
                    std::string* representative) {
  FigureSpec g;
  g.title = title;
  g.xlabel = "GRF x (N)";
  g.ylabel = "GRF y (N)";
  g.equal_axes = true;
  g.key = "outside right top vertical";  // the legend beside the plot, never over the samples
  const auto gt = study.grf.find(task);
  if (gt == study.grf.end()) return g;
  // Every condition's dots first, then every ellipse over them, so no condition's dots hide
  // another's ellipse (HOnly's small one was drawn under NoComp's and Comp's samples).
  std::vector<Series> ellipses;
  for (std::size_t ci = 0; ci < study.conditions.size(); ++ci) {
    const model::Condition condition = study.conditions[ci];
    const auto it = gt->second.find(condition);
    if (it == gt->second.end()) continue;
    const GrfScatter& scatter = it->second;
    *representative = scatter.representative_participant;
    const std::string color = ConditionColor(condition);
    Series dots;
    dots.style = "points pt 7 ps 0.25 lc rgb '" + color + "'";
    const std::size_t stride = std::max<std::size_t>(1, scatter.representative.size() / kMaxScatterPoints + 1);
    for (std::size_t i = 0; i < scatter.representative.size(); i += stride) {
      dots.x.push_back(scatter.representative[i].x());
      dots.y.push_back(scatter.representative[i].y());
    }
    g.series.push_back(std::move(dots));
    if (scatter.ellipse) {
      ellipses.push_back(
          EllipseSeries(*scatter.ellipse, 120, Word(condition), "lines lw 3 lc rgb '" + color + "'"));
    }
  }
  for (Series& e : ellipses) g.series.push_back(std::move(e));
  return g;
}

std::string Join(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) out += (i ? (i + 1 == words.size() ? " and " : ", ") : "") + words[i];
  return out;
}

std::string Seconds(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

std::string ConditionColor(model::Condition condition) {
  switch (condition) {
    case model::Condition::kHOnly: return "#1f77b4";
    case model::Condition::kNoComp: return "#d62728";
    case model::Condition::kComp: return "#2ca02c";
  }
  return "#7f7f7f";
}

Series EllipseSeries(const PredictionEllipse& e, int n, const std::string& title, const std::string& style) {
  Series s;
  s.title = title;
  s.style = style;
  const double c = std::cos(e.orientation_rad), d = std::sin(e.orientation_rad);
  for (int i = 0; i <= n; ++i) {
    const double a = 2.0 * M_PI * (i % n) / n;
    const double u = e.semi_major * std::cos(a), v = e.semi_minor * std::sin(a);
    s.x.push_back(e.mean.x() + c * u - d * v);
    s.y.push_back(e.mean.y() + d * u + c * v);
  }
  return s;
}

std::vector<FigureSpec> StudyFigures(const StudyMetrics& study) {
  std::vector<FigureSpec> out;
  const std::size_t k = study.conditions.size();
  for (const model::Task t : study.tasks) {
    const std::string task = Word(t);
    FigureSpec f;
    f.name = task + "_fig3";
    f.title = Human(t) + " trials: CoM-SUP distance and horizontal GRF by condition";
    f.cols = static_cast<int>(std::max<std::size_t>(3, k));
    f.rows = 2;
    f.width_px = 420 * f.cols;
    f.height_px = 760;
    std::vector<double> durations;
    for (std::size_t ci = 0; ci < k; ++ci) f.panels.push_back(TimeCoursePanel(study, t, ci, &durations));
    // A-C on one y-axis, from 0 (a distance) to the largest value shown.
    std::vector<double> all{0.0};
    for (const FigureSpec& p : f.panels) {
      for (const Series& s : p.series) {
        all.insert(all.end(), s.y.begin(), s.y.end());
        all.insert(all.end(), s.y2.begin(), s.y2.end());
      }
    }
    for (FigureSpec& p : f.panels) p.yrange = PaddedRange(all);
    // Cells left empty so that D and E start the second row.
    const std::size_t d_cell = static_cast<std::size_t>(f.cols);
    for (std::size_t i = k; i < d_cell; ++i) f.panels.push_back(FigureSpec{});
    f.panels.push_back(MeansPanel(study, t, kComSup, Letter(k) + "  average CoM-SUP distance", "CoM-SUP distance"));
    std::string representative;
    f.panels.push_back(GrfPanel(study, t, Letter(k + 1) + "  horizontal GRF", &representative));
    const std::string abc = "A-" + Letter(k - 1);
    std::string span;
    if (!durations.empty()) {
      const auto [lo, hi] = std::minmax_element(durations.begin(), durations.end());
      span = " (the trials lasted " + Seconds(*lo) + "-" + Seconds(*hi) + " s)";
    }
    f.caption =
        Human(t) + " trials. " + abc + ": CoM-SUP distance over the trial in the " +
        Join(Words(study.conditions)) +
        " conditions for each participant (thin lines: mean over the participant's " +
        "trials) and the population average (thick line: mean over the participants); time is normalised " +
        "to % of each trial's duration" + span +
        ", so a shorter trial does not end inside the average; each " +
        "mean is over the curves with a value at that time (an occluded stretch of one trial does not cut " +
        "the line); band: \u00b11 SD over the participants; one y-axis, mm. " + Letter(k) +
        ": average CoM-SUP distance per participant (mean of its trials' means) in each condition; thick: " +
        "mean over participants; " + kBrackets + " " + Letter(k + 1) +
        ": horizontal ground reaction force on the body (the negative of the plates' summed Fx, Fy), equal " +
        "axes; dots: every sample of the representative participant " + representative +
        " (thinned to at most 1000 per condition); ellipses: " +
        std::to_string(static_cast<int>(std::lround(100.0 * study.params.ellipse_level))) +
        " % prediction ellipse of all samples of all participants in the condition.";
    out.push_back(std::move(f));
  }
  FigureSpec g;
  g.name = "cop_sup_fig4";
  g.title = "CoP-SUP distance by condition";
  g.cols = static_cast<int>(std::max<std::size_t>(1, study.tasks.size()));
  g.width_px = 480 * g.cols;
  g.height_px = 420;
  std::vector<std::string> parts;
  std::vector<double> all{0.0};
  for (std::size_t ti = 0; ti < study.tasks.size(); ++ti) {
    g.panels.push_back(MeansPanel(study, study.tasks[ti], kCopSup, Letter(ti) + "  " + Human(study.tasks[ti]),
                                  "CoP-SUP distance"));
    for (const Series& s : g.panels.back().series) all.insert(all.end(), s.y.begin(), s.y.end());
    for (const Label& l : g.panels.back().labels) all.push_back(l.y);
    parts.push_back(Letter(ti) + " " + Human(study.tasks[ti]));
  }
  for (FigureSpec& p : g.panels) p.yrange = PaddedRange(all);
  g.caption = "CoP-SUP distance. Average distance over each trial for every participant (mean of its trials' means) " +
              std::string("in each condition, ") + Join(parts) + " trials; thick: mean over participants; one y-axis, mm; " +
              kBrackets;
  if (!study.tasks.empty()) out.push_back(std::move(g));
  return out;
}

}  // namespace slb::analysis
