#include "protocol/protocol.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/numbers.h"
#include "common/text.h"

namespace slb::protocol {

namespace {

// A name of the protocol's (a task's, a condition's): printable, no spaces and at most 32 bytes, so
// it fits the status table and the prompt.
template <class Archive>
bool VisitName(Archive* t, std::string_view key, std::string* name) {
  if (!t->Visit(key, name, {.printable = true})) return false;
  t->Check(key, !name->empty() && name->size() <= 32 && name->find(' ') == std::string::npos,
           "'" + *name + "': expected a name of 1 to 32 characters without spaces");
  return t->ok();
}

// A quantity in (lo, hi] (lo_open) or [lo, hi], SI; `unit` names hi's unit in the message.
template <class Archive>
void VisitBounded(Archive* t, std::string_view key, double* v, Dimension d, double lo, double hi,
                  bool lo_open, const char* unit) {
  if (!t->Visit(key, v, {.unit = d})) return;
  t->Check(key, (lo_open ? *v > lo : *v >= lo) && *v <= hi,
           std::string("expected a value ") + (lo_open ? "> " : ">= ") + FormatNumber(lo) + " and at most " +
               FormatNumber(hi) + " " + unit);
}

// One [[tasks]] table: the toolkit's task by its name or its bow.
template <class Archive>
void VisitTask(Archive* t, TaskSpec* task, const std::vector<TaskSpec>& before) {
  VisitName(t, "name", &task->name);
  std::string bow;
  const bool by_bow = t->Visit("bow", &bow, {.optional = true});
  t->Visit("stance", &task->stance, {.optional = true, .printable = true});
  t->Visit("description", &task->description, {.optional = true, .printable = true});
  if (!t->ok()) return;
  std::optional<model::Task> kind = model::ParseTask(task->name);
  if (by_bow) {
    const std::optional<model::Task> bowed = model::ParseBow(bow);
    t->Check("bow", bowed.has_value(), "unknown bow '" + bow + "' (expected frontal or lateral)");
    if (!t->ok()) return;
    t->Check("bow", !kind || *kind == *bowed,
             "task '" + task->name + "' is the toolkit's name of another bow");
    kind = bowed;
  }
  t->Check("name", kind.has_value(),
           "unknown task '" + task->name + "' (expected one of " + model::TaskWords() +
               ", or give its bow: bow = \"frontal\" or \"lateral\")");
  if (!t->ok()) return;
  task->task = *kind;
  for (const TaskSpec& other : before) {
    t->Check(by_bow ? "bow" : "name", other.task != task->task,
             "duplicate task '" + task->name + "' (each bow once)");
    t->Check("name", other.name != task->name, "duplicate task '" + task->name + "'");
  }
}

// A condition the protocol names `label`, meaning `kind`: each condition once, by name and by meaning.
template <class Archive>
void AddCondition(Archive* t, std::string_view key, const std::string& label, model::Condition kind,
                  Protocol* p) {
  for (std::size_t k = 0; k < p->conditions.size(); ++k) {
    t->Check(key, p->condition_names[k] != label, "duplicate condition '" + label + "'");
    t->Check(key, p->conditions[k] != kind,
             "condition '" + label + "' means the same as '" + p->condition_names[k] + "' (" +
                 std::string(model::ConditionName(kind)) + "): each condition once");
  }
  if (!t->ok()) return;
  p->conditions.push_back(kind);
  p->condition_names.push_back(label);
}

// One [[conditions]] table: a condition named by the protocol, with its semantics.
struct ConditionTable {
  std::string label;
  bool backpack{false};
  bool controller{false};
};

constexpr std::array<Word<TrialOrder>, 3> kOrders{{{"fixed", TrialOrder::kFixed},
                                                   {"random", TrialOrder::kRandom},
                                                   {"latin_square", TrialOrder::kLatinSquare}}};

// The fields of protocols/*.toml and their layout, declared once (common/config_fields.h), with
// the protocol's rules.
template <class Archive>
void Visit(Archive* a, Protocol* p) {
  a->Visit("name", &p->name, {.printable = true});
  a->Check("name", !p->name.empty() && p->name.find_first_of(" \t\n") == std::string::npos,
           "expected a non-empty name without spaces");
  a->Visit("description", &p->description, {.optional = true, .printable = true});

  a->Tables("tasks", &p->tasks, [&](auto* t, TaskSpec* task) { VisitTask(t, task, p->tasks); });
  a->Check("tasks", !p->tasks.empty(), "expected at least one [[tasks]] entry");

  // conditions = ["HOnly", ...] (the toolkit's names), or [[conditions]] tables that name a
  // condition and give its semantics: name = "Baseline", backpack = false, controller = false.
  if (a->HoldsTables("conditions")) {
    std::vector<ConditionTable> tables;
    a->Tables("conditions", &tables, [&](auto* c, ConditionTable* row) {
      VisitName(c, "name", &row->label);
      c->Visit("backpack", &row->backpack);
      c->Visit("controller", &row->controller);
      if (!c->ok()) return;
      const std::optional<model::Condition> kind = model::ConditionFor(row->backpack, row->controller);
      c->Check("controller", kind.has_value(),
               "the controller drives the arms on the backpack: controller = true needs backpack = true");
      if (!c->ok()) return;
      const std::optional<model::Condition> builtin = model::ParseCondition(row->label);
      c->Check("name", !builtin || *builtin == *kind,
               "'" + row->label + "' is the toolkit's name of another condition (" +
                   std::string(builtin ? model::EquipmentText(*builtin) : "") + ")");
      AddCondition(c, "name", row->label, *kind, p);
    });
  } else {
    std::vector<std::string> words;
    a->Visit("conditions", &words, {.printable = true});
    for (const std::string& c : words) {
      const std::optional<model::Condition> kind = model::ParseCondition(c);
      a->Check("conditions", kind.has_value(),
               "unknown condition '" + c + "' (expected one of " + model::ConditionWords() +
                   ", or [[conditions]] tables with name, backpack and controller)");
      if (!a->ok()) break;
      AddCondition(a, "conditions", c, *kind, p);
    }
  }
  a->Check("conditions", !p->conditions.empty(), "expected at least one condition");

  a->Visit("trials_per_condition", &p->trials_per_condition, {.bound = Closed(1, 1000)});
  a->Table("treadmill", [&](auto* t) {
    VisitBounded(t, "speed", &p->treadmill_speed_mps, Dimension::kVelocity, 0.0, kMaxBeltSpeedMps, true,
                 "m/s");
    std::string direction = "backward";
    t->Visit("direction", &direction, {.optional = true});
    t->Check("direction", direction == "backward",
             "expected \"backward\" (the bow tasks move the belt backward)");
  });
  VisitBounded(a, "max_duration", &p->max_duration_s, Dimension::kTime, 0.0, kMaxTrialDurationS, true, "s");
  a->Table("stop_rules", [&](auto* t) {
    t->Visit("button_release", &p->stop_on_button_release);
    t->Visit("foot_lift", &p->stop_on_foot_lift);
  });
  VisitBounded(a, "rest", &p->rest_s, Dimension::kTime, 0.0, kMaxRestS, false, "s");
  VisitBounded(a, "countdown", &p->countdown_s, Dimension::kTime, 0.0, kMaxCountdownS, false, "s");

  a->Table("order",
           [&](auto* t) {
             std::string mode;
             if (t->Visit("mode", &mode)) {
               const auto it = std::find_if(kOrders.begin(), kOrders.end(),
                                            [&](const auto& w) { return w.first == mode; });
               t->Check("mode", it != kOrders.end(),
                        "unknown order '" + mode + "' (expected fixed, random or latin_square)");
               if (it != kOrders.end()) p->order = it->second;
             }
             const bool seeded = t->Visit("seed", &p->order_seed, {.optional = true});
             t->Check("seed", !seeded || p->order == TrialOrder::kRandom,
                      "a seed is used only with mode = \"random\"");
             t->Check("mode", seeded || p->order != TrialOrder::kRandom,
                      "a random order needs a seed (seed = 1, ...): the orders must be reproducible");
           },
           {.optional = true});
}

}  // namespace

Protocol ParseProtocol(std::string_view text, const std::string& name) {
  const DataFile file = DataFile::FromString(text, name);
  Protocol p;
  p.source_name = name;
  p.source_text = std::string(text);
  ReadFields(file, [&](FieldReader* a) { Visit(a, &p); });
  return p;
}

std::string Protocol::TaskLabel(model::Task t) const {
  for (const auto& task : tasks) {
    if (task.task == t && !task.name.empty()) return task.name;
  }
  return std::string(model::TaskName(t));
}

std::string Protocol::ConditionLabel(model::Condition c) const {
  for (std::size_t k = 0; k < conditions.size() && k < condition_names.size(); ++k) {
    if (conditions[k] == c) return condition_names[k];
  }
  return std::string(model::ConditionName(c));
}

Protocol LoadProtocol(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the protocol file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseProtocol(text.str(), file.string());
}

std::vector<int> SeededPermutation(int n, std::uint64_t seed) {
  std::vector<int> out(static_cast<std::size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = i;
  std::mt19937_64 rng(seed);  // its output sequence is fixed by the C++ standard, unlike std::shuffle's use of it
  for (int i = n - 1; i > 0; --i) {
    // j uniform in 0..i: draws at or above the largest multiple of (i + 1) are rejected.
    const std::uint64_t range = static_cast<std::uint64_t>(i) + 1;
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % range;
    std::uint64_t draw = rng();
    while (draw >= limit) draw = rng();
    std::swap(out[static_cast<std::size_t>(i)], out[static_cast<std::size_t>(draw % range)]);
  }
  return out;
}

std::vector<std::vector<int>> BalancedLatinSquare(int n) {
  if (n <= 0) return {};
  // First row 0, 1, n-1, 2, n-2, ...; row r adds r to every entry (mod n).
  std::vector<int> first;
  for (int k = 0, lo = 1, hi = n - 1; k < n; ++k) {
    if (k == 0) {
      first.push_back(0);
    } else if (k % 2 == 1) {
      first.push_back(lo++);
    } else {
      first.push_back(hi--);
    }
  }
  std::vector<std::vector<int>> rows;
  for (int r = 0; r < n; ++r) {
    std::vector<int> row;
    for (const int v : first) row.push_back((v + r) % n);
    rows.push_back(std::move(row));
  }
  if (n % 2 == 1 && n > 1) {
    for (int r = 0; r < n; ++r) rows.emplace_back(rows[static_cast<std::size_t>(r)].rbegin(), rows[static_cast<std::size_t>(r)].rend());
  }
  return rows;
}

std::uint64_t ParticipantOrderSeed(const Protocol& protocol, const std::string& participant_id) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bit
  for (const char c : participant_id) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::uint64_t z = protocol.order_seed ^ h;  // SplitMix64 finaliser (Steele et al. 2014)
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

namespace {

// Cyclic Latin square row r of n: r, r+1, ... (mod n).
std::vector<int> CyclicRow(int n, int r) {
  std::vector<int> row;
  for (int k = 0; k < n; ++k) row.push_back((k + r) % n);
  return row;
}

// The order of tasks and, for each task (in file order), of its conditions (indices into the
// protocol's lists) for `who`.
void BlockOrder(const Protocol& protocol, const OrderFor& who, std::vector<int>* tasks,
                std::vector<std::vector<int>>* conditions) {
  const int nt = static_cast<int>(protocol.tasks.size()), nc = static_cast<int>(protocol.conditions.size());
  switch (protocol.order) {
    case TrialOrder::kFixed:
      *tasks = CyclicRow(nt, 0);
      conditions->assign(static_cast<std::size_t>(nt), CyclicRow(nc, 0));
      return;
    case TrialOrder::kRandom: {
      std::mt19937_64 seeds(ParticipantOrderSeed(protocol, who.participant_id));
      *tasks = SeededPermutation(nt, seeds());
      conditions->clear();
      for (int t = 0; t < nt; ++t) conditions->push_back(SeededPermutation(nc, seeds()));
      return;
    }
    case TrialOrder::kLatinSquare: {
      const auto square = BalancedLatinSquare(nc);
      const int r = std::max(who.participant_number, 0);
      conditions->assign(static_cast<std::size_t>(nt), square[static_cast<std::size_t>(r) % square.size()]);
      *tasks = CyclicRow(nt, r % std::max(nt, 1));
      return;
    }
  }
}

}  // namespace

std::string DescribeOrder(const Protocol& protocol, const OrderFor& who) {
  switch (protocol.order) {
    case TrialOrder::kFixed: return "fixed";
    case TrialOrder::kRandom: return "random (seed " + std::to_string(ParticipantOrderSeed(protocol, who.participant_id)) + ")";
    case TrialOrder::kLatinSquare: {
      const std::size_t rows = BalancedLatinSquare(static_cast<int>(protocol.conditions.size())).size();
      return "latin_square row " + std::to_string(static_cast<std::size_t>(std::max(who.participant_number, 0)) % rows) +
             " of " + std::to_string(rows) + " (participant number " + std::to_string(who.participant_number) + ")";
    }
  }
  return "?";
}

std::vector<lab::TrialPlan> ExpandTrials(const Protocol& protocol, const OrderFor& who) {
  std::vector<lab::TrialPlan> plans;
  plans.reserve(protocol.tasks.size() * protocol.conditions.size() *
                static_cast<std::size_t>(protocol.trials_per_condition));
  std::vector<int> task_order;
  std::vector<std::vector<int>> condition_order;
  BlockOrder(protocol, who, &task_order, &condition_order);
  for (const int ti : task_order) {
    const TaskSpec& task = protocol.tasks[static_cast<std::size_t>(ti)];
    for (const int ci : condition_order[static_cast<std::size_t>(ti)]) {
      const model::Condition condition = protocol.conditions[static_cast<std::size_t>(ci)];
      for (int rep = 1; rep <= protocol.trials_per_condition; ++rep) {
        lab::TrialPlan plan;
        plan.index = static_cast<int>(plans.size());
        plan.task = task.task;
        plan.condition = condition;
        plan.repetition = rep;
        plan.repetitions = protocol.trials_per_condition;
        plan.treadmill_speed_mps = protocol.treadmill_speed_mps;
        plan.max_duration_s = protocol.max_duration_s;
        plan.stop_on_button_release = protocol.stop_on_button_release;
        plan.stop_on_foot_lift = protocol.stop_on_foot_lift;
        plans.push_back(std::move(plan));
      }
    }
  }
  return plans;
}

}  // namespace slb::protocol
