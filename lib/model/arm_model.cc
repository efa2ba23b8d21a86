#include "model/arm_model.h"

#include <algorithm>
#include <string>
#include <vector>

#include "common/config_fields.h"
#include "common/data_file.h"
#include "common/error.h"

namespace slb::model {

double ArmModel::MovingMass() const {
  double m = 0.0;
  for (int i = 0; i < kArmJoints; ++i) {
    if (neglect_last_segment && i == kArmJoints - 1) continue;
    m += link_mass_kg[i];
  }
  return m;
}

double ArmModel::TotalMass() const {
  double m = base_mass_kg;
  for (double l : link_mass_kg) m += l;
  return m;
}

namespace {
// Physically possible ranges for a robot arm of this class (a typo such as 1e9 rad/s or 1e6 kg is
// refused, not simulated): Gen3 itself is 1.40 rad/s, 39 N m, 1.4 kg per link, 0.2 m per joint
// offset (data/robots/gen3.toml); these bounds are a few times that, not the robot's limits.
constexpr double kMaxJointSpeedRadps = 2 * M_PI;      // one turn per second
constexpr double kMaxJointAccelRadps2 = 100.0;
constexpr double kMaxJointTorqueNm = 1000.0;
constexpr double kMaxLinkMassKg = 50.0;
constexpr double kMaxOffsetM = 2.0;                   // a joint origin, a link CoM
constexpr double kMaxPositionLimitRad = 4 * M_PI;     // two turns either way

constexpr Field kOffset{.unit = Dimension::kLength, .bound = Closed(-kMaxOffsetM, kMaxOffsetM)};
constexpr Field kLinkMass{.unit = Dimension::kMass, .bound = Closed(1e-6, kMaxLinkMassKg)};
constexpr Field kAngle{.unit = Dimension::kAngle};

// One [[joint]] table: the joint and its child link.
struct JointRow {
  std::string child;
  Pose origin{Pose::Identity()};
  JointLimits limits;
  double child_mass_kg{0.0};
  Vec3 child_com{Vec3::Zero()};
};

template <class Archive>
void VisitJoint(Archive* j, JointRow* r) {
  std::string name;
  j->Visit("name", &name, {.optional = true});  // for people: the joints are taken in order
  j->Visit("child", &r->child);
  Vec3 xyz = Vec3::Zero(), rpy = Vec3::Zero();
  j->Visit("origin_xyz", &xyz, kOffset);
  j->Visit("origin_rpy", &rpy, kAngle);
  r->origin = MakePose(xyz, rpy);
  JointLimits& lim = r->limits;
  // Position limits: both or neither (continuous).
  const Field position{.unit = Dimension::kAngle,
                       .bound = Closed(-kMaxPositionLimitRad, kMaxPositionLimitRad),
                       .optional = true};
  double lower = lim.lower_rad, upper = lim.upper_rad;
  const bool has_lower = j->Visit("lower", &lower, position);
  const bool has_upper = j->Visit("upper", &upper, position);
  j->Check(has_lower ? "upper" : "lower", has_lower == has_upper,
           "missing field (give both limits or neither)");
  if (has_lower && has_upper) {
    j->Check("upper", lower < upper, "expected upper > lower");
    lim.lower_rad = lower;
    lim.upper_rad = upper;
  }
  j->Visit("velocity_limit", &lim.velocity_radps,
           {.unit = Dimension::kAngularVelocity, .bound = Closed(1e-6, kMaxJointSpeedRadps)});
  j->Visit("acceleration_limit", &lim.acceleration_radps2,
           {.unit = Dimension::kAngularAcceleration, .bound = Closed(1e-6, kMaxJointAccelRadps2)});
  j->Visit("effort_limit", &lim.effort_nm,
           {.unit = Dimension::kTorque, .bound = Closed(1e-6, kMaxJointTorqueNm)});
  j->Visit("child_mass", &r->child_mass_kg, kLinkMass);
  j->Visit("child_com", &r->child_com, kOffset);
  j->ReadElsewhere("child_inertia");  // lib/sim's LoadArmInertias
}

// The fields of data/robots/*.toml and their layout, declared once (common/config_fields.h).
template <class Archive>
void Visit(Archive* a, ArmModel* m) {
  a->Visit("name", &m->name);
  a->Table("base", [&](auto* t) {
    t->Visit("mass", &m->base_mass_kg, kLinkMass);
    t->Visit("com", &m->base_com, kOffset);
    t->ReadElsewhere("inertia");  // lib/sim's LoadArmInertias
  });
  std::vector<JointRow> joints;
  a->Tables("joint", &joints, [](auto* j, JointRow* r) { VisitJoint(j, r); });
  a->Check(
      "joint", joints.size() == static_cast<std::size_t>(kArmJoints),
      "expected " + std::to_string(kArmJoints) + " [[joint]] tables, found " + std::to_string(joints.size()));
  if (a->ok()) {
    for (int i = 0; i < kArmJoints; ++i) {
      m->joint_origin[i] = joints[i].origin;
      m->limits[i] = joints[i].limits;
      m->link_mass_kg[i] = joints[i].child_mass_kg;
      m->link_com[i] = joints[i].child_com;
    }
  }
  a->Table("end_effector", [&](auto* t) {
    Vec3 xyz = Vec3::Zero(), rpy = Vec3::Zero();
    t->Visit("origin_xyz", &xyz, {.unit = Dimension::kLength});
    t->Visit("origin_rpy", &rpy, kAngle);
    m->end_effector = MakePose(xyz, rpy);
  });
  a->Table("points", [&](auto* t) {
    // Each point is the origin of a joint's child link, named by that link.
    const auto point = [&](const char* key, int* link) {
      std::string name;
      if (!t->Visit(key, &name)) return;
      const auto it =
          std::find_if(joints.begin(), joints.end(), [&](const JointRow& r) { return r.child == name; });
      t->Check(key, it != joints.end(), "'" + name + "' is not the child link of any joint");
      if (it != joints.end()) *link = static_cast<int>(it - joints.begin());
    };
    point("shoulder", &m->shoulder_link);
    point("elbow", &m->elbow_link);
    point("wrist", &m->wrist_link);
    t->Check("elbow", m->shoulder_link <= m->elbow_link && m->elbow_link <= m->wrist_link,
             "expected shoulder <= elbow <= wrist along the chain");
  });
}

}  // namespace

ArmModel LoadArmModel(const std::filesystem::path& file) {
  const DataFile f = DataFile::Load(file);
  ArmModel m;
  ReadFields(f, [&](FieldReader* a) { Visit(a, &m); });
  return m;
}

FullJoints WithHeldJoints(const ArmModel& model, const ActiveJoints& q_active) {
  FullJoints q;
  q.head<kActiveJoints>() = q_active;
  for (int i = 0; i < kArmJoints - kActiveJoints; ++i) q[kActiveJoints + i] = model.held_rad[i];
  return q;
}

namespace {
// Jacobian columns of point p w.r.t. the active joints whose child index <= last_link.
void PointJacobianOf(const ArmData& d, const Vec3& p, int last_link, PointJacobian* jac) {
  for (int j = 0; j < kActiveJoints; ++j) {
    if (j > last_link) {
      jac->col(j).setZero();
      continue;
    }
    const Vec3 axis = d.link_pose[j].linear().col(2);
    jac->col(j) = axis.cross(p - d.link_pose[j].translation());
  }
}
}  // namespace

void ArmKinematics(const ArmModel& model, const Pose& root, const FullJoints& q, ArmData* data) {
  ArmData& d = *data;
  d.q = q;
  Pose x = root * model.mount;  // base frame
  for (int i = 0; i < kArmJoints; ++i) {
    x = x * model.joint_origin[i];
    x.rotate(Eigen::AngleAxisd(q[i], Vec3::UnitZ()));
    d.link_pose[i] = x;
    d.link_com[i] = x * model.link_com[i];
  }
  d.end_effector_pose = x * model.end_effector;
  d.shoulder = d.link_pose[model.shoulder_link].translation();
  d.elbow = d.link_pose[model.elbow_link].translation();
  d.wrist = d.link_pose[model.wrist_link].translation();

  double mass = 0.0;
  d.com.setZero();
  d.jac_com.setZero();
  for (int i = 0; i < kArmJoints; ++i) {
    if (model.neglect_last_segment && i == kArmJoints - 1) continue;
    const double m = model.link_mass_kg[i];
    mass += m;
    d.com += m * d.link_com[i];
    PointJacobian jl;
    PointJacobianOf(d, d.link_com[i], i, &jl);
    d.jac_com += m * jl;
  }
  d.com /= mass;
  d.jac_com /= mass;
  PointJacobianOf(d, d.elbow, model.elbow_link, &d.jac_elbow);
  PointJacobianOf(d, d.wrist, model.wrist_link, &d.jac_wrist);
}

}  // namespace slb::model
