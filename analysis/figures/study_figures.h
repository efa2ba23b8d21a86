// The paper's figures from a study's metrics (analysis/metrics/study.h), multi-panel like the
// paper's (section IV):
//   <task>_fig3      Fig. 3 of one task: A-C CoM-SUP time course per condition (thin: each
//                    participant's mean over its trials; thick: the population mean), time
//                    normalised to % of each trial (analysis/metrics/time_normalise.h), the panels on one shared
//                    y-axis; D per-participant CoM-SUP condition means (thick: mean over
//                    participants); E horizontal GRF on the body (dots: the representative
//                    participant; lines: 95 % prediction ellipse of the pooled samples), equal axes;
//   cop_sup_fig4     Fig. 4: per-participant CoP-SUP condition means, one panel per task.
// Distances in mm (as the report's tables), forces in N, time in % of the trial.
#pragma once

#include <vector>

#include "analysis/figures/figure.h"
#include "analysis/metrics/study.h"

namespace slb::analysis {

std::vector<FigureSpec> StudyFigures(const StudyMetrics& study);

/// Points on an ellipse (closed: the first point repeated), `n` segments.
Series EllipseSeries(const PredictionEllipse& e, int n, const std::string& title, const std::string& style);

/// A colour per condition: HOnly blue, NoComp red, Comp green.
std::string ConditionColor(model::Condition condition);

}  // namespace slb::analysis
