// Gen3 forward kinematics from the robot description vs the independent DH table (FACTS §1), and
// every Jacobian vs central finite differences.
#include "model/arm_model.h"

#include <gtest/gtest.h>

#include <random>

#include "common/data_file.h"
#include "test_paths.h"

namespace slb::model {
namespace {

struct DhRow {
  double alpha, a, d, theta_offset;
};
struct DhTable {
  double base_alpha;
  std::array<DhRow, kArmJoints> rows;
};

DhTable LoadDh(bool published) {
  const DataFile f = DataFile::Load(test::Data("robots/gen3_dh.toml"));
  DhTable t;
  t.base_alpha = f.root().Table("base").Quantity("alpha", Dimension::kAngle);
  const auto rows = f.root().TableArray("row");
  EXPECT_EQ(rows.size(), static_cast<size_t>(kArmJoints));
  for (int i = 0; i < kArmJoints; ++i) {
    t.rows[i] = {rows[i].Quantity("alpha", Dimension::kAngle), rows[i].Quantity("a", Dimension::kLength),
                 rows[i].Quantity(published ? "d_published" : "d", Dimension::kLength),
                 rows[i].Quantity("theta_offset", Dimension::kAngle)};
  }
  return t;
}

// Classical DH: T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha). Returns frames 0..7 (0 = after the base
// rotation; frame i's z axis is the axis of joint i+1, frame 7 is the tool).
std::array<Pose, kArmJoints + 1> DhFrames(const DhTable& t, const FullJoints& q) {
  std::array<Pose, kArmJoints + 1> out;
  Pose x = Pose::Identity();
  x.rotate(Eigen::AngleAxisd(t.base_alpha, Vec3::UnitX()));
  out[0] = x;
  for (int i = 0; i < kArmJoints; ++i) {
    const DhRow& r = t.rows[i];
    x.rotate(Eigen::AngleAxisd(q[i] + r.theta_offset, Vec3::UnitZ()));
    x.translate(Vec3(r.a, 0, r.d));
    x.rotate(Eigen::AngleAxisd(r.alpha, Vec3::UnitX()));
    out[i + 1] = x;
  }
  return out;
}

double DistanceToLine(const Vec3& p, const Vec3& o, const Vec3& dir) {
  return (p - o - (p - o).dot(dir) * dir).norm();
}

FullJoints RandomQ(const ArmModel& m, std::mt19937* rng) {
  FullJoints q;
  for (int i = 0; i < kArmJoints; ++i) {
    const double lo = m.limits[i].continuous() ? -3.141592653589793 : m.limits[i].lower_rad;
    const double hi = m.limits[i].continuous() ? 3.141592653589793 : m.limits[i].upper_rad;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(*rng);
  }
  return q;
}

class Gen3Test : public ::testing::Test {
 protected:
  ArmModel arm_ = LoadArmModel(test::Data("robots/gen3.toml"));
};

TEST_F(Gen3Test, MassesMatchTheRobotDescription) {
  // FACTS §1: about 8.19 kg per arm with the vision bracelet.
  EXPECT_NEAR(arm_.TotalMass(), 1.697 + 1.3773 + 2 * 1.1636 + 0.9302 + 2 * 0.6781 + 0.5, 1e-12);
  EXPECT_NEAR(arm_.TotalMass(), 8.19, 0.01);
  EXPECT_NEAR(arm_.MovingMass(), arm_.TotalMass() - 1.697 - 0.5, 1e-12);
  EXPECT_TRUE(arm_.limits[0].continuous());
  // Kinova's current limits (ros2_kortex gen3_macro.xacro, commit 7e0ac342).
  EXPECT_DOUBLE_EQ(arm_.limits[1].upper_rad, 2.24);
  EXPECT_DOUBLE_EQ(arm_.limits[3].lower_rad, -2.57);
  EXPECT_DOUBLE_EQ(arm_.limits[5].upper_rad, 2.09);
}

TEST_F(Gen3Test, ForwardKinematicsAgreesWithDhTable) {
  const DhTable dh = LoadDh(false);
  const DhTable dh_pub = LoadDh(true);
  std::mt19937 rng(42);
  ArmData d;
  double worst_tool = 0, worst_axis = 0, worst_rot = 0, worst_pub = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const FullJoints q = RandomQ(arm_, &rng);
    ArmKinematics(arm_, Pose::Identity(), q, &d);
    const auto frames = DhFrames(dh, q);
    worst_tool = std::max(worst_tool, (d.end_effector_pose.translation() - frames[7].translation()).norm());
    worst_rot = std::max(worst_rot, (d.end_effector_pose.linear() - frames[7].linear()).cwiseAbs().maxCoeff());
    // Each URDF joint i+1 axis (z of link i) is the DH frame i z axis, the same line in space.
    for (int i = 0; i < kArmJoints; ++i) {
      const Vec3 axis_urdf = d.link_pose[i].linear().col(2);
      const Vec3 axis_dh = frames[i].linear().col(2);
      worst_axis = std::max(worst_axis, 1.0 - std::abs(axis_urdf.dot(axis_dh)));
      worst_axis = std::max(worst_axis, DistanceToLine(d.link_pose[i].translation(), frames[i].translation(), axis_dh));
    }
    worst_pub = std::max(worst_pub, (d.end_effector_pose.translation() - DhFrames(dh_pub, q)[7].translation()).norm());
  }
  EXPECT_LT(worst_tool, 1e-6) << "tool position, m";
  EXPECT_LT(worst_rot, 1e-6) << "tool orientation";
  EXPECT_LT(worst_axis, 1e-6) << "joint axes";
  EXPECT_LT(worst_pub, 5e-4) << "the guide's rounded table, m";
}

TEST_F(Gen3Test, ZeroPostureIsStraightUp) {
  ArmData d;
  ArmKinematics(arm_, Pose::Identity(), FullJoints::Zero(), &d);
  // Sum of the z offsets: 0.15643 + 0.12838 + 0.21038 + 0.21038 + 0.20843 + 0.10593 + 0.10593 + 0.061525.
  EXPECT_NEAR(d.end_effector_pose.translation().z(), 1.187385, 1e-9);
  EXPECT_NEAR(d.end_effector_pose.translation().head<2>().norm(), 0.0, 0.03);
}

TEST_F(Gen3Test, JacobiansMatchCentralFiniteDifferences) {
  std::mt19937 rng(7);
  const Pose root = MakePose(Vec3(0.1, -0.2, 1.0), Vec3(0.3, -0.4, 1.2));
  ArmData d, dp, dm;
  const double h = 1e-6;
  double worst = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const FullJoints q = RandomQ(arm_, &rng);
    ArmKinematics(arm_, root, q, &d);
    for (int j = 0; j < kActiveJoints; ++j) {
      FullJoints qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      ArmKinematics(arm_, root, qp, &dp);
      ArmKinematics(arm_, root, qm, &dm);
      const Vec3 fd_elbow = (dp.elbow - dm.elbow) / (2 * h);
      const Vec3 fd_wrist = (dp.wrist - dm.wrist) / (2 * h);
      const Vec3 fd_com = (dp.com - dm.com) / (2 * h);
      worst = std::max({worst, (fd_elbow - d.jac_elbow.col(j)).cwiseAbs().maxCoeff(),
                        (fd_wrist - d.jac_wrist.col(j)).cwiseAbs().maxCoeff(),
                        (fd_com - d.jac_com.col(j)).cwiseAbs().maxCoeff()});
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST_F(Gen3Test, ComIsMassWeightedMeanOfLinkComs) {
  ArmData d;
  FullJoints q;
  q << 0.3, -0.7, 1.1, 1.9, -0.4, 0.8, 0.2;
  ArmKinematics(arm_, Pose::Identity(), q, &d);
  // Independent: link CoMs recomputed from the pose chain, the last link excluded (paper II-B).
  Vec3 sum = Vec3::Zero();
  double m = 0;
  for (int i = 0; i < kArmJoints - 1; ++i) {
    sum += arm_.link_mass_kg[i] * (d.link_pose[i] * arm_.link_com[i]);
    m += arm_.link_mass_kg[i];
  }
  EXPECT_LT((d.com - sum / m).norm(), 1e-12);
  EXPECT_NEAR(m, arm_.MovingMass(), 1e-12);
}

TEST_F(Gen3Test, ShoulderDoesNotMoveWithActiveJointsBeyondJ1) {
  ArmData d;
  FullJoints q = FullJoints::Zero();
  ArmKinematics(arm_, Pose::Identity(), q, &d);
  const Vec3 shoulder = d.shoulder;
  q[1] = 1.0;
  q[2] = -0.5;
  q[3] = 2.0;
  ArmKinematics(arm_, Pose::Identity(), q, &d);
  EXPECT_LT((d.shoulder - shoulder).norm(), 1e-12);
  EXPECT_TRUE(d.jac_elbow.col(3).isZero(0.0)) << "J4 does not move the elbow (origin on its axis)";
}

}  // namespace
}  // namespace slb::model
