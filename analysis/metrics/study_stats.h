// Statistics of one task x metric over participants (paper section III): the per participant x
// condition means (study.h) of the participants that have every condition (complete cases),
//  - Shapiro-Wilk per condition (AS R94, as R),
//  - Friedman chi2 (df = k - 1), p and Kendall's W (as R friedman.test),
//  - post-hoc Wilcoxon signed-rank for every pair of conditions (R convention by default: exact
//    without ties/zeros when n < 50, else normal with tie and continuity correction), Holm-adjusted
//    over the pairs of this task x metric, with Cohen's d_av and d_z of a - b,
//  - effect sizes with 95 % CIs (analysis/stats/rank_effect_size.h): Kendall's W with a
//    percentile-bootstrap CI over the participants, the matched-pairs rank-biserial r of each pair
//    with its Fisher-z CI (as R effectsize).
// Post-hoc rows are computed for every pair; they are to be read only when Friedman p < alpha.
// Every test that cannot be computed (too few participants, all ties) records its reason; a sample
// too small for any exact Wilcoxon test to reach alpha is a warning (results_text.h).
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/metrics/study.h"
#include "analysis/stats/descriptives.h"
#include "analysis/stats/effect_size.h"
#include "analysis/stats/friedman.h"
#include "analysis/stats/rank_effect_size.h"
#include "analysis/stats/shapiro_wilk.h"
#include "analysis/stats/wilcoxon.h"

namespace slb::analysis {

inline constexpr double kAlpha = 0.05;

struct PosthocRow {
  model::Condition a{model::Condition::kHOnly}, b{model::Condition::kHOnly};
  std::optional<WilcoxonResult> wilcoxon;
  double p_holm{std::numeric_limits<double>::quiet_NaN()};
  std::optional<CohenDResult> cohen_d;
  std::optional<RankBiserialResult> rank_biserial;  // of a - b
  std::string error;
};

struct MetricStats {
  std::vector<model::Condition> conditions;
  std::vector<std::string> participants;  // complete cases, used by every test
  std::vector<std::string> incomplete;    // participants missing some condition (left out)
  std::map<model::Condition, Descriptives> descriptives;  // per condition, of the complete cases
  std::vector<std::string> warnings;                      // e.g. too few participants for the post-hoc tests
  std::map<model::Condition, ShapiroWilkResult> shapiro;
  std::map<model::Condition, std::string> shapiro_error;
  std::optional<FriedmanResult> friedman;
  std::string friedman_error;
  std::optional<BootstrapInterval> kendall_w_ci;
  std::string kendall_w_ci_error;
  std::vector<PosthocRow> posthoc;
};

MetricStats ComputeMetricStats(const ParticipantMeans& means, const std::vector<model::Condition>& conditions,
                               const WilcoxonOptions& options = {});

/// stats.json (see analysis/report/README.md): {"tasks": {task: {metric: {...}}}, "conventions": {...},
/// "parameters": {...}, "analysis_id": id or null, "excluded": [...]}. Metres.
nlohmann::json StatsJson(const StudyMetrics& study, std::optional<std::int64_t> analysis_id,
                         const WilcoxonOptions& options = {});

/// The conventions used, in words (also in stats.json "conventions").
nlohmann::json Conventions(const StudyMetrics& study, const WilcoxonOptions& options);

}  // namespace slb::analysis
