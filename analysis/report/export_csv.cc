// ExportCsv (`slb export csv`): a study as tidy CSV files for R, pandas and `slb stats`
// (analysis/io DelimitedWriter; every file and column is described in data_dictionary.csv):
//   metrics.csv                       one row per completed trial used by the analysis;
//   trials/<participant>_<task>_<condition>_rep<N>.csv   the trial's series per mocap frame;
//   participants.csv                  one row per participant of the database;
//   participant_means.csv             wide: one row per participant, a column per task x metric x condition;
//   participant_means/<task>_<metric>.csv   wide: participant x condition, one metric of one task
//                                     (what `slb stats friedman FILE` and R's friedman.test take as is);
//   data_dictionary.csv               file, column, unit, description.
// Numbers are rounded to a stated precision (kDecimals*): lengths 1e-6 m (1 µm), forces 1e-3 N,
// times 1e-3 s, fractions 1e-4; an invalid value is an empty cell, never a made-up number.
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "analysis/io/csv.h"
#include "analysis/metrics/analysis_store.h"
#include "analysis/report/report.h"
#include "common/error.h"
#include "common/file_write.h"
#include "store/database.h"

namespace slb::analysis {
namespace {

constexpr int kDecimalsM = 6, kDecimalsN = 3, kDecimalsS = 3, kDecimalsFraction = 4;

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);  // no "-0.000"
  return s;
}

std::vector<std::string> Cells(const std::vector<double>& v, int decimals) {
  std::vector<std::string> out;
  out.reserve(v.size());
  for (double x : v) out.push_back(Fixed(x, decimals));
  return out;
}

// A file-name part: letters, digits, '-' and '.' kept, anything else '_'.
std::string FilePart(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
  return out.empty() ? "_" : out;
}

struct Column {
  std::string name, unit, description;
};

// The columns of every file, written both as headers and as the data dictionary.
const std::vector<Column> kSeriesColumns = {
    {"t_s", "s", "time of the motion-capture frame from the trial start"},
    {"sup_x_m", "m", "support centre SUP (mean of the hips' horizontal projections), world x"},
    {"sup_y_m", "m", "SUP, world y"},
    {"com_x_m", "m", "centre of mass of the human (+ backpack and arms when worn), world x"},
    {"com_y_m", "m", "system CoM, world y"},
    {"cop_x_m", "m", "combined centre of pressure of the force plates, world x"},
    {"cop_y_m", "m", "combined CoP, world y"},
    {"com_sup_m", "m", "horizontal CoM-SUP distance (empty: markers occluded or arms missing)"},
    {"cop_sup_m", "m", "CoP-SUP distance (empty: hips occluded or no plate loaded)"},
    {"grf_x_n", "N", "horizontal ground reaction force on the body, x (= -sum of the plates' Fx)"},
    {"grf_y_n", "N", "horizontal GRF on the body, y"}};
const std::vector<Column> kMetricsColumns = {
    {"participant", "", "participant id (participants.csv)"},
    {"task", "", "task (frontal_bow, lateral_bow, ...)"},
    {"condition", "", "condition (HOnly: no backpack; NoComp: backpack, arms held; Comp: controller on)"},
    {"repetition", "", "repetition of the task x condition, from 1"},
    {"attempt", "", "attempt of this repetition (redos count up; the latest completed one is used)"},
    {"trial_id", "", "trial id in the study database"},
    {"duration_s", "s", "trial duration as recorded"},
    {"stop_reason", "", "what ended the trial: timeout, button_release, foot_lift, operator_abort, fault"},
    {"frames", "", "motion-capture frames of the trial"},
    {"com_sup_mean_m", "m", "mean CoM-SUP distance over the valid frames (empty: excluded)"},
    {"cop_sup_mean_m", "m", "mean CoP-SUP distance over the valid frames (empty: excluded)"},
    {"com_sup_max_m", "m", "largest CoM-SUP distance"},
    {"cop_sup_max_m", "m", "largest CoP-SUP distance"},
    {"com_valid_fraction", "1", "fraction of frames with a valid CoM-SUP distance"},
    {"cop_valid_fraction", "1", "fraction of frames with a valid CoP-SUP distance"},
    {"com_excluded", "", "why the CoM-SUP mean was excluded (empty: used)"},
    {"cop_excluded", "", "why the CoP-SUP mean was excluded (empty: used)"},
    {"series_file", "", "the trial's series (trials/...)"}};
const std::vector<Column> kParticipantColumns = {
    {"participant", "", "participant id"},
    {"height_m", "m", "body height"},
    {"mass_kg", "kg", "body mass"},
    {"age_y", "years", "age (empty: not recorded)"},
    {"sex", "", "F, M or X (empty: not recorded)"},
    {"completed_trials", "", "trials in metrics.csv"}};

std::vector<std::string> Names(const std::vector<Column>& columns) {
  std::vector<std::string> out;
  for (const Column& c : columns) out.push_back(c.name);
  return out;
}

const char* kMetricNames[2][2] = {{kComSup, "com_sup_mean_m"}, {kCopSup, "cop_sup_mean_m"}};

}  // namespace

int ExportCsv(const std::string& db_path, const std::filesystem::path& out_dir,
              std::optional<std::int64_t> analysis_id, DamagedTrials damaged, std::vector<std::string>* left_out) {
  CheckOutputFolder(out_dir);  // `/` and system folders refused before any work
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path, ro);
  const MetricsParams params = analysis_id ? AnalysisParams(&db, *analysis_id) : MetricsParams{};
  // When the export fails part-way (a trial that does not verify, a full disk), what this run
  // wrote is removed again, and the folders it made: no half export is left that looks whole.
  std::vector<std::filesystem::path> made;
  for (const auto& dir : {out_dir, out_dir / "trials", out_dir / "participant_means"}) {
    if (!std::filesystem::exists(dir)) made.push_back(dir);
  }
  MakeOutputFolder(out_dir);
  MakeOutputSubfolder(out_dir, "trials");  // a link planted there is refused, never followed
  MakeOutputSubfolder(out_dir, "participant_means");

  // The per-trial series, written as each trial is read (ComputeStudy frees its frames after),
  // and metrics.csv's rows.
  DelimitedWriter metrics(Names(kMetricsColumns));
  std::map<std::string, int> completed;
  std::set<std::string> files;
  std::vector<std::string> written;
  auto write_trial = [&](const TrialRecord& t) {
    const TrialSeries& s = t.series;
    const std::string task(model::TaskName(t.task)), condition(model::ConditionName(t.condition));
    std::string name = "trials/" + FilePart(t.participant) + "_" + FilePart(task) + "_" + FilePart(condition) +
                       "_rep" + std::to_string(t.repetition) + ".csv";
    if (!files.insert(name).second) name = name.substr(0, name.size() - 4) + "_trial" + std::to_string(t.trial_id) + ".csv";
    written.push_back(name);
    DelimitedWriter w(Names(kSeriesColumns));
    w.AddText(Cells(s.t_s, kDecimalsS));
    for (const auto* v : {&s.sup_x, &s.sup_y, &s.com_x, &s.com_y, &s.cop_x, &s.cop_y, &s.com_sup_m, &s.cop_sup_m}) {
      w.AddText(Cells(*v, kDecimalsM));
    }
    w.AddText(Cells(s.grf_x_n, kDecimalsN));
    w.AddText(Cells(s.grf_y_n, kDecimalsN));
    w.WriteTo(out_dir / name);
    ++completed[t.participant];
    const std::vector<std::string> row = {
        t.participant, task, condition, std::to_string(t.repetition), std::to_string(t.attempt),
        std::to_string(t.trial_id), t.duration_s ? Fixed(*t.duration_s, kDecimalsS) : "",
        t.stop_reason ? std::string(model::StopReasonName(*t.stop_reason)) : "", std::to_string(s.frames),
        Fixed(s.com_sup_mean_m, kDecimalsM), Fixed(s.cop_sup_mean_m, kDecimalsM), Fixed(s.com_sup_max_m, kDecimalsM),
        Fixed(s.cop_sup_max_m, kDecimalsM),
        s.frames_expected ? Fixed(static_cast<double>(s.com_valid) / s.frames_expected, kDecimalsFraction) : "",
        s.frames_expected ? Fixed(static_cast<double>(s.cop_valid) / s.frames_expected, kDecimalsFraction) : "",
        s.com_excluded ? s.com_reason : "", s.cop_excluded ? s.cop_reason : "", name};
    metrics.AddRow(row);
  };
  StudyMetrics study;
  try {
    study = ComputeStudy(&db, params, damaged, write_trial);
  } catch (...) {
    std::error_code ignored;
    for (const std::string& name : written) std::filesystem::remove(out_dir / name, ignored);
    for (auto dir = made.rbegin(); dir != made.rend(); ++dir) std::filesystem::remove(*dir, ignored);  // if empty
    throw;
  }
  if (left_out != nullptr) *left_out = study.damaged;
  metrics.WriteTo(out_dir / "metrics.csv");

  // participants.csv: every participant of the database.
  DelimitedWriter participants(Names(kParticipantColumns));
  for (const store::Participant& q : db.ListParticipants()) {
    const std::vector<std::string> row = {q.id, Fixed(q.height_m, 3), Fixed(q.mass_kg, 2),
                                          q.age_y ? Fixed(*q.age_y, 1) : "", q.sex.value_or(""),
                                          std::to_string(completed[q.id])};
    participants.AddRow(row);
  }
  participants.WriteTo(out_dir / "participants.csv");

  // The per participant x condition means: one wide file per task x metric, and all in one.
  std::vector<Column> dictionary_wide{{"participant", "", "participant id"}};
  std::vector<std::vector<std::string>> all{{}};
  for (const std::string& pid : study.participants) all[0].push_back(pid);
  std::vector<std::pair<std::string, Column>> per_file;  // file -> its columns, for the dictionary
  for (const model::Task t : study.tasks) {
    const std::string task(model::TaskName(t));
    for (const auto& [metric, column_name] : kMetricNames) {
      const std::string file = "participant_means/" + FilePart(task) + "_" + metric + ".csv";
      std::vector<std::string> header{"participant"};
      std::vector<std::vector<std::string>> cols{all[0]};
      for (const model::Condition c : study.conditions) {
        const std::string condition(model::ConditionName(c));
        std::vector<std::string> cells;
        for (const std::string& pid : study.participants) {
          double v = std::nan("");
          if (study.means.count(t) && study.means.at(t).count(metric) && study.means.at(t).at(metric).count(pid) &&
              study.means.at(t).at(metric).at(pid).count(c)) {
            v = study.means.at(t).at(metric).at(pid).at(c);
          }
          cells.push_back(Fixed(v, kDecimalsM));
        }
        header.push_back(condition);
        cols.push_back(cells);
        all.push_back(cells);
        const std::string wide = task + "_" + metric + "_" + condition;
        dictionary_wide.push_back({wide, "m",
                                   "mean " + std::string(metric == std::string(kComSup) ? "CoM-SUP" : "CoP-SUP") +
                                       " distance of the participant's " + task + " trials in " + condition +
                                       " (mean of its trials' " + column_name + "; empty: no usable trial)"});
        per_file.push_back({file, {condition, "m", "participant's mean " + std::string(column_name) + " of " + task +
                                                   " in " + condition + " (empty: no usable trial)"}});
      }
      DelimitedWriter out(header);
      for (auto& c : cols) out.AddText(std::move(c));
      out.WriteTo(out_dir / file);
    }
  }
  DelimitedWriter wide(Names(dictionary_wide));
  for (auto& c : all) wide.AddText(std::move(c));
  wide.WriteTo(out_dir / "participant_means.csv");

  // data_dictionary.csv.
  std::vector<std::string> d_file, d_column, d_unit, d_description;
  auto describe = [&](const std::string& file, const std::vector<Column>& columns) {
    for (const Column& c : columns) {
      d_file.push_back(file);
      d_column.push_back(c.name);
      d_unit.push_back(c.unit);
      d_description.push_back(c.description);
    }
  };
  describe("metrics.csv", kMetricsColumns);
  describe("trials/<participant>_<task>_<condition>_rep<N>.csv", kSeriesColumns);
  describe("participants.csv", kParticipantColumns);
  describe("participant_means.csv", dictionary_wide);
  std::set<std::string> described;
  for (const auto& [file, column] : per_file) {
    if (described.insert(file).second) describe(file, {{"participant", "", "participant id"}});
    describe(file, {column});
  }
  DelimitedWriter dictionary({"file", "column", "unit", "description"});
  dictionary.AddText(d_file);
  dictionary.AddText(d_column);
  dictionary.AddText(d_unit);
  dictionary.AddText(d_description);
  dictionary.WriteTo(out_dir / "data_dictionary.csv");
  return static_cast<int>(study.trials.size());
}

}  // namespace slb::analysis
