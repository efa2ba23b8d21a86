#include "protocol/protocol.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "common/data_file.h"
#include "common/error.h"

namespace slb::protocol {

namespace {

bool Contains(const std::vector<std::string>& list, const std::string& word) {
  return std::find(list.begin(), list.end(), word) != list.end();
}

std::string Joined(const std::vector<std::string>& list) {
  std::string out;
  for (const auto& w : list) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// Typos must not pass silently: every key of `table` must be one of `allowed`.
void RequireKnownKeys(const TableView& table, const std::vector<std::string>& allowed) {
  for (const auto& key : table.Keys()) {
    if (!Contains(allowed, key)) table.Fail(key, "unknown field (expected one of " + Joined(allowed) + ")");
  }
}

double NonNegativeQuantity(const TableView& table, std::string_view key, Dimension d) {
  const double v = table.Quantity(key, d);
  if (v < 0) table.Fail(key, "expected a value >= 0");
  return v;
}

}  // namespace

const std::vector<std::string>& KnownTasks() {
  static const std::vector<std::string> kTasks{"frontal_bow", "lateral_bow"};
  return kTasks;
}

const std::vector<std::string>& KnownConditions() {
  static const std::vector<std::string> kConditions{"HOnly", "NoComp", "Comp"};
  return kConditions;
}

Protocol ParseProtocol(std::string_view text, const std::string& name) {
  const DataFile file = DataFile::FromString(text, name);
  const TableView root = file.root();
  RequireKnownKeys(root, {"name", "description", "units", "tasks", "conditions", "trials_per_condition",
                          "treadmill", "max_duration", "stop_rules", "rest", "countdown"});
  Protocol p;
  p.source_name = name;
  p.source_text = std::string(text);
  p.name = root.String("name");
  if (p.name.empty() || p.name.find_first_of(" \t\n") != std::string::npos) {
    root.Fail("name", "expected a non-empty name without spaces");
  }
  p.description = root.StringOr("description", "");

  for (const TableView& t : root.TableArray("tasks")) {
    RequireKnownKeys(t, {"name", "stance", "description"});
    TaskSpec task{t.String("name"), t.StringOr("stance", ""), t.StringOr("description", "")};
    if (!Contains(KnownTasks(), task.name)) {
      t.Fail("name", "unknown task '" + task.name + "' (expected one of " + Joined(KnownTasks()) + ")");
    }
    for (const auto& other : p.tasks) {
      if (other.name == task.name) t.Fail("name", "duplicate task '" + task.name + "'");
    }
    p.tasks.push_back(std::move(task));
  }
  if (p.tasks.empty()) root.Fail("tasks", "expected at least one [[tasks]] entry");

  p.conditions = root.Strings("conditions");
  if (p.conditions.empty()) root.Fail("conditions", "expected at least one condition");
  std::set<std::string> seen;
  for (const auto& c : p.conditions) {
    if (!Contains(KnownConditions(), c)) {
      root.Fail("conditions", "unknown condition '" + c + "' (expected one of " + Joined(KnownConditions()) + ")");
    }
    if (!seen.insert(c).second) root.Fail("conditions", "duplicate condition '" + c + "'");
  }

  const std::int64_t n = root.Integer("trials_per_condition");
  if (n <= 0 || n > 1000) root.Fail("trials_per_condition", "expected an integer in 1 .. 1000");
  p.trials_per_condition = static_cast<int>(n);

  const TableView treadmill = root.Table("treadmill");
  RequireKnownKeys(treadmill, {"speed", "direction"});
  const std::string direction = treadmill.StringOr("direction", "backward");
  if (direction != "backward") treadmill.Fail("direction", "expected \"backward\" (the bow tasks move the belt backward)");
  p.treadmill_speed_mps = treadmill.PositiveQuantity("speed", Dimension::kVelocity);
  p.max_duration_s = root.PositiveQuantity("max_duration", Dimension::kTime);

  const TableView stop = root.Table("stop_rules");
  RequireKnownKeys(stop, {"button_release", "foot_lift"});
  p.stop_on_button_release = stop.Bool("button_release");
  p.stop_on_foot_lift = stop.Bool("foot_lift");

  p.rest_s = NonNegativeQuantity(root, "rest", Dimension::kTime);
  p.countdown_s = NonNegativeQuantity(root, "countdown", Dimension::kTime);
  return p;
}

Protocol LoadProtocol(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open the protocol file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseProtocol(text.str(), file.string());
}

std::vector<TrialPlan> ExpandTrials(const Protocol& protocol) {
  std::vector<TrialPlan> plans;
  plans.reserve(protocol.tasks.size() * protocol.conditions.size() *
                static_cast<std::size_t>(protocol.trials_per_condition));
  for (const auto& task : protocol.tasks) {
    for (const auto& condition : protocol.conditions) {
      for (int rep = 1; rep <= protocol.trials_per_condition; ++rep) {
        TrialPlan plan;
        plan.index = static_cast<int>(plans.size());
        plan.task = task.name;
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
