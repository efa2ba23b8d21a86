// A participant's physics model for the sim tests.
#pragma once

#include <filesystem>

#include "model/system_model.h"
#include "sim/body.h"

namespace slb::sim::test {

inline std::filesystem::path Data(const char* rel) { return std::filesystem::path(SLB_TEST_DATA_DIR) / rel; }

inline model::SystemModel Physics(double height, double mass, bool backpack) {
  const model::AnthropometricTable table = model::LoadAnthropometricTable(Data("anthropometrics/winter.toml"));
  model::SystemModel m{model::ComputeHumanSegments(table, height, mass), std::nullopt, model::HumanComMode::kWholeBody};
  if (backpack) {
    m.backpack = model::LoadBackpack(Data("backpack.toml"));
    for (auto& a : m.backpack->arms) a.neglect_last_segment = false;
  }
  return m;
}

inline BodyInputs HomeInputs(const model::SystemModel& m) {
  BodyInputs in;
  for (int a = 0; a < model::kMaxArms; ++a) {
    in.q[a].setZero();
    if (a < m.num_arms())
      for (int j = 0; j < model::kArmJoints; ++j) in.q[a][j] = m.backpack->arms[a].home_rad[j];
  }
  return in;
}

inline TrialBehaviour Still(const ParticipantTraits& p) {
  TrialBehaviour b;
  b.reach_fraction = p.reach_fraction;
  b.balance_margin = p.balance_margin;
  b.sway.amplitude_rad = 0.0;
  return b;
}

}  // namespace slb::sim::test
