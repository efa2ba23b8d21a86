#include "analysis/metrics/study.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <memory>
#include <thread>
#include <cmath>
#include <limits>
#include <set>
#include <tuple>

#include "analysis/metrics/time_normalise.h"
#include "common/error.h"
#include "model/study.h"
#include "store/digests.h"
#include "store/sample_io.h"

namespace slb::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Accumulator {
  std::vector<double> sum;
  std::vector<int> count;
  void Add(std::size_t k, double v) {
    if (k >= sum.size()) {
      sum.resize(k + 1, 0.0);
      count.resize(k + 1, 0);
    }
    sum[k] += v;
    ++count[k];
  }
  std::vector<double> Mean() const {
    std::vector<double> out(sum.size(), kNaN);
    for (std::size_t k = 0; k < sum.size(); ++k) {
      if (count[k] > 0) out[k] = sum[k] / count[k];
    }
    return out;
  }
};

// The values of the vocabulary `values` that are in `present`, in the vocabulary's order.
template <typename Enum, std::size_t N>
std::vector<Enum> Present(const Enum (&values)[N], const std::set<Enum>& present) {
  std::vector<Enum> out;
  for (const Enum v : values) {
    if (present.count(v)) out.push_back(v);
  }
  return out;
}

std::string Describe(const TrialRecord& t) {
  return "trial " + std::to_string(t.trial_id) + " (" + t.participant + " " + std::string(model::TaskName(t.task)) +
         " " + std::string(model::ConditionName(t.condition)) + " rep " +
         std::to_string(t.repetition) + ")";
}

}  // namespace

std::vector<std::string> OrderNames(const std::vector<std::string>& names, const std::vector<std::string>& preferred) {
  std::set<std::string> unique(names.begin(), names.end());
  std::vector<std::string> out;
  for (const auto& p : preferred) {
    if (unique.erase(p)) out.push_back(p);
  }
  out.insert(out.end(), unique.begin(), unique.end());
  return out;
}

StudyMetrics ComputeStudy(store::Database* db, const MetricsParams& params, DamagedTrials damaged,
                          const TrialVisitor& visit) {
  params.Validate();
  StudyMetrics study;
  study.params = params;
  const StudyModels models = LoadStudyModels(params);

  // Completed trials; the latest completed attempt of each (participant, task, condition, repetition),
  // in the order of (participant id, task word, condition word, repetition), as the report lists them.
  struct Selected {
    store::Trial trial;
    int64_t session_id;
  };
  using Key = std::tuple<std::string, std::string_view, std::string_view, int>;
  std::map<Key, Selected> selected;
  std::map<std::int64_t, std::string> dropped;  // trial id -> what the recorder could not store
  std::map<Key, std::string> not_whole;         // the last attempt of a key that was not whole, and why
  const std::vector<store::Participant> participants = db->ListParticipants();
  std::map<std::string, store::Participant> by_id;
  for (const store::Participant& p : participants) {
    by_id[p.id] = p;
    for (const store::Session& session : db->ListSessions(p.id)) {
      for (const store::Event& e : db->ListEvents(session.id)) {
        if (e.kind == model::EventKindName(model::EventKind::kSamplesDropped) && e.trial_id) dropped[*e.trial_id] += (dropped[*e.trial_id].empty() ? "" : "; ") + e.detail;
      }
      for (const store::Trial& t : db->ListTrials(session.id)) {
        const Key key{p.id, model::TaskName(t.spec.task), model::ConditionName(t.spec.condition), t.spec.repetition};
        if (t.status == model::TrialStatus::kIncomplete) {  // not whole at the source: left out, said why
          const std::string missing = store::NotWholeText(store::ReadCompleteness(db, t.id));
          if (!missing.empty()) {
            not_whole[key] = "trial " + std::to_string(t.id) + " (" + p.id + " " +
                             std::string(std::get<1>(key)) + " " + std::string(std::get<2>(key)) + " rep " +
                             std::to_string(t.spec.repetition) +
                             "): excluded: its streams were not whole: " + missing;
          }
        }
        if (t.status != model::TrialStatus::kCompleted) continue;
        auto it = selected.find(key);
        if (it == selected.end() || std::tie(session.id, t.spec.attempt, t.id) >
                                        std::tie(it->second.session_id, it->second.trial.spec.attempt,
                                                 it->second.trial.id)) {
          selected[key] = Selected{t, session.id};
        }
      }
    }
  }

  for (const auto& [key, why] : not_whole) {
    if (selected.count(key) == 0) study.notes.push_back(why);  // no completed attempt stands for it
  }

  std::vector<const std::pair<const Key, Selected>*> work;
  for (const auto& entry : selected) work.push_back(&entry);
  std::vector<std::string> errors(work.size());
  std::vector<std::string> clock_notes(work.size());

  // The reduction, one trial at a time in `work`'s order (the `turn`), whichever thread read it:
  // per-trial notes, per participant x condition sums, frame-index accumulators of the time
  // courses, the GRF moments and the representative's dots, the normalised CoM-SUP curve; then
  // the visitor, then the trial's frames are freed. Sums run in the order the whole-study
  // computation ran them, so the means and curves are the same numbers.
  std::set<model::Task> tasks;
  std::set<model::Condition> conditions;
  std::set<std::string> used_participants;
  std::vector<std::string> trial_notes;
  std::optional<double> curve_fs;  // the rate of the first trial with one (every contributing trial has one)
  std::map<model::Task, std::map<std::string, std::map<std::string, std::map<model::Condition, std::pair<double, int>>>>>
      sums;
  std::map<model::Task, std::map<std::string, std::map<model::Condition, std::map<std::string, Accumulator>>>> acc;
  auto reduce = [&](TrialRecord& rec) {
    if (const auto d = dropped.find(rec.trial_id); d != dropped.end()) {
      trial_notes.push_back(Describe(rec) + ": flagged: the recorder dropped samples (" + d->second +
                            "); its metrics use the samples that were stored");
    }
    TrialSeries& s = rec.series;
    if (s.com_excluded) trial_notes.push_back(Describe(rec) + ": CoM-SUP excluded: " + s.com_reason);
    if (s.cop_excluded) trial_notes.push_back(Describe(rec) + ": CoP-SUP excluded: " + s.cop_reason);
    tasks.insert(rec.task);
    conditions.insert(rec.condition);
    used_participants.insert(rec.participant);
    if (!curve_fs && s.fs_hz > 0.0) curve_fs = std::round(s.fs_hz);
    const std::pair<const char*, const std::vector<double>*> metrics[] = {{kComSup, &s.com_sup_m},
                                                                           {kCopSup, &s.cop_sup_m}};
    for (const auto& [metric, series] : metrics) {
      const bool excluded = metric == kComSup ? s.com_excluded : s.cop_excluded;
      if (excluded) continue;
      const double mean = metric == kComSup ? s.com_sup_mean_m : s.cop_sup_mean_m;
      auto& cell = sums[rec.task][metric][rec.participant][rec.condition];
      cell.first += mean;
      ++cell.second;
      Accumulator& a = acc[rec.task][metric][rec.condition][rec.participant];
      for (int f = 0; f < s.frames; ++f) {
        if (std::isnan((*series)[f]) || s.t_s[f] < 0.0) continue;
        a.Add(static_cast<std::size_t>(std::llround(s.t_s[f] * *curve_fs)), (*series)[f]);
      }
    }
    GrfScatter& g = study.grf[rec.task][rec.condition];
    // Trials come by participant id, so the first one used is the first participant's.
    if (g.representative_participant.empty()) g.representative_participant = *used_participants.begin();
    for (int f = 0; f < s.frames; ++f) {
      if (std::isnan(s.grf_x_n[f]) || s.t_s[f] < 0.0) continue;
      const Eigen::Vector2d v(s.grf_x_n[f], s.grf_y_n[f]);
      g.pooled.Add(v);
      if (rec.participant == g.representative_participant) g.representative.push_back(v);
    }
    if (s.t_s.size() >= 2) {
      rec.com_sup_normalised = NormaliseTime(s.t_s, s.com_sup_m);
      rec.span_s = s.t_s.back() - s.t_s.front();
    }
    if (visit) visit(rec);
    for (auto* v : {&s.t_s, &s.sup_x, &s.sup_y, &s.com_x, &s.com_y, &s.cop_x, &s.cop_y, &s.com_sup_m, &s.cop_sup_m,
                    &s.grf_x_n, &s.grf_y_n}) {
      std::vector<double>().swap(*v);
    }
    study.trials.push_back(std::move(rec));
  };

  std::mutex turn_mutex;
  std::condition_variable turn_changed;
  std::size_t turn = 0;           // the next trial to reduce
  std::atomic<bool> stop{false};  // a trial failed: read no more
  std::string reduce_error;       // what the reduction (or the visitor) threw

  // One worker per Database: the trials are independent, so a file database is read by up to
  // two threads, each through its own read-only Database (an in-memory database by the caller's).
  // A worker holds one trial's streams and series at a time; it reduces the trial on its turn.
  // Reads go through SQLite's page cache, not a memory map: every mapped page of the file read
  // counts in the process's resident set, which then grew with the study (issue 25).
  auto worker = [&](store::Database* reader, std::atomic<std::size_t>* next) {
    for (std::size_t i = (*next)++; i < work.size(); i = (*next)++) {
      const auto& [key, sel] = *work[i];
      const store::Participant& p = by_id.at(std::get<0>(key));
      TrialRecord rec;
      rec.trial_id = sel.trial.id;
      rec.participant = p.id;
      rec.task = sel.trial.spec.task;
      rec.condition = sel.trial.spec.condition;
      rec.repetition = sel.trial.spec.repetition;
      rec.attempt = sel.trial.spec.attempt;
      rec.duration_s = sel.trial.duration_s;
      rec.stop_reason = sel.trial.stop_reason;
      std::string damage;  // the trial's data do not verify: left out
      if (!stop) {
        try {
          const bool with_backpack = model::WearsBackpack(rec.condition);
          TrialInputs in;
          in.mocap = store::ReadMocapFrames(reader, rec.trial_id);
          in.plates = store::ReadForcePlate(reader, rec.trial_id);
          if (with_backpack) in.arms = store::ReadArmJoints(reader, rec.trial_id);
          // t = 0 at the trial's start_utime when it lies on the mocap clock (at most 1 s before the
          // first frame, not after the last); otherwise (absent, or a recorder that restarted its
          // clock) at the first frame, and the report says so.
          in.start_utime = in.mocap.empty() ? 0 : in.mocap.front().utime;
          in.duration_s = sel.trial.duration_s;
          if (sel.trial.spec.start_utime && !in.mocap.empty()) {
            const std::int64_t s0 = *sel.trial.spec.start_utime;
            if (s0 >= in.mocap.front().utime - 1'000'000 && s0 <= in.mocap.back().utime) {
              in.start_utime = s0;
            } else {
              clock_notes[i] = Describe(rec) + ": start_utime " + std::to_string(s0) +
                               " us is not on the motion-capture clock (frames " +
                               std::to_string(in.mocap.front().utime) + ".." + std::to_string(in.mocap.back().utime) +
                               " us); time courses start at the first frame";
            }
          }
          rec.series = ComputeTrialMetrics(models, params, p.height_m, p.mass_kg, with_backpack, in);
        } catch (const store::DigestMismatch& e) {
          if (damaged == DamagedTrials::kLeaveOut) {
            damage = Describe(rec) + ": left out: " + e.what();
          } else {
            errors[i] = std::string(e.what()) + " (" + Describe(rec) +
                        "; --leave-out-damaged computes the study without such trials and lists them)";
          }
        } catch (const std::exception& e) {
          errors[i] = db->path() + ": " + Describe(rec) + ": " + e.what();
        }
        if (!errors[i].empty()) stop = true;
      }
      std::unique_lock<std::mutex> lock(turn_mutex);
      turn_changed.wait(lock, [&] { return turn == i; });
      lock.unlock();
      if (!stop && damage.empty()) {
        try {
          reduce(rec);
        } catch (const std::exception& e) {
          reduce_error = e.what();
          stop = true;
        }
      } else if (!stop) {
        study.damaged.push_back(damage);
        trial_notes.push_back(damage);
      }
      rec = TrialRecord{};
      lock.lock();
      ++turn;
      turn_changed.notify_all();
    }
  };
  std::atomic<std::size_t> next{0};
  const bool on_disk = db->path() != ":memory:" && !db->path().empty() && std::filesystem::exists(db->path());
  const unsigned threads = on_disk && work.size() > 1 ? std::min(2u, std::max(1u, std::thread::hardware_concurrency())) : 1u;
  std::vector<std::unique_ptr<store::Database>> extra;
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) {
    store::OpenOptions ro;
    ro.read_only = true;
    extra.push_back(std::make_unique<store::Database>(db->path(), ro));
    pool.emplace_back(worker, extra.back().get(), &next);
  }
  worker(db, &next);
  for (auto& th : pool) th.join();
  for (const std::string& e : errors) {
    if (!e.empty()) throw Error(e);
  }
  if (!reduce_error.empty()) throw Error(db->path() + ": " + reduce_error);
  for (const std::string& n : clock_notes) {
    if (!n.empty()) study.notes.push_back(n);
  }
  study.notes.insert(study.notes.end(), trial_notes.begin(), trial_notes.end());
  study.tasks = Present(model::kTasks, tasks);
  study.conditions = Present(model::kConditions, conditions);
  study.participants.assign(used_participants.begin(), used_participants.end());

  // Per participant x condition means of the per-trial means, and time courses.
  const double fs = curve_fs.value_or(100.0);
  for (const auto& [task, by_metric] : sums) {
    for (const auto& [metric, by_participant] : by_metric) {
      for (const auto& [pid, by_condition] : by_participant) {
        for (const auto& [condition, cell] : by_condition) {
          study.means[task][metric][pid][condition] = cell.first / cell.second;
          study.counts[task][metric][pid][condition] = cell.second;
        }
      }
    }
  }
  for (const auto& [task, by_metric] : acc) {
    for (const auto& [metric, by_condition] : by_metric) {
      for (const auto& [condition, by_participant] : by_condition) {
        auto& out = study.curves[task][metric][condition];
        Accumulator population;
        for (const auto& [pid, a] : by_participant) {
          Curve c{fs, a.Mean()};
          for (std::size_t k = 0; k < c.value.size(); ++k) {
            if (!std::isnan(c.value[k])) population.Add(k, c.value[k]);
          }
          out[pid] = std::move(c);
        }
        out[""] = Curve{fs, population.Mean()};
      }
    }
  }

  // GRF ellipses per task x condition.
  for (auto& [task, by_condition] : study.grf) {
    for (auto& [condition, g] : by_condition) {
      try {
        g.ellipse = FitPredictionEllipse(g.pooled, params.ellipse_level);
      } catch (const Error& e) {
        g.ellipse_error = e.what();
        study.notes.push_back(std::string(model::TaskName(task)) + " " + std::string(model::ConditionName(condition)) +
                              ": no GRF ellipse: " + e.what());
      }
    }
  }
  return study;
}

std::vector<store::AnalysisResult> ResultRows(const StudyMetrics& study, std::int64_t analysis_id) {
  std::vector<store::AnalysisResult> rows;
  auto value = [](double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; };
  for (const TrialRecord& t : study.trials) {
    const TrialSeries& s = t.series;
    const double frames = s.frames_expected > 0 ? s.frames_expected : kNaN;  // the frames it should have
    const std::pair<const char*, double> metrics[] = {
        {"com_sup_mean_m", s.com_sup_mean_m},       {"cop_sup_mean_m", s.cop_sup_mean_m},
        {"com_sup_max_m", s.com_sup_max_m},         {"cop_sup_max_m", s.cop_sup_max_m},
        {"com_valid_fraction", s.com_valid / frames}, {"cop_valid_fraction", s.cop_valid / frames},
        {"frames", static_cast<double>(s.frames)}};
    for (const auto& [metric, v] : metrics) {
      store::AnalysisResult r;
      r.analysis_id = analysis_id;
      r.trial_id = t.trial_id;
      r.metric = metric;
      r.value = value(v);
      rows.push_back(std::move(r));
    }
  }
  for (const auto& [task, by_metric] : study.means) {
    for (const auto& [metric, by_participant] : by_metric) {
      for (const auto& [pid, by_condition] : by_participant) {
        for (const auto& [condition, v] : by_condition) {
          store::AnalysisResult r;
          r.analysis_id = analysis_id;
          r.participant_id = pid;
          r.task = task;
          r.condition = condition;
          r.metric = std::string(metric) + "_mean_m";
          r.value = value(v);
          rows.push_back(r);
          r.metric = std::string(metric) + "_trials";
          r.value = study.counts.at(task).at(metric).at(pid).at(condition);
          rows.push_back(std::move(r));
        }
      }
    }
  }
  return rows;
}

}  // namespace slb::analysis
