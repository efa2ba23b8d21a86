#include "model/backpack.h"

#include "common/data_file.h"
#include "common/error.h"

namespace slb::model {

double BackpackModel::TotalMass() const {
  double m = fixed_mass_kg;
  for (const ArmModel& a : arms) m += a.TotalMass() - a.base_mass_kg;
  return m;
}

BackpackModel LoadBackpack(const std::filesystem::path& file, int num_arms) {
  const DataFile f = DataFile::Load(file);
  const TableView root = f.root();
  const TableView bp = root.Table("backpack");
  BackpackModel b;
  b.in_trunk = MakePose(bp.Vector3("in_trunk_xyz", Dimension::kLength), bp.Vector3("in_trunk_rpy", Dimension::kAngle));
  double mass = bp.PositiveQuantity("frame_mass", Dimension::kMass);
  Vec3 moment = mass * bp.Vector3("frame_com", Dimension::kLength);
  if (root.Has("converter")) {
    for (const TableView& c : root.TableArray("converter")) {
      const double m = c.PositiveQuantity("mass", Dimension::kMass);
      mass += m;
      moment += m * c.Vector3("com", Dimension::kLength);
    }
  }
  const auto mounts = root.TableArray("mount");
  if (mounts.empty() || static_cast<int>(mounts.size()) > kMaxArms) {
    root.Fail("mount", "expected 1 to " + std::to_string(kMaxArms) + " [[mount]] tables");
  }
  if (num_arms > static_cast<int>(mounts.size())) {
    throw Error(file.string() + ": " + std::to_string(num_arms) + " arms asked for but the file mounts only " +
                std::to_string(mounts.size()));
  }
  const int n = num_arms < 0 ? static_cast<int>(mounts.size()) : num_arms;
  for (int i = 0; i < n; ++i) {
    const TableView& mt = mounts[i];
    ArmModel arm = LoadArmModel(file.parent_path() / mt.String("robot"));
    arm.mount_name = mt.String("name");
    arm.mount = MakePose(mt.Vector3("xyz", Dimension::kLength), mt.Vector3("rpy", Dimension::kAngle));
    const auto home = mt.Numbers("home", Dimension::kAngle, kArmJoints);
    const auto held = mt.Numbers("held", Dimension::kAngle, kArmJoints - kActiveJoints);
    for (int j = 0; j < kArmJoints; ++j) {
      arm.home_rad[j] = home[j];
      if (home[j] < arm.limits[j].lower_rad || home[j] > arm.limits[j].upper_rad) {
        mt.Fail("home", "J" + std::to_string(j + 1) + " is outside its position limits");
      }
    }
    for (int j = 0; j < kArmJoints - kActiveJoints; ++j) arm.held_rad[j] = held[j];
    arm.neglect_last_segment = mt.BoolOr("neglect_last_segment", true);
    // The base link is fixed to the backpack: a fixed part.
    const Vec3 base_com_b = arm.mount * arm.base_com;
    mass += arm.base_mass_kg;
    moment += arm.base_mass_kg * base_com_b;
    b.arms.push_back(std::move(arm));
  }
  b.fixed_mass_kg = mass;
  b.fixed_com = moment / mass;
  return b;
}

}  // namespace slb::model
