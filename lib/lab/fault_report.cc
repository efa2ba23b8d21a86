#include "lab/fault_report.h"

#include <cmath>
#include <cstdio>

namespace slb::lab {

std::string FormatDuration(double seconds) {
  char text[32];
  if (!std::isfinite(seconds)) return "? s";
  if (std::abs(seconds) < 1.0) {
    std::snprintf(text, sizeof(text), "%.0f ms", seconds * 1e3);
    // 0.5 s reads better than 500 ms for the round values the options use.
    if (std::abs(seconds * 10 - std::round(seconds * 10)) < 1e-9 && seconds != 0) {
      std::snprintf(text, sizeof(text), "%.1f s", seconds);
    }
  } else if (std::abs(seconds) < 10.0) {
    std::snprintf(text, sizeof(text), "%.1f s", seconds);
  } else {
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  }
  return text;
}

std::string ArmStateWord(int state) {
  switch (state) {
    case 0:
      return "unconfigured";
    case 1:
      return "inactive";
    case 2:
      return "active";
    case 3:
      return "fault";
    default:
      return "unknown (" + std::to_string(state) + ")";
  }
}

namespace {

std::string Belt(const FaultState& s) {
  if (!s.belt_started) return "Belt: never started.";
  if (s.belt_stop_confirmed) return "Belt: stopped, confirmed by its status.";
  return "Belt: its stop was NOT confirmed within 2 s: stop the treadmill at its own controls.";
}

std::string Arms(const FaultState& s) {
  if (!model::WearsBackpack(s.condition)) return "";
  std::string text = " Arms: ";
  if (model::ControllerOn(s.condition) && (s.controller_silent || !s.controller_heard)) {
    text += "no commands from slb-controller, so their drivers brake and hold";
  } else if (model::ControllerOn(s.condition)) {
    text += "slb-controller holds them";
  } else {
    text += "held still (no controller in " + std::string(model::ConditionName(s.condition)) + ")";
  }
  if (s.arm_status_age_s < 0 || s.num_arms <= 0) return text + "; no arm status heard.";
  text += "; last arm status: ";
  for (int a = 0; a < s.num_arms; ++a) {
    text += (a > 0 ? ", " : "") + ArmStateWord(s.arm_state[static_cast<std::size_t>(a)]);
  }
  return text + " (" + FormatDuration(s.arm_status_age_s) + " before the end).";
}

std::string Next(const FaultState& s) {
  const std::string retry = "then Enter to retry (n = leave it for later, q = quit).";
  switch (s.source) {
    case FaultSource::kLab:
      return " Next: start or restart `slb-lab --session`, " + retry;
    case FaultSource::kController:
      return " Next: start or restart `slb-controller --session`, " + retry;
    case FaultSource::kOther:
      break;
  }
  return " Next: Enter to retry (n = leave it for later, q = quit).";
}

}  // namespace

std::string DescribeFault(const FaultState& s) {
  std::string text = s.what + s.where;
  text += s.at_s >= 0 ? ", " + FormatDuration(s.at_s) + " into the trial. " : ", before the belt started. ";
  return text + Belt(s) + Arms(s) + Next(s);
}

}  // namespace slb::lab
