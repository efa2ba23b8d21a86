// The metrics of a whole study database: every completed trial (trials.status = 'completed'; of
// repeated completed attempts of the same task/condition/repetition the latest is used), its
// series and means (trial_metrics.h), and per participant x task x condition the mean of the
// per-trial means over the trials that were not excluded. Time courses (Fig. 3A-C): per
// participant and condition the mean over its trials at each frame index from the trial start
// (where at least one trial has a valid value), and the population mean over the participants'
// curves. Horizontal GRF (Fig. 3E): all valid samples of a task x condition pooled over trials and
// participants, with the 95 % prediction ellipse (analysis/stats/ellipse.h) of the pooled samples;
// the scatter dots of the first participant (by id) are kept as the representative one.
//
// Bounded memory (issue 25): the trials are read, reduced and freed one at a time (two at once
// with two reader threads), in the order above; what stays per trial is its TrialRecord without
// the per-frame series (the scalars, and the time-normalised CoM-SUP curve of Fig. 3A-C); the GRF
// ellipse is fitted from streamed moments (analysis/stats/ellipse.h ScatterMoments). A caller that
// needs the frames (the CSV export) sees each trial whole through a TrialVisitor, in that order.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/metrics/params.h"
#include "analysis/metrics/trial_metrics.h"
#include "analysis/stats/ellipse.h"
#include "model/study.h"
#include "store/database.h"

namespace slb::analysis {

struct TrialRecord {
  std::int64_t trial_id{0};
  std::string participant;
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  int repetition{0};
  int attempt{0};
  std::optional<double> duration_s;              // as stored, s
  std::optional<model::StopReason> stop_reason;  // as stored
  /// Whole while a TrialVisitor sees the trial; in StudyMetrics::trials only its scalars (counts,
  /// means, maxima, exclusions, fs_hz): the per-frame vectors are released once it is reduced.
  TrialSeries series;
  /// CoM-SUP at kNormalisedPoints fractions of the trial (time_normalise.h; empty for fewer than 2
  /// frames), m, and the trial's span t_last - t_first, s: what the figures draw.
  std::vector<double> com_sup_normalised;
  double span_s{0.0};
};

/// Called once per trial used, in StudyMetrics::trials' order, with the whole series, before it is
/// released (from one of ComputeStudy's reader threads, never two at once). An exception it throws
/// stops the computation and is ComputeStudy's.
using TrialVisitor = std::function<void(const TrialRecord&)>;

inline constexpr const char* kComSup = "com_sup";
inline constexpr const char* kCopSup = "cop_sup";

/// A time course sampled at t = k / fs (k = 0, 1, ...); NaN where no trial reaches or has data.
struct Curve {
  double fs_hz{100.0};
  std::vector<double> value;
};

struct GrfScatter {
  ScatterMoments pooled;                        // N, of every valid sample of the task x condition
  std::vector<Eigen::Vector2d> representative;  // N, the representative participant's samples
  std::string representative_participant;
  std::optional<PredictionEllipse> ellipse;     // from `pooled`; empty when it cannot be fitted
  std::string ellipse_error;
};

// Nested maps: tasks and conditions by the study vocabulary's enums (in its order), metrics
// (kComSup, kCopSup) and participants by name; words are made where they are written (stats.json,
// the report, the figures, the CSV tables).
using ConditionValues = std::map<model::Condition, double>;           // condition -> value
using ParticipantMeans = std::map<std::string, ConditionValues>;      // participant -> ...
struct StudyMetrics {
  MetricsParams params;
  std::vector<std::string> participants;     // by id
  std::vector<model::Task> tasks;            // those with a trial, in the vocabulary's order
  std::vector<model::Condition> conditions;  // those with a trial, in the vocabulary's order
  std::vector<TrialRecord> trials;
  // means[task][metric][participant][condition], metric kComSup / kCopSup, m.
  std::map<model::Task, std::map<std::string, ParticipantMeans>> means;
  // trials used per [task][metric][participant][condition]
  std::map<model::Task, std::map<std::string, std::map<std::string, std::map<model::Condition, int>>>> counts;
  // curves[task][metric][condition][participant]; population mean under participant "".
  std::map<model::Task, std::map<std::string, std::map<model::Condition, std::map<std::string, Curve>>>> curves;
  std::map<model::Task, std::map<model::Condition, GrfScatter>> grf;  // [task][condition]
  std::vector<std::string> notes;  // excluded trials and metrics, with the reason
  /// Trials left out because their data do not verify (DamagedTrials::kLeaveOut), each with the
  /// store's reason (trial, stream, what differs); also in `notes`.
  std::vector<std::string> damaged;
};

/// What ComputeStudy does with a trial whose streams are not the ones committed (store/digests.h).
enum class DamagedTrials {
  kRefuse,    // throw: the store's message names the file, the trial and the stream
  kLeaveOut,  // leave the trial out and list it in StudyMetrics::damaged
};

/// Reads every completed trial of `db` (each stream checked against its digest) and computes the
/// study's metrics with `params`, trial by trial (the file comment); `visit`, when given, sees
/// each trial used whole. A trial that fails stops the reading of those not yet read; the failing
/// trial first in the study's order among those read is thrown (the store's message, naming it).
StudyMetrics ComputeStudy(store::Database* db, const MetricsParams& params,
                          DamagedTrials damaged = DamagedTrials::kRefuse, const TrialVisitor& visit = {});

/// The per-trial rows of one trial series ("com_sup_mean_m", "cop_sup_mean_m", "com_valid_fraction",
/// ...) and the per participant x condition rows, as analysis_results for `analysis_id`.
std::vector<store::AnalysisResult> ResultRows(const StudyMetrics& study, std::int64_t analysis_id);

/// Orders names: `preferred` first (in that order, when present), the rest alphabetically.
std::vector<std::string> OrderNames(const std::vector<std::string>& names, const std::vector<std::string>& preferred);

}  // namespace slb::analysis
