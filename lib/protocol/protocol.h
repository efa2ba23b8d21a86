// A study protocol (DESIGN.md section 6): which tasks, in which order, under which conditions,
// how many trials, the treadmill speed, the time limit and stop rules, the rest and countdown
// between trials. Read from a TOML file (protocols/*.toml, see protocols/README.md) with
// errors "file:line: field: what"; another study is another file, not new code.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/trial_executor.h"

namespace slb::protocol {

/// One task of the protocol (a bow), with the instructions the experimenter reads out.
struct TaskSpec {
  std::string name;         // "frontal_bow" or "lateral_bow"
  std::string stance;       // where and how the participant stands
  std::string description;  // what the participant does
};

struct Protocol {
  std::string name;
  std::string description;
  std::vector<TaskSpec> tasks;          // in the order they are run (task-major)
  std::vector<std::string> conditions;  // in the order they are run within each task
  int trials_per_condition{5};
  double treadmill_speed_mps{0.04};     // backward belt speed, > 0, m/s
  double max_duration_s{7.5};           // time limit of one trial, s
  bool stop_on_button_release{true};
  bool stop_on_foot_lift{true};
  double rest_s{30.0};                  // pause after each trial, s (>= 0)
  double countdown_s{3.0};              // countdown before the belt starts, s (>= 0)
  std::string source_name;              // the file it was read from
  std::string source_text;              // that file's text, stored with each session
};

/// The task and condition names this software knows how to run.
const std::vector<std::string>& KnownTasks();
const std::vector<std::string>& KnownConditions();

/// Parses `text` as a protocol file named `name`. Throws slb::Error "name:line: field: what" for
/// a missing or mistyped field, an unknown field, task or condition, a duplicate task or
/// condition, and non-positive speeds, durations and counts.
Protocol ParseProtocol(std::string_view text, const std::string& name);
/// Reads and parses `file`.
Protocol LoadProtocol(const std::filesystem::path& file);

/// The trials in the order they are run: task-major, then condition order, then repetition
/// (2 tasks x 3 conditions x 5 = 30 for the paper's protocol); index = position in this list.
std::vector<TrialPlan> ExpandTrials(const Protocol& protocol);

}  // namespace slb::protocol
