// The study's tasks and conditions (paper III), shared by the virtual lab and the protocol runner.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace slb::sim {

enum class Task { kFrontalBow, kLateralBow };
enum class Condition { kHOnly, kNoComp, kComp };

std::string_view TaskName(Task t);            // "frontal_bow", "lateral_bow"
std::string_view ConditionName(Condition c);  // "HOnly", "NoComp", "Comp"
std::optional<Task> ParseTask(std::string_view s);
std::optional<Condition> ParseCondition(std::string_view s);

}  // namespace slb::sim
