#include "analysis/metrics/study_stats.h"

#include <cmath>

#include "analysis/stats/holm.h"
#include "analysis/stats/results_text.h"
#include "common/error.h"

namespace slb::analysis {
namespace {

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string Word(model::Condition c) { return std::string(model::ConditionName(c)); }

}  // namespace

MetricStats ComputeMetricStats(const ParticipantMeans& means, const std::vector<model::Condition>& conditions,
                               const WilcoxonOptions& options) {
  MetricStats out;
  out.conditions = conditions;
  for (const auto& [pid, by_condition] : means) {
    bool complete = true;
    for (const auto& c : conditions) complete = complete && by_condition.count(c) && std::isfinite(by_condition.at(c));
    (complete ? out.participants : out.incomplete).push_back(pid);
  }
  std::vector<std::vector<double>> columns;
  for (const auto& c : conditions) {
    std::vector<double> column;
    for (const auto& pid : out.participants) column.push_back(means.at(pid).at(c));
    columns.push_back(column);
    if (!column.empty()) out.descriptives[c] = Describe(column);
    try {
      out.shapiro[c] = ShapiroWilk(column);
    } catch (const Error& e) {
      out.shapiro_error[c] = e.what();
    }
  }
  try {
    out.friedman = Friedman(columns);
  } catch (const Error& e) {
    out.friedman_error = e.what();
  }
  if (out.friedman) {
    try {
      out.kendall_w_ci = KendallWBootstrapCi(columns);
    } catch (const Error& e) {
      out.kendall_w_ci_error = e.what();
    }
  }
  const std::string small = SmallSampleWarning(static_cast<int>(out.participants.size()), kAlpha);
  if (!small.empty() && conditions.size() > 1) out.warnings.push_back(small);
  std::vector<double> p;
  std::vector<std::size_t> tested;
  for (std::size_t i = 0; i < conditions.size(); ++i) {
    for (std::size_t j = i + 1; j < conditions.size(); ++j) {
      PosthocRow row;
      row.a = conditions[i];
      row.b = conditions[j];
      try {
        row.wilcoxon = WilcoxonSignedRank(columns[i], columns[j], options);
        p.push_back(row.wilcoxon->p);
        tested.push_back(out.posthoc.size());
        row.rank_biserial = MatchedPairsRankBiserial(*row.wilcoxon);
      } catch (const Error& e) {
        row.error = e.what();
      }
      try {
        row.cohen_d = CohenDPaired(columns[i], columns[j]);
      } catch (const Error& e) {
        row.error += (row.error.empty() ? "" : "; ") + std::string(e.what());
      }
      out.posthoc.push_back(std::move(row));
    }
  }
  if (!p.empty()) {
    const std::vector<double> adjusted = HolmAdjust(p);
    for (std::size_t k = 0; k < tested.size(); ++k) out.posthoc[tested[k]].p_holm = adjusted[k];
  }
  return out;
}

nlohmann::json Conventions(const StudyMetrics& study, const WilcoxonOptions& options) {
  const MetricsParams& p = study.params;
  nlohmann::json c;
  c["units"] = "stats.json: metres for distances, newtons for forces, seconds for time (the report's tables and figures: mm)";
  c["filter"] = "Butterworth low-pass, order " + std::to_string(p.order) + ", cutoff " + nlohmann::json(p.cutoff_hz).dump() +
                " Hz, zero-phase (forward-backward, filtfilt), " + PadConventionName(p.pad) +
                " padding; applied to each marker coordinate and to each plate's F and M before SUP, CoM and CoP "
                "are derived; arm joints are linearly interpolated onto the mocap times and not filtered";
  c["occlusions"] = "a frame whose needed markers are occluded is dropped from the metric (never interpolated); "
                    "each run of visible samples is filtered separately; runs no longer than the filter padding are "
                    "dropped; a trial metric with fewer than " + nlohmann::json(100.0 * p.min_valid_fraction).dump() +
                    "% valid frames (of the frames its duration implies at the mocap rate, or of those present when more) "
                    "is excluded and listed in \"excluded\"";
  c["com"] = "system CoM: trunk + legs (Winter), backpack fixed parts with the trunk, arms' moving links from "
             "arm_status; backpack and arms not counted in conditions without backpack";
  c["means"] = "per-trial mean over valid frames; per participant x condition the mean over its completed trials";
  c["shapiro"] = "Shapiro-Wilk, Royston AS R94 (as R shapiro.test)";
  c["friedman"] = "Friedman chi2 with tie correction, df = k - 1, Kendall's W = chi2 / (n (k - 1)) (as R friedman.test); "
                  "complete cases only";
  c["wilcoxon"] = std::string(WilcoxonConventionName(options.convention)) +
                  (options.convention == WilcoxonConvention::kR
                       ? ": R wilcox.test(paired = TRUE): zeros dropped, exact when n < 50 without ties or zeros, "
                         "otherwise normal approximation with tie and continuity correction; v = W+ of a - b"
                       : ": SciPy 1.10 wilcoxon defaults; v = W+ of a - b") +
                  "; differences within " + nlohmann::json(options.tie_rel_tol).dump() +
                  " x the largest |value| are zeros / ties";
  c["p_holm"] = "Holm step-down adjustment over the post-hoc pairs of one task x metric (R p.adjust 'holm')";
  c["cohen_d"] = "d_av = (mean a - mean b) / sqrt((s_a^2 + s_b^2) / 2) (pingouin paired); d_z = mean(a - b) / SD(a - b)";
  const BootstrapOptions boot;
  c["effect_sizes"] =
      "Friedman: Kendall's W, 95% CI by percentile bootstrap over participants (B = " + std::to_string(boot.resamples) +
      " resamples of the participants with replacement, std::mt19937_64 seed " + std::to_string(boot.seed) +
      ", type-7 quantiles; as rcompanion::kendallW); Wilcoxon pairs: matched-pairs rank-biserial r = (W+ - W-) / "
      "(W+ + W-) of a - b over the non-zero differences, 95% CI tanh(atanh(r) +- 1.96 SE), SE = sqrt((2n^3 + 3n^2 + n) "
      "/ 6) / (n (n + 1) / 2) (as R effectsize::rank_biserial, paired); at |r| = 1 that interval is the point";
  c["alpha"] = kAlpha;
  c["posthoc"] = "computed for every pair; read only when the Friedman test is significant";
  c["grf"] = "horizontal ground reaction force on the body = -(sum over plates of the stored Fx, Fy), N";
  c["ellipse"] = nlohmann::json(100.0 * p.ellipse_level).dump() +
                 "% prediction ellipse (Schubert & Kirchner 2014) of all valid GRF samples of a task x condition, "
                 "pooled over trials and participants; covariance with divisor n - 1";
  return c;
}

nlohmann::json StatsJson(const StudyMetrics& study, std::optional<std::int64_t> analysis_id,
                         const WilcoxonOptions& options) {
  nlohmann::json root;
  root["analysis_id"] = analysis_id ? nlohmann::json(*analysis_id) : nlohmann::json(nullptr);
  root["parameters"] = study.params.ToJson();
  root["conventions"] = Conventions(study, options);
  root["participants"] = study.participants;
  std::vector<std::string> conditions;
  for (const model::Condition c : study.conditions) conditions.push_back(Word(c));
  root["conditions"] = conditions;
  root["excluded"] = study.notes;
  nlohmann::json tasks = nlohmann::json::object();
  for (const model::Task task : study.tasks) {
    nlohmann::json t = nlohmann::json::object();
    for (const char* metric : {kComSup, kCopSup}) {
      ParticipantMeans means;
      if (study.means.count(task) && study.means.at(task).count(metric)) means = study.means.at(task).at(metric);
      const MetricStats s = ComputeMetricStats(means, study.conditions, options);
      nlohmann::json m;
      nlohmann::json jm = nlohmann::json::object();
      for (const auto& [pid, by_condition] : means) {
        for (const auto& [condition, v] : by_condition) jm[pid][Word(condition)] = Number(v);
      }
      m["means"] = jm;
      m["n"] = s.participants.size();
      m["participants"] = s.participants;
      m["incomplete_participants"] = s.incomplete;
      if (s.friedman) {
        m["friedman"] = {{"chi2", s.friedman->chi2}, {"df", s.friedman->df}, {"p", s.friedman->p},
                         {"kendall_w", s.friedman->kendall_w}, {"n", s.friedman->n}, {"k", s.friedman->k},
                         {"rank_sums", s.friedman->rank_sums}, {"significant", s.friedman->p < kAlpha}};
        if (s.kendall_w_ci) {
          m["friedman"]["kendall_w_ci"] = {s.kendall_w_ci->ci.low, s.kendall_w_ci->ci.high};
          m["friedman"]["kendall_w_ci_resamples"] = s.kendall_w_ci->resamples;
          m["friedman"]["kendall_w_ci_undefined"] = s.kendall_w_ci->undefined;
        } else {
          m["friedman"]["kendall_w_ci"] = nullptr;
          m["friedman"]["kendall_w_ci_error"] = s.kendall_w_ci_error;
        }
      } else {
        m["friedman"] = {{"error", s.friedman_error}};
      }
      nlohmann::json posthoc = nlohmann::json::array();
      for (const PosthocRow& r : s.posthoc) {
        nlohmann::json row{{"a", Word(r.a)}, {"b", Word(r.b)}};
        row["v"] = r.wilcoxon ? Number(r.wilcoxon->v) : nlohmann::json(nullptr);
        row["p"] = r.wilcoxon ? Number(r.wilcoxon->p) : nlohmann::json(nullptr);
        row["p_holm"] = Number(r.p_holm);
        row["method"] = r.wilcoxon ? nlohmann::json(r.wilcoxon->method) : nlohmann::json(nullptr);
        row["d_av"] = r.cohen_d ? Number(r.cohen_d->d_av) : nlohmann::json(nullptr);
        row["d_z"] = r.cohen_d ? Number(r.cohen_d->d_z) : nlohmann::json(nullptr);
        row["r_rb"] = r.rank_biserial ? Number(r.rank_biserial->r) : nlohmann::json(nullptr);
        row["r_rb_ci"] = r.rank_biserial ? nlohmann::json{r.rank_biserial->ci.low, r.rank_biserial->ci.high}
                                         : nlohmann::json(nullptr);
        if (r.rank_biserial && r.rank_biserial->degenerate) row["r_rb_ci_degenerate"] = true;
        if (!r.error.empty()) row["error"] = r.error;
        posthoc.push_back(std::move(row));
      }
      m["posthoc"] = posthoc;
      nlohmann::json shapiro = nlohmann::json::object();
      for (const auto& c : study.conditions) {
        if (s.shapiro.count(c)) {
          const auto& w = s.shapiro.at(c);
          shapiro[Word(c)] = {{"w", w.w}, {"p", w.p}, {"n", w.n}};
        } else {
          shapiro[Word(c)] = {{"error", s.shapiro_error.count(c) ? s.shapiro_error.at(c) : "no data"}};
        }
      }
      m["shapiro"] = shapiro;
      nlohmann::json descriptives = nlohmann::json::object();
      for (const auto& [c, d] : s.descriptives) {
        descriptives[Word(c)] = {{"n", d.n}, {"mean", d.mean}, {"sd", Number(d.sd)}, {"median", d.median},
                           {"q1", d.q1}, {"q3", d.q3}};
      }
      m["descriptives"] = descriptives;
      m["warnings"] = s.warnings;
      t[metric] = std::move(m);
    }
    tasks[std::string(model::TaskName(task))] = std::move(t);
  }
  root["tasks"] = tasks;
  return root;
}

}  // namespace slb::analysis
