// The figures as data (analysis/figures): time normalisation against closed forms, the
// population mean of trials of different lengths (4.7, 5.4, 6.1, 7.5 s, as the lateral NoComp
// trials that made the absolute-time mean jump) without a step where a trial ends, panels A-C on
// one y-axis in mm, the GRF panel with the same range on both axes, and a tiny study (one
// participant, one trial per condition: single points and constant curves) rendered by gnuplot
// without a single message on its stderr (no "empty y range" warning; what gnuplot says is
// collected, never printed).
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "tests/support/test_files.h"
#include "analysis/figures/study_figures.h"
#include "analysis/metrics/time_normalise.h"
#include "analysis/stats/results_text.h"
#include "model/study.h"
#include "tests/analysis_report/report_fixture.h"

namespace slb::analysis {
namespace {

constexpr double kFs = 100.0;

// What ComputeStudy keeps of a trial for the figures: its normalised CoM-SUP curve and span.
TrialRecord Reduced(TrialRecord t) {
  t.com_sup_normalised = NormaliseTime(t.series.t_s, t.series.com_sup_m);
  t.span_s = t.series.t_s.back() - t.series.t_s.front();
  return t;
}

// CoM-SUP of a trial of `duration_s`: 20 mm + 30 mm x (fraction of the trial) + offset.
TrialRecord Trial(const std::string& pid, model::Condition condition, double duration_s, double offset_m) {
  TrialRecord t;
  t.participant = pid;
  t.task = model::Task::kLateralBow;
  t.condition = condition;
  const int frames = static_cast<int>(std::lround(duration_s * kFs)) + 1;
  for (int k = 0; k < frames; ++k) {
    const double time = k / kFs;
    t.series.t_s.push_back(time);
    t.series.com_sup_m.push_back(0.020 + 0.030 * time / duration_s + offset_m);
  }
  t.series.frames = frames;
  return Reduced(t);
}

StudyMetrics Study(const std::vector<double>& durations) {
  StudyMetrics s;
  s.tasks = {model::Task::kLateralBow};
  s.conditions = {model::Condition::kHOnly, model::Condition::kNoComp, model::Condition::kComp};
  for (std::size_t i = 0; i < durations.size(); ++i) {
    const std::string pid = "P" + std::to_string(i / 2 + 1);
    s.trials.push_back(Trial(pid, model::Condition::kNoComp, durations[i], 0.002 * static_cast<double>(i / 2)));
    s.means[model::Task::kLateralBow][kComSup][pid][model::Condition::kNoComp] = 0.035 + 0.002 * static_cast<double>(i / 2);
  }
  for (const auto& t : s.trials) {
    if (std::find(s.participants.begin(), s.participants.end(), t.participant) == s.participants.end())
      s.participants.push_back(t.participant);
  }
  return s;
}

const Series* Find(const FigureSpec& panel, const std::string& title) {
  for (const Series& s : panel.series) {
    if (s.title == title) return &s;
  }
  return nullptr;
}

TEST(TimeNormaliseTest, ResamplesLinearlyAndNeverBridgesAGap) {
  const std::vector<double> t{0.0, 0.1, 0.2, 0.3, 0.4};
  const std::vector<double> v{0.0, 1.0, 2.0, std::nan(""), 4.0};
  const std::vector<double> u = NormaliseTime(t, v, 9);  // every 12.5 % = 0.05 s
  ASSERT_EQ(u.size(), 9u);
  EXPECT_DOUBLE_EQ(u[0], 0.0);
  EXPECT_NEAR(u[1], 0.5, 1e-12);
  EXPECT_NEAR(u[4], 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(u[5]));  // between 2.0 and the NaN
  EXPECT_TRUE(std::isnan(u[6]));  // the NaN frame itself
  EXPECT_TRUE(std::isnan(u[7]));
  EXPECT_DOUBLE_EQ(u[8], 4.0);  // the last frame
  // The mean over the curves with a value: 2, 2 (one curve), 4; SD sqrt(2) where two values.
  const PointwiseStats m = MeanOfAvailable({{1.0, 2.0, 3.0}, {3.0, std::nan(""), 5.0}});
  EXPECT_DOUBLE_EQ(m.mean[0], 2.0);
  EXPECT_DOUBLE_EQ(m.mean[1], 2.0);
  EXPECT_DOUBLE_EQ(m.mean[2], 4.0);
  EXPECT_DOUBLE_EQ(m.sd[0], std::sqrt(2.0));
  EXPECT_TRUE(std::isnan(m.sd[1]));
  EXPECT_EQ(m.n, (std::vector<int>{2, 1, 2}));
  EXPECT_TRUE(std::isnan(MeanOfAvailable({{std::nan("")}}).mean[0]));
  EXPECT_TRUE(std::isnan(NormaliseTime({0.0}, {1.0}, 5)[0]));
}

TEST(StudyFiguresTest, PopulationMeanHasNoStepWhereATrialEnds) {
  // Two trials per participant: P1 4.7 and 5.4 s, P2 6.1 and 7.5 s.
  const StudyMetrics study = Study({4.7, 5.4, 6.1, 7.5});
  const std::vector<FigureSpec> figures = StudyFigures(study);
  ASSERT_EQ(figures.size(), 2u);  // lateral_bow_fig3 and cop_sup_fig4
  const FigureSpec& fig3 = figures[0];
  EXPECT_EQ(fig3.name, "lateral_bow_fig3");
  ASSERT_EQ(fig3.panels.size(), 5u);  // A-C, D, E
  const FigureSpec& b = fig3.panels[1];
  EXPECT_EQ(b.title.substr(0, 1), "B");
  EXPECT_NE(b.ylabel.find("(mm)"), std::string::npos);
  const Series* mean = Find(b, "population mean");
  ASSERT_NE(mean, nullptr);
  ASSERT_EQ(mean->y.size(), static_cast<std::size_t>(kNormalisedPoints));
  // Closed form: the mean over participants of 20 + 30 u + offset (offsets 0 and 2 mm), mm.
  double largest_step = 0.0;
  for (std::size_t i = 0; i < mean->y.size(); ++i) {
    const double u = mean->x[i] / 100.0;
    ASSERT_TRUE(std::isfinite(mean->y[i])) << i;
    EXPECT_NEAR(mean->y[i], 20.0 + 30.0 * u + 1.0, 1e-9) << "at " << mean->x[i] << " %";
    if (i > 0) largest_step = std::max(largest_step, std::abs(mean->y[i] - mean->y[i - 1]));
  }
  // 30 mm over 200 steps: 0.15 mm per step, everywhere (in absolute time the mean dropped by
  // ~9 mm at 4.7 s, where the first trial ended).
  EXPECT_NEAR(largest_step, 30.0 / (kNormalisedPoints - 1), 1e-9);
  EXPECT_NE(fig3.caption.find("% of each trial"), std::string::npos);
  EXPECT_NE(fig3.caption.find("4.7-7.5 s"), std::string::npos) << fig3.caption;
}

// Issue 25 item 6: the population mean is a continuous line wherever a participant has data.
// P1's trial is occluded from 30 to 40 % of the trial (NaN); P2's is complete. The mean is finite
// at every point (P2 alone inside the gap: its closed form 20 + 30 u + 2 mm there), and the
// +-1 SD band has its closed form |offset difference| / sqrt(2) = sqrt(2) mm outside the gap.
TEST(StudyFiguresTest, ThePopulationMeanIsContinuousWhereDataExistWithItsBand) {
  StudyMetrics study = Study({6.0, 6.0});
  TrialRecord occluded = Trial("P0", model::Condition::kNoComp, 6.0, 0.0);
  for (std::size_t k = 0; k < occluded.series.t_s.size(); ++k) {
    const double u = occluded.series.t_s[k] / 6.0;
    if (u >= 0.30 && u <= 0.40) occluded.series.com_sup_m[k] = std::nan("");
  }
  study.trials = {Reduced(occluded), Trial("P1", model::Condition::kNoComp, 6.0, 0.002)};
  study.participants = {"P0", "P1"};
  const std::vector<FigureSpec> figures = StudyFigures(study);
  const FigureSpec& b = figures[0].panels[1];
  const Series* mean = Find(b, "population mean");
  ASSERT_NE(mean, nullptr);
  ASSERT_EQ(mean->y.size(), static_cast<std::size_t>(kNormalisedPoints));
  int alone = 0;
  for (std::size_t i = 0; i < mean->y.size(); ++i) {
    const double u = mean->x[i] / 100.0;
    ASSERT_TRUE(std::isfinite(mean->y[i])) << "the mean line is cut at " << mean->x[i] << " %";
    const bool in_gap = u > 0.30 - 1e-9 && u < 0.40 + 1e-9;
    if (in_gap) ++alone;
    EXPECT_NEAR(mean->y[i], 20.0 + 30.0 * u + (in_gap ? 2.0 : 1.0), 1e-6) << "at " << mean->x[i] << " %";
  }
  EXPECT_GT(alone, 15);  // the gap lies on about 20 of the 201 points
  const Series* band = Find(b, "\u00b11 SD");
  ASSERT_NE(band, nullptr);
  ASSERT_EQ(band->y2.size(), band->y.size());
  EXPECT_NEAR(band->y2[0] - band->y[0], 2.0 * std::sqrt(2.0), 1e-6);  // mean +- SD, SD of {a, a + 2} mm
  EXPECT_NE(b.series.back().title, "\u00b11 SD") << "the band is drawn behind the lines";
  EXPECT_EQ(b.series.back().title, "population mean") << "the mean is drawn on top";
}

// Issue 25 item 6: every ellipse is drawn over every condition's dots (HOnly's small ellipse was
// hidden under the later conditions' samples), and the legends lie outside the data.
TEST(StudyFiguresTest, EveryEllipseIsDrawnOverAllDotsAndLegendsAreOutside) {
  StudyMetrics study = Study({6.0, 6.0});
  for (const model::Condition c : {model::Condition::kHOnly, model::Condition::kNoComp}) {
    std::vector<Eigen::Vector2d> grf;
    const double scale = c == model::Condition::kHOnly ? 1.0 : 20.0;
    for (int i = 0; i < 50; ++i) grf.emplace_back(scale * std::sin(0.3 * i), scale * std::cos(0.7 * i));
    study.grf[model::Task::kLateralBow][c].representative = grf;
    study.grf[model::Task::kLateralBow][c].representative_participant = "P1";
    study.grf[model::Task::kLateralBow][c].ellipse = FitPredictionEllipse(grf);
  }
  const std::vector<FigureSpec> figures = StudyFigures(study);
  const FigureSpec& e = figures[0].panels[4];
  ASSERT_EQ(e.series.size(), 4u);  // two conditions' dots, then their ellipses
  EXPECT_TRUE(e.series[0].title.empty());
  EXPECT_TRUE(e.series[1].title.empty());
  EXPECT_EQ(e.series[2].title, "HOnly");
  EXPECT_EQ(e.series[3].title, "NoComp");
  EXPECT_EQ(e.key.rfind("outside", 0), 0u) << e.key;
  for (int p = 0; p < 4; ++p) EXPECT_EQ(figures[0].panels[p].key.rfind("outside", 0), 0u) << p;
}

TEST(StudyFiguresTest, PanelsShareOneAxisInMillimetresAndTheGrfIsSquare) {
  StudyMetrics study = Study({4.7, 5.4, 6.1, 7.5});
  study.trials.push_back(Trial("P1", model::Condition::kComp, 6.0, -0.015));  // a lower curve in C
  std::vector<Eigen::Vector2d> grf;
  for (int i = 0; i < 50; ++i) grf.emplace_back(20.0 * std::sin(0.3 * i), 2.0 * std::cos(0.7 * i));
  study.grf[model::Task::kLateralBow][model::Condition::kComp].representative = grf;
  study.grf[model::Task::kLateralBow][model::Condition::kComp].representative_participant = "P1";
  study.grf[model::Task::kLateralBow][model::Condition::kComp].ellipse = FitPredictionEllipse(grf);
  const FigureSpec fig3 = StudyFigures(study)[0];
  for (int p = 0; p < 3; ++p) {
    ASSERT_TRUE(fig3.panels[p].yrange.has_value()) << p;
    EXPECT_EQ(fig3.panels[p].yrange->lo, fig3.panels[0].yrange->lo);
    EXPECT_EQ(fig3.panels[p].yrange->hi, fig3.panels[0].yrange->hi);
  }
  // From 0 to the largest value shown, padded by 5 %: the top of NoComp's band at 100 %, the mean
  // of 50 and 52 mm plus their SD, 51 + sqrt(2) mm (above P2's own 52 mm).
  const double top = 51.0 + std::sqrt(2.0);
  EXPECT_NEAR(fig3.panels[0].yrange->hi, top + 0.05 * top, 1e-9);
  EXPECT_NEAR(fig3.panels[0].yrange->lo, -0.05 * top, 1e-9);
  EXPECT_EQ(fig3.panels[3].ylabel, "CoM-SUP distance (mm)");
  EXPECT_NEAR(Find(fig3.panels[3], "mean")->y[1], 36.0, 1e-9);  // (35 + 37) / 2 mm
  const FigureSpec& e = fig3.panels[4];
  EXPECT_TRUE(e.equal_axes);
  // The drawn ranges: the same interval on x and y, and equal unit lengths.
  const std::string script = GnuplotScript(fig3, 0);
  const std::size_t at = script.find(e.title);
  ASSERT_NE(at, std::string::npos);
  const std::string panel = script.substr(at);
  std::smatch x, y;
  ASSERT_TRUE(std::regex_search(panel, x, std::regex("set xrange \\[([^\\]]*)\\]")));
  ASSERT_TRUE(std::regex_search(panel, y, std::regex("set yrange \\[([^\\]]*)\\]")));
  EXPECT_EQ(x[1], y[1]);
  EXPECT_NE(panel.find("set size ratio -1"), std::string::npos);
  const Range r = PaddedRange(e.series[0].x);
  EXPECT_LT(r.lo, -19.0);  // the x extent (±20 N) sets both ranges
}

// Issue 25 item 6: significance brackets on the condition panels (Fig. 3 D, Fig. 4) from the
// Holm-adjusted post-hoc tests. 8 participants: CoM-SUP in HOnly 10-17 mm below NoComp for every one
// (exact two-sided signed-rank p = 2 / 2^8, the smallest of the three, so Holm's p = 3 x 2 / 2^8 =
// 0.0234: significant), Comp scattered above and below both (differences of both signs: not); for
// CoP-SUP, Comp below NoComp for every one. One bracket each, between those two conditions, with
// the adjusted p on it; none for the other pairs.
TEST(StudyFiguresTest, ASignificantPairGetsABracketAndTheOthersDoNot) {
  StudyMetrics study;
  study.tasks = {model::Task::kLateralBow};
  study.conditions = {model::Condition::kHOnly, model::Condition::kNoComp, model::Condition::kComp};
  const double honly[8] = {10, 11, 12, 13, 14, 15, 16, 17};
  const double comp[8] = {5, 30, 8, 35, 9, 28, 12, 40};
  for (int i = 0; i < 8; ++i) {
    const std::string pid = "P" + std::to_string(i + 1);
    study.participants.push_back(pid);
    auto& com = study.means[model::Task::kLateralBow][kComSup][pid];
    com[model::Condition::kHOnly] = 1e-3 * honly[i];
    com[model::Condition::kNoComp] = 1e-3 * (honly[i] + 10.0 + i);  // distinct differences: the exact test
    com[model::Condition::kComp] = 1e-3 * comp[i];
    auto& cop = study.means[model::Task::kLateralBow][kCopSup][pid];
    cop[model::Condition::kHOnly] = 1e-3 * comp[i];
    cop[model::Condition::kNoComp] = 1e-3 * (honly[i] + 10.0 + i);
    cop[model::Condition::kComp] = 1e-3 * honly[i];
  }
  const double holm = 3.0 * 2.0 / 256.0;
  const std::vector<FigureSpec> figures = StudyFigures(study);
  ASSERT_EQ(figures.size(), 2u);
  const std::pair<const FigureSpec*, std::pair<double, double>> panels[] = {{&figures[0].panels[3], {1.0, 2.0}},
                                                                            {&figures[1].panels[0], {2.0, 3.0}}};
  for (const auto& [panel, pair] : panels) {
    SCOPED_TRACE(panel->title);
    std::vector<const Series*> brackets;
    for (const Series& ser : panel->series) {
      if (ser.style == "lines lw 1.5 lc rgb '#000000'") brackets.push_back(&ser);
    }
    ASSERT_EQ(brackets.size(), 1u) << "one significant pair, one bracket";
    EXPECT_EQ(brackets[0]->title, "Holm-adjusted Wilcoxon p < .05");
    EXPECT_EQ(brackets[0]->x, (std::vector<double>{pair.first, pair.first, pair.second, pair.second}));
    const double bar = brackets[0]->y[1];
    for (const Series& ser : panel->series) {
      for (double y : ser.y) {
        if (&ser != brackets[0] && std::isfinite(y)) {
          EXPECT_LT(y, bar) << "the bracket is above the data";
        }
      }
    }
    ASSERT_EQ(panel->labels.size(), 1u);
    EXPECT_EQ(panel->labels[0].text, "p " + FormatP(holm));
    EXPECT_EQ(panel->labels[0].text, "p = .023");
    EXPECT_DOUBLE_EQ(panel->labels[0].x, 0.5 * (pair.first + pair.second));
    EXPECT_GT(panel->labels[0].y, bar);
  }
  EXPECT_NE(figures[0].caption.find("Holm"), std::string::npos);
  EXPECT_NE(figures[1].caption.find("Holm"), std::string::npos);
  // The script draws the label, and the SVG shows it.
  const std::string script = GnuplotScript(figures[0], 0);
  EXPECT_NE(script.find("set label 2 'p = .023' at 1.5, "), std::string::npos) << script;
  slb::testing::ScratchDir dir;
  const std::vector<std::string> messages = RenderFigures(figures, dir.path());
  EXPECT_TRUE(messages.empty()) << messages.front();
  for (const char* name : {"lateral_bow_fig3.svg", "cop_sup_fig4.svg"}) {
    const std::string svg = testutil::ReadBytes(dir.path() / name);
    EXPECT_NE(svg.find("p = .023"), std::string::npos) << name;
  }
}

// No pair below alpha: no bracket, no label (4 participants cannot reach .05 after Holm).
TEST(StudyFiguresTest, NoSignificantPairNoBracket) {
  StudyMetrics study = Study({5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0});
  for (const std::string& pid : study.participants) {
    auto& com = study.means[model::Task::kLateralBow][kComSup][pid];
    com[model::Condition::kHOnly] = com[model::Condition::kNoComp] - 0.010;
    com[model::Condition::kComp] = com[model::Condition::kNoComp] + 0.010;
  }
  const FigureSpec& d = StudyFigures(study)[0].panels[3];
  for (const Series& ser : d.series) EXPECT_NE(ser.style, "lines lw 1.5 lc rgb '#000000'");
  EXPECT_TRUE(d.labels.empty());
}

TEST(StudyFiguresTest, ATinyStudyRendersWithoutGnuplotMessages) {
  StudyMetrics study = Study({5.0});  // one participant, one trial, one condition
  study.trials.push_back(Trial("P1", model::Condition::kHOnly, 5.0, 0.0));
  study.means[model::Task::kLateralBow][kCopSup]["P1"][model::Condition::kHOnly] = 0.01;
  study.grf[model::Task::kLateralBow][model::Condition::kHOnly].representative = {Eigen::Vector2d(1.0, 1.0)};  // a single dot
  study.grf[model::Task::kLateralBow][model::Condition::kHOnly].representative_participant = "P1";
  slb::testing::ScratchDir dir;
  const std::vector<std::string> messages = RenderFigures(StudyFigures(study), dir.path());
  EXPECT_TRUE(messages.empty()) << messages.front();
  EXPECT_GT(std::filesystem::file_size(dir.path() / "lateral_bow_fig3.png"), 1000u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / ".gnuplot_0.log"));
  // What gnuplot writes on stderr reaches the caller (here a wrapper that says something first).
  RenderOptions talkative;
  talkative.gnuplot = "sh -c 'echo \"warning: from gnuplot\" >&2; exec gnuplot'";
  const std::vector<std::string> said = RenderFigures(StudyFigures(study), dir.path(), talkative);
  ASSERT_EQ(said.size(), 2u);  // one per gnuplot process
  EXPECT_EQ(said.front(), "warning: from gnuplot");
}

}  // namespace
}  // namespace slb::analysis
