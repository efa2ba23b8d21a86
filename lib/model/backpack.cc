#include "model/backpack.h"

#include <array>
#include <string>
#include <vector>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::model {

double BackpackModel::TotalMass() const {
  double m = fixed_mass_kg;
  for (const ArmModel& a : arms) m += a.TotalMass() - a.base_mass_kg;
  return m;
}

namespace {

// A backpack a person wears: parts up to 50 kg, within a metre of the trunk / backpack frame.
constexpr double kMaxPartKg = 50.0, kMaxOffsetM = 1.0;
constexpr Field kOffset{.unit = Dimension::kLength, .bound = Closed(-kMaxOffsetM, kMaxOffsetM)};
constexpr Field kPartMass{.unit = Dimension::kMass, .bound = Closed(1e-6, kMaxPartKg)};
constexpr Field kAngle{.unit = Dimension::kAngle};

// A fixed part: its mass and CoM in the backpack frame.
struct Part {
  double mass_kg{0.0};
  Vec3 com{Vec3::Zero()};
};

// One [[mount]]: an arm (its robot file, read here) on the backpack, and its postures.
template <class Archive>
void VisitMount(Archive* t, ArmModel* arm) {
  std::string name;
  std::filesystem::path robot;
  Vec3 xyz = Vec3::Zero(), rpy = Vec3::Zero();
  std::array<double, kArmJoints> home{};
  std::array<double, kArmJoints - kActiveJoints> held{};
  bool neglect = true;
  t->Visit("name", &name);
  t->Visit("robot", &robot);
  t->Visit("xyz", &xyz, kOffset);
  t->Visit("rpy", &rpy, kAngle);
  t->Visit("home", &home, kAngle);
  t->Visit("held", &held, kAngle);
  t->Visit("neglect_last_segment", &neglect, {.optional = true});
  if (!t->ok()) return;
  *arm = LoadArmModel(robot);
  arm->mount_name = name;
  arm->mount = MakePose(xyz, rpy);
  for (int j = 0; j < kArmJoints; ++j) {
    t->Check("home", home[j] >= arm->limits[j].lower_rad && home[j] <= arm->limits[j].upper_rad,
             "J" + std::to_string(j + 1) + " is outside its position limits");
  }
  arm->home_rad = home;
  arm->held_rad = held;
  arm->neglect_last_segment = neglect;
}

// The fields of data/backpack*.toml and their layout, declared once (common/config_fields.h).
template <class Archive>
void Visit(Archive* a, BackpackModel* b, Part* frame, std::vector<Part>* converters) {
  a->Table("backpack", [&](auto* t) {
    Vec3 xyz = Vec3::Zero(), rpy = Vec3::Zero();
    t->Visit("in_trunk_xyz", &xyz, kOffset);
    t->Visit("in_trunk_rpy", &rpy, kAngle);
    b->in_trunk = MakePose(xyz, rpy);
    t->Visit("frame_mass", &frame->mass_kg, kPartMass);
    t->Visit("frame_com", &frame->com, kOffset);
  });
  a->Tables("converter", converters,
            [](auto* c, Part* p) {
              c->Visit("mass", &p->mass_kg, kPartMass);
              c->Visit("com", &p->com, kOffset);
            },
            {.optional = true});
  a->Tables("mount", &b->arms, [](auto* t, ArmModel* arm) { VisitMount(t, arm); });
  a->Check("mount", !b->arms.empty() && static_cast<int>(b->arms.size()) <= kMaxArms,
           "expected 1 to " + std::to_string(kMaxArms) + " [[mount]] tables");
}

}  // namespace

BackpackModel LoadBackpack(const std::filesystem::path& file, int num_arms) {
  const DataFile f = DataFile::Load(file);
  BackpackModel b;
  Part frame;
  std::vector<Part> converters;
  ReadFields(f, [&](FieldReader* a) { Visit(a, &b, &frame, &converters); });
  if (num_arms > static_cast<int>(b.arms.size())) {
    throw Error(file.string() + ": " + std::to_string(num_arms) +
                " arms asked for but the file mounts only " + std::to_string(b.arms.size()));
  }
  if (num_arms >= 0) b.arms.resize(static_cast<std::size_t>(num_arms));
  double mass = frame.mass_kg;
  Vec3 moment = frame.mass_kg * frame.com;
  for (const Part& c : converters) {
    mass += c.mass_kg;
    moment += c.mass_kg * c.com;
  }
  for (const ArmModel& arm : b.arms) {
    // The base link is fixed to the backpack: a fixed part.
    mass += arm.base_mass_kg;
    moment += arm.base_mass_kg * (arm.mount * arm.base_com);
  }
  b.fixed_mass_kg = mass;
  b.fixed_com = moment / mass;
  return b;
}

}  // namespace slb::model
