// The paper's figures from a study's metrics (analysis/metrics/study.h), per task:
//   <task>_com_sup_<condition>  Fig. 3A-C: CoM-SUP time course per participant (thin) and the
//                               population mean (thick), one figure per condition;
//   <task>_com_sup_means        Fig. 3D: per-participant CoM-SUP condition means (lines join a
//                               participant's conditions; thick: mean over participants);
//   <task>_grf                  Fig. 3E: horizontal GRF on the body, dots of the representative
//                               participant, 95 % prediction ellipse of the pooled samples;
//   <task>_cop_sup_means        Fig. 4: per-participant CoP-SUP condition means.
// Distances in m, forces in N, time in s from the trial start.
#pragma once

#include <vector>

#include "analysis/figures/figure.h"
#include "analysis/metrics/study.h"

namespace slb::analysis {

std::vector<FigureSpec> StudyFigures(const StudyMetrics& study);

/// Points on an ellipse (closed: the first point repeated), `n` segments.
Series EllipseSeries(const PredictionEllipse& e, int n, const std::string& title, const std::string& style);

/// A colour per condition (HOnly blue, NoComp red, Comp green, others from a palette).
std::string ConditionColor(const std::string& condition, int index);

}  // namespace slb::analysis
