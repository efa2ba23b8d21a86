#include "studies/study_sweep.h"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "analysis/metrics/study.h"
#include "analysis/metrics/study_stats.h"
#include "common/clock.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/file_write.h"
#include "common/numbers.h"
#include "common/text.h"
#include "protocol/protocol.h"
#include "sim/population.h"
#include "store/database.h"

namespace slb::studies {
namespace {

constexpr std::uint64_t kValueStream = 0x5753'4545'5056'414cull;  // "WSEEPVAL"
constexpr std::uint64_t kStudyStream = 0x5753'4545'5053'5459ull;  // "WSEEPSTY"

// "human.neural.delay" -> ("sim/human.toml", "neural.delay").
std::pair<std::string, std::string> FileAndKey(const std::string& name) {
  const auto dot = name.find('.');
  const std::string file = dot == std::string::npos ? name : name.substr(0, dot);
  if (file != "human" && file != "lab") {
    throw Error("--vary " + name + ": expected human.<key> (data/sim/human.toml) or lab.<key> (data/sim/lab.toml)");
  }
  if (dot == std::string::npos || dot + 1 >= name.size()) throw Error("--vary " + name + ": no key after '" + file + ".'");
  return {"sim/" + file + ".toml", name.substr(dot + 1)};
}

// "HOnly < NoComp < Comp": the conditions by their means, ascending (ties by word).
std::string Ordering(const std::map<model::Condition, double>& by_condition) {
  std::vector<std::pair<double, std::string>> v;
  for (const auto& [c, mean] : by_condition) v.emplace_back(mean, std::string(model::ConditionName(c)));
  std::sort(v.begin(), v.end());
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? " < " : "") + v[i].second;
  return s;
}

// The process's CPU time (every thread, user + system), s, and its peak resident set so far, MiB.
std::pair<double, double> ProcessCpuAndPeak() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return {0.0, 0.0};
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return {seconds(u.ru_utime) + seconds(u.ru_stime), static_cast<double>(u.ru_maxrss) / 1024.0};  // KiB
}

}  // namespace

std::vector<SweepParameter> ParseVary(const std::string& text) {
  std::vector<SweepParameter> out;
  std::stringstream ss(text);
  std::string item;
  std::set<std::string> seen;
  while (std::getline(ss, item, ',')) {
    item = Trim(item);
    const auto eq = item.find('='), colon = item.rfind(':');
    if (eq == std::string::npos || colon == std::string::npos || colon < eq) {
      throw Error("--vary '" + item + "': expected PARAM=LO:HI");
    }
    SweepParameter p;
    p.name = Trim(item.substr(0, eq));
    FileAndKey(p.name);
    p.lo = ParseNumber(Trim(item.substr(eq + 1, colon - eq - 1)), "--vary " + p.name + " LO");
    p.hi = ParseNumber(Trim(item.substr(colon + 1)), "--vary " + p.name + " HI");
    if (!(p.lo <= p.hi)) throw Error("--vary " + p.name + ": LO must not exceed HI");
    if (!seen.insert(p.name).second) throw Error("--vary " + p.name + ": given twice");
    out.push_back(p);
  }
  if (out.empty()) throw Error("--vary: expected PARAM=LO:HI[,PARAM=LO:HI...]");
  return out;
}

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw Error("--shard '" + text + "': expected K/N");
  Shard s;
  s.count = static_cast<int>(ParseInteger(text.substr(slash + 1), "--shard N", 1, 10000));
  s.index = static_cast<int>(ParseInteger(text.substr(0, slash), "--shard K", 1, s.count));
  return s;
}

std::vector<double> DrawValues(const SweepRequest& r, int draw) {
  sim::Rng rng(DeriveSeed(r.seed ^ kValueStream, static_cast<std::uint64_t>(draw)));
  std::vector<double> v;
  for (const auto& p : r.vary) v.push_back(p.lo + (p.hi - p.lo) * rng.Uniform());
  return v;
}

void WriteOverlay(const std::filesystem::path& data_dir, const std::vector<SweepParameter>& vary,
                  const std::vector<double>& values, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir / "sim");
  for (const auto& e : fs::directory_iterator(data_dir)) {
    if (e.path().filename() == "sim") continue;
    fs::create_symlink(fs::absolute(e.path()), dir / e.path().filename());
  }
  for (const auto& e : fs::directory_iterator(data_dir / "sim")) {
    const std::string name = e.path().filename().string();
    if (name == "human.toml" || name == "lab.toml") continue;
    fs::create_symlink(fs::absolute(e.path()), dir / "sim" / name);
  }
  for (const std::string& file : {std::string("sim/human.toml"), std::string("sim/lab.toml")}) {
    std::vector<std::pair<std::string, double>> numbers;
    std::string names;
    for (std::size_t i = 0; i < vary.size(); ++i) {
      const auto [f, key] = FileAndKey(vary[i].name);
      if (f != file) continue;
      numbers.emplace_back(key, values[i]);
      names += (names.empty() ? "" : ", ") + vary[i].name;
    }
    const DataFile source = DataFile::Load(data_dir / file);
    std::string text;
    try {
      text = source.TextWithNumbers(numbers);
    } catch (const Error& e) {
      throw Error("--vary " + names + ": " + e.what());
    }
    WriteFile(dir / file, text);
  }
}

StudyOutcomes StudyOutcome(const std::string& db_path) {
  store::Database db(db_path);
  const analysis::StudyMetrics study = analysis::ComputeStudy(&db, analysis::MetricsParams{});
  StudyOutcomes out;
  for (const model::Task task : study.tasks) {
    for (const char* metric : {analysis::kComSup, analysis::kCopSup}) {
      const auto t = study.means.find(task);
      if (t == study.means.end() || t->second.find(metric) == t->second.end()) continue;
      const analysis::ParticipantMeans& pm = t->second.at(metric);
      const analysis::MetricStats st = analysis::ComputeMetricStats(pm, study.conditions);
      MetricOutcome m;
      m.n = static_cast<int>(st.participants.size());
      for (const model::Condition c : st.conditions) {
        double sum = 0.0;
        for (const std::string& p : st.participants) sum += pm.at(p).at(c);
        m.means[c] = st.participants.empty() ? std::nan("") : sum / static_cast<double>(st.participants.size());
      }
      m.ordering = st.participants.empty() ? std::string() : Ordering(m.means);
      if (st.friedman) {
        m.friedman_p = st.friedman->p;
        m.friedman_significant = st.friedman->p < analysis::kAlpha;
      } else {
        m.error = st.friedman_error;
      }
      for (const analysis::PosthocRow& row : st.posthoc) {
        double diff = 0.0;
        for (const std::string& p : st.participants) diff += pm.at(p).at(row.a) - pm.at(p).at(row.b);
        if (!st.participants.empty()) diff /= static_cast<double>(st.participants.size());
        PairOutcome pair;
        pair.a = row.a;
        pair.b = row.b;
        pair.mean_diff_m = diff;
        const bool ok = row.wilcoxon.has_value() && std::isfinite(row.p_holm);
        if (ok) pair.p_holm = row.p_holm;
        // Read only when Friedman is significant (analysis/metrics/study_stats.h).
        pair.significant = ok && m.friedman_significant && row.p_holm < analysis::kAlpha;
        m.pairs.push_back(pair);
      }
      out[task][metric] = m;
    }
  }
  return out;
}

SweepResult RunSweep(const SweepRequest& r, const std::function<void(const SweepDraw&)>& on_draw) {
  if (r.vary.empty()) throw Error("sweep: no parameter to vary");
  if (r.draws < 1 || r.draws > 10000) throw Error("--draws: expected 1 to 10000");
  if (r.shard.index < 1 || r.shard.index > r.shard.count) throw Error("--shard: expected 1 <= K <= N");
  const std::filesystem::path data_dir = r.data_dir.empty() ? DataDir() : r.data_dir;
  const protocol::Protocol protocol =
      protocol::LoadProtocol(r.protocol_path.empty() ? ProtocolsDir() / "balance_study.toml" : r.protocol_path);
  SweepResult out;
  out.spec = SweepSpec{r.seed, r.participants, r.draws, protocol.name, r.vary};
  std::filesystem::create_directories(r.work_dir);
  for (int d = r.shard.index - 1; d < r.draws; d += r.shard.count) {
    const std::int64_t start_us = MonotonicUs();
    const double start_cpu_s = ProcessCpuAndPeak().first;
    char tag[32];
    std::snprintf(tag, sizeof tag, "draw_%04d", d);
    const std::vector<double> values = DrawValues(r, d);
    const std::filesystem::path overlay = r.work_dir / (std::string(tag) + ".data");
    WriteOverlay(data_dir, r.vary, values, overlay);
    StudyRequest study;
    study.participants = r.participants;
    study.jobs = r.jobs;
    study.seed = DeriveSeed(r.seed ^ kStudyStream, static_cast<std::uint64_t>(d));
    study.db_path = (r.work_dir / (std::string(tag) + ".db")).string();
    study.protocol_path = r.protocol_path;
    study.data_dir = overlay;
    for (const char* suffix : {"", "-wal", "-shm", ".lock"}) std::filesystem::remove(study.db_path + suffix);
    SweepDraw draw;
    draw.index = d;
    draw.study_seed = study.seed;
    for (std::size_t i = 0; i < r.vary.size(); ++i) draw.values[r.vary[i].name] = values[i];
    try {  // a draw whose study cannot run (e.g. a loader refusing a drawn value) is counted, not fatal
      const StudyResult result = RunSimulatedStudy(study, nullptr);
      draw.remaining = result.remaining;
      draw.tasks = StudyOutcome(study.db_path);
    } catch (const std::exception& e) {
      draw.error = e.what();  // `remaining` stays when the study ran and its analysis failed
      draw.tasks.clear();
    }
    if (!r.keep_databases) {
      for (const char* suffix : {"", "-wal", "-shm", ".lock"}) std::filesystem::remove(study.db_path + suffix);
    }
    std::filesystem::remove_all(overlay);
    const auto [cpu_s, peak_mb] = ProcessCpuAndPeak();
    draw.cost = DrawCost{1e-6 * static_cast<double>(MonotonicUs() - start_us), cpu_s - start_cpu_s, peak_mb};
    if (on_draw) on_draw(draw);
    out.draws.push_back(std::move(draw));
  }
  out.shards.push_back(std::to_string(r.shard.index) + "/" + std::to_string(r.shard.count));
  out.summary = SweepSummary(out.spec, out.draws);
  return out;
}

std::string SpecDifference(const SweepSpec& a, const SweepSpec& b) {
  std::string out;
  const auto differ = [&](const std::string& field, const std::string& x, const std::string& y) {
    if (x != y) out += (out.empty() ? "" : ", ") + field + " " + x + " against " + y;
  };
  const auto parameters = [](const SweepSpec& s) {
    std::string t;
    for (const SweepParameter& p : s.parameters) {
      t += (t.empty() ? "" : ",") + p.name + "=" + FormatNumber(p.lo) + ":" + FormatNumber(p.hi);
    }
    return "'" + t + "'";
  };
  differ("seed", std::to_string(a.seed), std::to_string(b.seed));
  differ("participants", std::to_string(a.participants), std::to_string(b.participants));
  differ("draws", std::to_string(a.draws), std::to_string(b.draws));
  differ("protocol", "'" + a.protocol + "'", "'" + b.protocol + "'");
  differ("parameters", parameters(a), parameters(b));
  return out;
}

SweepResult MergeSweeps(const std::vector<SweepResult>& parts, const std::vector<std::string>& names) {
  if (parts.empty()) throw Error("merge: no sweep results");
  const auto name = [&](std::size_t i) {
    return i < names.size() ? names[i] : "part " + std::to_string(i + 1);
  };
  SweepResult out;
  out.spec = parts.front().spec;
  std::map<int, std::pair<const SweepDraw*, std::size_t>> by_index;  // draw -> (the draw, its part)
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const SweepResult& p = parts[i];
    if (!(p.spec == out.spec)) {
      throw Error("merge: " + name(i) + " is a result of another sweep than " + name(0) + " (" +
                  SpecDifference(p.spec, out.spec) + "); only the shards of one sweep merge");
    }
    for (const std::string& s : p.shards) out.shards.push_back(s);
    for (const SweepDraw& d : p.draws) {
      const auto [at, fresh] = by_index.emplace(d.index, std::make_pair(&d, i));
      if (!fresh) {
        throw Error("merge: draw " + std::to_string(d.index) + " is in " + name(at->second.second) +
                    " and in " + name(i) + " (a shard given twice, or shards of two splits)");
      }
    }
  }
  for (const auto& [i, d] : by_index) out.draws.push_back(*d.first);
  out.summary = SweepSummary(out.spec, out.draws);
  return out;
}

void WriteSweepFile(const SweepResult& sweep, const std::filesystem::path& file) {
  // Replaced whole or not at all: a shard killed while writing leaves the previous file (--resume).
  WriteFileAtomically(file, JsonFileText(sweep.ToJson()));
}

SweepResult ReadSweepFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(file.string() + ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not JSON (" + std::string(e.what()) + ")");
  }
  return SweepResult::FromJson(j, file.string());
}

SweepTally SweepSummary(const SweepSpec& spec, const std::vector<SweepDraw>& draws) {
  SweepTally out;
  for (const SweepDraw& d : draws) {
    for (const auto& [task, metrics] : d.tasks) {
      for (const auto& [metric, m] : metrics) {
        MetricTally& s = out.tasks[task][metric];
        ++s.draws;
        if (!m.ordering.empty()) ++s.orderings[m.ordering];
        if (m.friedman_significant) ++s.friedman_significant;
        for (const PairOutcome& p : m.pairs) {
          const std::string a(model::ConditionName(p.a)), b(model::ConditionName(p.b));
          std::map<std::string, int>& c = s.pairs[a + " vs " + b];
          const std::string key = !p.significant ? "ns" : p.mean_diff_m < 0 ? a + "<" + b : a + ">" + b;
          for (const std::string& k : {a + "<" + b, a + ">" + b, std::string("ns")}) c.emplace(k, 0);
          ++c[key];
        }
      }
    }
  }
  out.draws = static_cast<int>(draws.size());
  for (const SweepDraw& d : draws) out.failed += d.error ? 1 : 0;
  out.complete = out.draws == spec.draws;
  return out;
}

namespace {

nlohmann::json OptionalJson(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json ToJson(const MetricOutcome& m) {
  nlohmann::json means = nlohmann::json::object();
  for (const auto& [c, v] : m.means) means[std::string(model::ConditionName(c))] = v;  // NaN is written as null
  nlohmann::json pairs = nlohmann::json::array();
  for (const PairOutcome& p : m.pairs) {
    pairs.push_back({{"a", model::ConditionName(p.a)},
                     {"b", model::ConditionName(p.b)},
                     {"mean_diff_m", p.mean_diff_m},
                     {"p_holm", OptionalJson(p.p_holm)},
                     {"significant", p.significant}});
  }
  nlohmann::json j{{"n", m.n},
                   {"means", means},
                   {"ordering", m.ordering},
                   {"friedman_p", OptionalJson(m.friedman_p)},
                   {"friedman_significant", m.friedman_significant},
                   {"pairs", pairs}};
  if (m.error) j["error"] = *m.error;
  return j;
}

// Reading a sweep file: every field checked, the error naming the file and the field's path.
class Reader {
 public:
  explicit Reader(std::string what) : what_(std::move(what)) {}
  const nlohmann::json& At(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) Fail(path + "." + key, "missing");
    return j.at(key);
  }
  template <typename T>
  T Get(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const nlohmann::json& v = At(j, key, path);
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      Fail(path + "." + key, "of the wrong type");
    }
  }
  // A number, or null for NaN (how nlohmann writes NaN).
  double Number(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const nlohmann::json& v = At(j, key, path);
    if (v.is_null()) return std::nan("");
    if (!v.is_number()) Fail(path + "." + key, "not a number");
    return v.get<double>();
  }
  std::optional<double> OptionalNumber(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const nlohmann::json& v = At(j, key, path);
    if (v.is_null()) return std::nullopt;
    if (!v.is_number()) Fail(path + "." + key, "not a number");
    return v.get<double>();
  }
  const nlohmann::json& Object(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const nlohmann::json& v = At(j, key, path);
    if (!v.is_object()) Fail(path + "." + key, "not an object");
    return v;
  }
  const nlohmann::json& Array(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const nlohmann::json& v = At(j, key, path);
    if (!v.is_array()) Fail(path + "." + key, "not an array");
    return v;
  }
  model::Condition Condition(const nlohmann::json& j, const std::string& key, const std::string& path) const {
    const std::string word = Get<std::string>(j, key, path);
    const std::optional<model::Condition> c = model::ParseCondition(word);
    if (!c) Fail(path + "." + key, "unknown condition '" + word + "', expected one of " + model::ConditionWords());
    return *c;
  }
  model::Task Task(const std::string& word, const std::string& path) const {
    const std::optional<model::Task> t = model::ParseTask(word);
    if (!t) Fail(path, "unknown task '" + word + "', expected one of " + model::TaskWords());
    return *t;
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& why) const {
    throw Error(what_ + ": " + field.substr(field.front() == '.' ? 1 : 0) + ": " + why);
  }

 private:
  std::string what_;
};

MetricOutcome ReadMetric(const Reader& r, const nlohmann::json& j, const std::string& path) {
  MetricOutcome m;
  m.n = r.Get<int>(j, "n", path);
  const nlohmann::json& means = r.Object(j, "means", path);
  for (const auto& [c, v] : means.items()) {
    const std::optional<model::Condition> condition = model::ParseCondition(c);
    if (!condition) r.Fail(path + ".means." + c, "unknown condition, expected one of " + model::ConditionWords());
    m.means[*condition] = r.Number(means, c, path + ".means");
  }
  m.ordering = r.Get<std::string>(j, "ordering", path);
  m.friedman_p = r.OptionalNumber(j, "friedman_p", path);
  m.friedman_significant = r.Get<bool>(j, "friedman_significant", path);
  if (j.contains("error")) m.error = r.Get<std::string>(j, "error", path);
  const nlohmann::json& pairs = r.Array(j, "pairs", path);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const std::string at = path + ".pairs[" + std::to_string(i) + "]";
    PairOutcome p;
    p.a = r.Condition(pairs[i], "a", at);
    p.b = r.Condition(pairs[i], "b", at);
    p.mean_diff_m = r.Number(pairs[i], "mean_diff_m", at);
    p.p_holm = r.OptionalNumber(pairs[i], "p_holm", at);
    p.significant = r.Get<bool>(pairs[i], "significant", at);
    m.pairs.push_back(p);
  }
  return m;
}

}  // namespace

nlohmann::json SweepResult::ToJson() const {
  nlohmann::json j_spec{{"seed", spec.seed}, {"participants", spec.participants}, {"draws", spec.draws},
                        {"protocol", spec.protocol}};
  for (const auto& p : spec.parameters) j_spec["parameters"].push_back({{"name", p.name}, {"lo", p.lo}, {"hi", p.hi}});
  nlohmann::json j_draws = nlohmann::json::array();
  for (const SweepDraw& d : draws) {
    nlohmann::json draw{{"index", d.index}, {"study_seed", d.study_seed}};
    for (const auto& [name, v] : d.values) draw["values"][name] = v;
    if (d.remaining) draw["remaining"] = *d.remaining;
    if (d.error) draw["error"] = *d.error;
    nlohmann::json tasks = nlohmann::json::object();
    for (const auto& [task, metrics] : d.tasks) {
      const std::string word(model::TaskName(task));
      for (const auto& [metric, m] : metrics) tasks[word][metric] = slb::studies::ToJson(m);
    }
    draw["tasks"] = tasks;
    j_draws.push_back(draw);
  }
  nlohmann::json tally = nlohmann::json::object();
  for (const auto& [task, metrics] : summary.tasks) {
    for (const auto& [metric, t] : metrics) {
      nlohmann::json orderings = nlohmann::json::object(), pairs = nlohmann::json::object();
      for (const auto& [k, c] : t.orderings) orderings[k] = c;
      for (const auto& [pair, counts] : t.pairs) {
        for (const auto& [k, c] : counts) pairs[pair][k] = c;
      }
      tally[std::string(model::TaskName(task))][metric] = {
          {"draws", t.draws}, {"orderings", orderings}, {"friedman_significant", t.friedman_significant}, {"pairs", pairs}};
    }
  }
  nlohmann::json out{{"kind", "slb-sweep"}, {"spec", j_spec}, {"draws", j_draws}};
  out["shards"] = shards;
  out["summary"] = nlohmann::json{{"draws", summary.draws},
                                  {"failed", summary.failed},
                                  {"complete", summary.complete},
                                  {"tasks", tally}};
  return out;
}

SweepResult SweepResult::FromJson(const nlohmann::json& j, const std::string& what) {
  const Reader r(what);
  if (!j.is_object() || j.value("kind", "") != "slb-sweep") {
    throw Error(what + ": not a sweep result (no \"kind\": \"slb-sweep\")");
  }
  SweepResult out;
  const nlohmann::json& spec = r.Object(j, "spec", "");
  out.spec.seed = r.Get<std::uint64_t>(spec, "seed", "spec");
  out.spec.participants = r.Get<int>(spec, "participants", "spec");
  out.spec.draws = r.Get<int>(spec, "draws", "spec");
  out.spec.protocol = r.Get<std::string>(spec, "protocol", "spec");
  const nlohmann::json& parameters = r.Array(spec, "parameters", "spec");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string at = "spec.parameters[" + std::to_string(i) + "]";
    out.spec.parameters.push_back({r.Get<std::string>(parameters[i], "name", at), r.Number(parameters[i], "lo", at),
                                   r.Number(parameters[i], "hi", at)});
  }
  out.shards = r.Get<std::vector<std::string>>(j, "shards", "");
  const nlohmann::json& draws = r.Array(j, "draws", "");
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const std::string at = "draws[" + std::to_string(i) + "]";
    const nlohmann::json& d = draws[i];
    SweepDraw draw;
    draw.index = r.Get<int>(d, "index", at);
    draw.study_seed = r.Get<std::uint64_t>(d, "study_seed", at);
    const nlohmann::json& values = r.Object(d, "values", at);
    for (const auto& [name, v] : values.items()) draw.values[name] = r.Number(values, name, at + ".values");
    if (d.contains("remaining")) draw.remaining = r.Get<int>(d, "remaining", at);
    if (d.contains("error")) draw.error = r.Get<std::string>(d, "error", at);
    const nlohmann::json& tasks = r.Object(d, "tasks", at);
    for (const auto& [task, metrics] : tasks.items()) {
      const nlohmann::json& by_metric = r.Object(tasks, task, at + ".tasks");
      for (const auto& [metric, m] : by_metric.items()) {
        draw.tasks[r.Task(task, at + ".tasks." + task)][metric] = ReadMetric(r, m, at + ".tasks." + task + "." + metric);
      }
    }
    out.draws.push_back(std::move(draw));
  }
  out.summary = SweepSummary(out.spec, out.draws);  // recomputed: it is what the draws say
  return out;
}

std::string SummaryTable(const SweepResult& sweep) {
  std::ostringstream o;
  const SweepTally& s = sweep.summary;
  o << "draws: " << s.draws << " of " << sweep.spec.draws << (s.complete ? "" : " (incomplete)")
    << ", failed: " << s.failed << "\n";
  for (const auto& [task, metrics] : s.tasks) {
    for (const auto& [metric, m] : metrics) {
      const int n = m.draws;
      o << "\n" << model::TaskName(task) << " / " << metric << " (" << n << " draws)\n";
      std::vector<std::pair<int, std::string>> ord;
      for (const auto& [k, c] : m.orderings) ord.emplace_back(-c, k);
      std::sort(ord.begin(), ord.end());
      for (const auto& [c, k] : ord) {
        char line[160];
        std::snprintf(line, sizeof line, "  %-28s %4d  %5.1f %%\n", k.c_str(), -c, 100.0 * -c / std::max(1, n));
        o << line;
      }
      char line[160];
      const int f = m.friedman_significant;
      std::snprintf(line, sizeof line, "  %-28s %4d  %5.1f %%\n", "Friedman p < 0.05", f, 100.0 * f / std::max(1, n));
      o << line;
      for (const auto& [pair, c] : m.pairs) {
        for (const auto& [k, v] : c) {
          if (k == "ns") continue;
          std::snprintf(line, sizeof line, "  %-28s %4d  %5.1f %%\n", (k + " (Holm p < 0.05)").c_str(), v,
                        100.0 * v / std::max(1, n));
          o << line;
        }
      }
    }
  }
  return o.str();
}

}  // namespace slb::studies
