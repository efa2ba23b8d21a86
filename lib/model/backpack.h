// The backpack that carries the arms (data/backpack.toml), rigidly attached to the trunk
// (paper assumption iii). Fixed parts (frame, converters, the arms' base links) count with the
// trunk (paper II-B); the arms' moving links enter the system CoM through their kinematics.
#pragma once

#include <filesystem>
#include <vector>

#include "model/arm_model.h"

namespace slb::model {

struct BackpackModel {
  Pose in_trunk{Pose::Identity()};  // backpack frame B in the trunk frame T
  double fixed_mass_kg{0.0};        // frame + converters + arm base links
  Vec3 fixed_com{Vec3::Zero()};     // CoM of the fixed parts, in B
  std::vector<ArmModel> arms;       // one per [[mount]], at most kMaxArms

  /// Fixed parts plus every arm's moving links: what the participant carries.
  double TotalMass() const;
};

/// Reads a backpack file; each mount's robot file is resolved relative to the backpack file's
/// folder. `num_arms` < 0 keeps every mount, otherwise the first `num_arms` (error if fewer).
BackpackModel LoadBackpack(const std::filesystem::path& file, int num_arms = -1);

}  // namespace slb::model
