// A serial 7-joint arm (Kinova Gen3) as data, and its kinematics with J5..J7 held.
//
// Model / Data split (Pinocchio style): ArmModel holds the constants read from a robot file
// (joint origins, link masses and CoMs, limits) and the arm's mount on the backpack; ArmData holds
// every quantity the kinematics computes, fixed-size, so evaluating allocates nothing.
//
// Kinematics: the frame of link i in the backpack frame is
//   X_i = X_mount * X_base * prod_{j<=i} (origin_j * Rz(q_j)),
// every joint axis being z of its child frame. For a revolute joint with world axis a_j through
// o_j, the derivative of a point p carried by a later link is dp/dq_j = a_j x (p - o_j).
// The arm CoM is c = sum_l m_l c_l / sum_l m_l over the moving links (J1's child onwards; the
// base link is fixed to the backpack); its Jacobian w.r.t. the active joints J1..J4 is
// J_c = sum_l m_l J_{c_l} / m.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "model/types.h"

namespace slb::model {

struct JointLimits {
  double lower_rad{-1e9};       // -1e9 / 1e9 for continuous joints
  double upper_rad{1e9};
  double velocity_radps{0.0};
  double acceleration_radps2{0.0};
  double effort_nm{0.0};
  bool continuous() const { return lower_rad <= -1e8; }
};

struct ArmModel {
  std::string name;                         // robot name from the file
  std::string mount_name;                   // "left", "right", ...
  std::array<Pose, kArmJoints> joint_origin;  // child frame in parent frame at q = 0
  std::array<JointLimits, kArmJoints> limits;
  std::array<double, kArmJoints> link_mass_kg;  // child link of each joint
  std::array<Vec3, kArmJoints> link_com;        // in the child link frame, m
  double base_mass_kg{0.0};
  Vec3 base_com{Vec3::Zero()};              // in the base frame
  Pose end_effector{Pose::Identity()};      // fixed, in the last link frame
  Pose mount{Pose::Identity()};             // base frame in the backpack frame
  std::array<double, kArmJoints> home_rad{};           // hold posture (NoComp)
  std::array<double, kArmJoints - kActiveJoints> held_rad{};  // J5..J7 while controlled
  bool neglect_last_segment{true};          // paper II-B: the last segment's weight is neglected
  // Link (joint index 0..6) whose frame origin is each named point.
  int shoulder_link{1};
  int elbow_link{3};
  int wrist_link{5};

  /// Mass of the moving links that enter the CoM (J1's child onwards, minus the last if neglected).
  double MovingMass() const;
  /// Total mass of the arm including the base link.
  double TotalMass() const;
};

/// Reads a robot file (data/robots/gen3.toml); errors name the file and the field.
ArmModel LoadArmModel(const std::filesystem::path& file);

using ActiveJoints = Eigen::Matrix<double, kActiveJoints, 1>;
using FullJoints = Eigen::Matrix<double, kArmJoints, 1>;
using PointJacobian = Eigen::Matrix<double, 3, kActiveJoints>;

struct ArmData {
  FullJoints q{FullJoints::Zero()};
  std::array<Pose, kArmJoints> link_pose;  // link frames in the frame given as `root`
  std::array<Vec3, kArmJoints> link_com;   // link CoMs in the root frame
  Pose end_effector_pose{Pose::Identity()};
  Vec3 shoulder{Vec3::Zero()}, elbow{Vec3::Zero()}, wrist{Vec3::Zero()};
  Vec3 com{Vec3::Zero()};                  // CoM of the moving links
  PointJacobian jac_elbow{PointJacobian::Zero()};
  PointJacobian jac_wrist{PointJacobian::Zero()};
  PointJacobian jac_com{PointJacobian::Zero()};
};

/// The full 7-vector of joint angles from the four active ones and the model's held J5..J7.
FullJoints WithHeldJoints(const ArmModel& model, const ActiveJoints& q_active);

/// Forward kinematics and Jacobians (w.r.t. J1..J4) of all named points and the CoM, in the frame
/// `root` (root = pose of the backpack frame in the world gives world quantities; identity gives
/// backpack-frame quantities). Allocation-free.
void ArmKinematics(const ArmModel& model, const Pose& root, const FullJoints& q, ArmData* data);

}  // namespace slb::model
