// A posterior predictive check of the virtual study (`slb simulate-study --vary`): D whole studies,
// each with the unvalidated parameters drawn uniformly from their ranges, run like one
// `slb simulate-study` each, analysed like `slb report` (analysis/metrics: per task x metric the
// condition means, Friedman, Holm-adjusted Wilcoxon post-hoc), and counted: how often each
// ordering of the conditions and each significant effect comes out. Nothing is fitted.
//
// Parameters are named <file>.<key path> with file "human" (data/sim/human.toml) or "lab"
// (data/sim/lab.toml) and the dotted TOML key, in that file's own units (its [units] table), e.g.
//   human.neural.delay=0.12:0.2, human.strength.ankle=1.5:3, lab.population.bend_bandwidth.mean=0.8:1.6
// A draw writes an overlay data directory (every data file linked, the two sim files rewritten with
// the drawn values) and loads it with the ordinary loaders, so a value out of a field's range is the
// loader's error naming the file and field.
//
// Determinism and shards: draw d's values come from Rng(DeriveSeed(S ^ kValueStream, d)) and its
// study seed is DeriveSeed(S ^ kStudyStream, d); a draw's result depends on (S, d) only. Shard K/N
// runs the draws d with d mod N = K - 1; MergeSweeps joins shard results into exactly the result of
// the unsharded run (same draws, same summary), refusing results of different sweeps or overlapping
// shards. A result file is written atomically (WriteSweepFile: a temporary file in the same
// directory, fsync, rename), so a task killed while writing leaves the old file or none, never half
// a JSON. Running the shards as a Slurm batch array: scripts/slurm-sweep, README "On a cluster".
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "studies/study_runner.h"

namespace slb::studies {

struct SweepParameter {
  std::string name;  // "human.neural.delay"
  double lo{0}, hi{0};
  bool operator==(const SweepParameter& other) const = default;
};

/// "P=LO:HI[,P=LO:HI...]"; throws slb::Error naming the bad item (unknown file prefix, LO > HI,
/// not a number, a parameter twice).
std::vector<SweepParameter> ParseVary(const std::string& text);

struct Shard {
  int index{1}, count{1};  // K/N, 1 <= K <= N
};
/// "K/N"; throws slb::Error.
Shard ParseShard(const std::string& text);

struct SweepRequest {
  int participants{10};
  int jobs{1};
  std::uint64_t seed{1};
  int draws{10};                        // 1 .. 10000
  std::vector<SweepParameter> vary;     // at least one
  Shard shard;
  std::filesystem::path work_dir;       // draw databases and overlays (created)
  bool keep_databases{false};           // keep each draw's study database (~100 MB per participant)
  std::filesystem::path protocol_path;  // empty: protocols/balance_study.toml
  std::filesystem::path data_dir;       // empty: slb::DataDir()
};

/// The drawn values of draw d (name -> value, the file's units).
std::vector<double> DrawValues(const SweepRequest& request, int draw);

/// Writes `dir` as an overlay of `data_dir`: every entry linked, sim/human.toml and sim/lab.toml
/// rewritten with `values` of `vary` set (each key must exist and be a number).
void WriteOverlay(const std::filesystem::path& data_dir, const std::vector<SweepParameter>& vary,
                  const std::vector<double>& values, const std::filesystem::path& dir);

/// One post-hoc pair (Holm-adjusted Wilcoxon) of a metric's outcome.
struct PairOutcome {
  model::Condition a{model::Condition::kHOnly}, b{model::Condition::kHOnly};
  double mean_diff_m{0};          // mean over the complete participants of (a - b), m
  std::optional<double> p_holm;   // none when the test could not be run
  bool significant{false};        // Holm p < alpha, counted only when Friedman is significant
};

/// The analysed outcome of one metric (com_sup, cop_sup) of one task of a study.
struct MetricOutcome {
  int n{0};                             // complete participants
  std::map<model::Condition, double> means;  // condition -> mean over them, m (NaN without participants)
  std::string ordering;                 // the conditions by mean, "<" ascending; empty without participants
  std::optional<double> friedman_p;     // none when Friedman could not be computed (then `error` says why)
  bool friedman_significant{false};
  std::optional<std::string> error;
  std::vector<PairOutcome> pairs;
};
/// outcome[task][metric] (metric: analysis::kComSup, kCopSup).
using StudyOutcomes = std::map<model::Task, std::map<std::string, MetricOutcome>>;

/// What one draw cost the process that ran it. Not in the sweep's file (which is the same however
/// the sweep was cut into shards): `slb simulate-study` prints it to the task's log.
struct DrawCost {
  double wall_s{0};       // monotonic clock, s
  double cpu_s{0};        // user + system time of all the process's threads during the draw, s
  double peak_rss_mb{0};  // the process's peak resident set so far (getrusage ru_maxrss), MiB: the
                          // draw's own peak for a process's first draw, an upper bound after
};

/// One draw of a sweep: its values, its study's seed and what came of the study.
struct SweepDraw {
  int index{0};
  std::uint64_t study_seed{0};
  std::map<std::string, double> values;  // parameter name -> drawn value, in its file's units
  std::optional<int> remaining;          // the study ran: its trials left undone
  std::optional<std::string> error;      // the study could not run (e.g. a loader refused a value)
  StudyOutcomes tasks;                   // empty when it could not run
  DrawCost cost;                         // measured, not written to the file
};

/// What a sweep is: two results merge only when their specs are equal.
struct SweepSpec {
  std::uint64_t seed{1};
  int participants{0}, draws{0};
  std::string protocol;  // the protocol's name
  std::vector<SweepParameter> parameters;
  bool operator==(const SweepSpec& other) const = default;
};

/// Per task and metric, how often each outcome came out over the draws.
struct MetricTally {
  int draws{0};
  std::map<std::string, int> orderings;   // ordering -> draws
  int friedman_significant{0};
  std::map<std::string, std::map<std::string, int>> pairs;  // "A vs B" -> {"A<B", "A>B", "ns"} -> draws
};
struct SweepTally {
  int draws{0}, failed{0};  // draws here; those whose study could not run
  bool complete{false};     // every draw of the spec is here
  std::map<model::Task, std::map<std::string, MetricTally>> tasks;  // [task][metric]
};

/// A sweep's (or a shard's, or a merge's) result.
struct SweepResult {
  SweepSpec spec;
  std::vector<std::string> shards;  // "K/N" of each shard it holds
  std::vector<SweepDraw> draws;     // by index
  SweepTally summary;

  /// {"kind": "slb-sweep", "spec": {seed, participants, draws, protocol, parameters[{name, lo, hi}]},
  /// "shards": ["K/N"], "draws": [{index, study_seed, values{}, remaining | error, tasks{task:
  /// {metric: {n, means{}, ordering, friedman_p, friedman_significant, error?, pairs[{a, b,
  /// mean_diff_m, p_holm, significant}]}}}}], "summary": {draws, failed, complete, tasks{task:
  /// {metric: {draws, orderings{}, friedman_significant, pairs{"A vs B": {"A<B", "A>B", "ns"}}}}}}}:
  /// the file `slb simulate-study --vary --out` writes (NaN and absent p as null).
  nlohmann::json ToJson() const;
  /// Reads that object back (a shard's file); throws slb::Error naming `what` and the field for
  /// anything else.
  static SweepResult FromJson(const nlohmann::json& j, const std::string& what);
};

/// The analysed outcome of one study database (analysis/metrics: per task x metric the condition
/// means, Friedman, Holm-adjusted Wilcoxon post-hoc; metres; orderings by the condition means over
/// complete participants).
StudyOutcomes StudyOutcome(const std::string& db_path);

/// Runs this shard's draws; `on_draw(draw)` after each (may be empty).
SweepResult RunSweep(const SweepRequest& request, const std::function<void(const SweepDraw&)>& on_draw);

/// Joins shard results of one sweep (equal specs, disjoint draws); the draws sorted by index and
/// the summary recomputed. Throws slb::Error on a different spec (naming the two parts by
/// `names[i]`, "part i+1" without, and every field that differs: seed, participants, draws,
/// protocol, parameters) or a repeated draw (naming both parts).
SweepResult MergeSweeps(const std::vector<SweepResult>& parts, const std::vector<std::string>& names = {});

/// The spec fields in which `a` and `b` differ, "seed 5 against 6, draws 3 against 4"; "" when equal.
std::string SpecDifference(const SweepSpec& a, const SweepSpec& b);

/// Writes `sweep.ToJson()` to `file` atomically: into a temporary file beside it, flushed to disk,
/// renamed over `file`, the directory synced; a failure removes the temporary file and throws
/// slb::Error naming `file`. A process killed meanwhile leaves `file` as it was (or absent) and at
/// most a stray "<file>.tmp.<pid>".
void WriteSweepFile(const SweepResult& sweep, const std::filesystem::path& file);

/// Reads a sweep (or shard) result file; throws slb::Error naming the file (cannot open, not JSON,
/// and FromJson's field errors).
SweepResult ReadSweepFile(const std::filesystem::path& file);

/// How often each outcome came out in `draws` (`complete` against spec.draws).
SweepTally SweepSummary(const SweepSpec& spec, const std::vector<SweepDraw>& draws);

/// The summary as a plain-text table (one block per task x metric).
std::string SummaryTable(const SweepResult& sweep);

}  // namespace slb::studies
