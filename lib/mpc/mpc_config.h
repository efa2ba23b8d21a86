// Configuration of the MPC of paper section II-C (eqs. 2-4), loaded from data/mpc.toml.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <string_view>

#include "model/types.h"

namespace slb {
class TableView;
}

namespace slb::mpc {

inline constexpr int kJoints = model::kActiveJoints;  // active joints J1-J4 per arm
inline constexpr int kOutputs = model::kOutputsPerArm;  // y = [p_elbow, v_elbow, p_wrist, v_wrist]
using model::kMaxArms;
using model::kMaxHorizon;

using Vector4 = Eigen::Matrix<double, kJoints, 1>;
using Vector12 = Eigen::Matrix<double, kOutputs, 1>;

/// Acceptance tolerances and iteration cap of the QP solver (see lib/mpc/README.md, KKT check).
struct SolverSettings {
  double primal_tolerance_abs{1e-9};  // constraint units (rad, rad/s, rad/s^2)
  double dual_tolerance_rel{1e-8};    // relative to max(|P x|, |q|, |A'y|)
  double dual_tolerance_abs{1e-9};    // cost-gradient units
  int max_iterations{400};            // active-set changes per solve

  /// The fields of data/mpc.toml's [solver], declared once (common/config_fields.h).
  template <class Archive>
  void Visit(Archive* a);
};

/// Per-arm weights and limits of eqs. 3-4 (all SI).
struct MpcConfig {
  int horizon{20};              // N stages
  double stage_dt_s{0.02};      // dt of each stage (zero-order hold on u)
  Vector12 q0_diag{Vector12::Ones()};  // Q_r0 diagonal in y order [pe, ve, pw, vw]
  Vector4 r0_diag{Vector4::Constant(0.01)};  // R_r0 diagonal, s^4/rad^2
  Vector4 w_diag{Vector4::Constant(1e-5)};   // W diagonal on jerk, s^6/rad^2
  // Eq. 4's K_0 and the estimator's K_F must be on one scale: K_F = ||D K||_F with D = diag(1 on
  // position rows, tau on velocity rows), tau = estimation.toml's gain_norm.velocity_time_constant
  // (lib/estimation/README.md). With the shipped noise and tau = 10 ms the steady K_F is 3.57, so
  // K_0 = 4 gives a steady tracking factor 1 - K_F/K_0 = 0.11, above the floor; occlusions raise
  // K_F and the factor reaches the floor. A change of tau or of the estimator's noise rescales K_F:
  // K_0 must follow (tests/control/adaptive_weights_test.cc fails when the steady factor sits on
  // the floor).
  double k0{4.0};               // K_0 of eq. 4
  double tracking_floor{0.05};  // lower clamp of (1 - K_F/K_0), > 0
  Vector4 q_min_rad{-6.2832, -2.205, -6.2832, -2.535};  // data/mpc.toml [limits]: the arm's less the driver's margin
  Vector4 q_max_rad{6.2832, 2.205, 6.2832, 2.535};
  Vector4 qd_max_rad_s{Vector4::Constant(1.3963)};
  Vector4 u_max_rad_s2{Vector4::Constant(1.56)};
  SolverSettings solver;

  /// The one check of a configuration, whoever built it (a command-line override, code): the
  /// bounds and rules of Visit (horizon in 1 .. kMaxHorizon, positive stage time, ordered limits,
  /// positive weights), by FieldChecker; a file is held to them as it is read.
  /// slb::Error "<source>: <field path>: <what was expected>".
  void Validate(const std::string& source) const;

  /// The fields of data/mpc.toml and their layout, declared once (common/config_fields.h).
  template <class Archive>
  void Visit(Archive* a);
};

/// Reads and validates an MPC configuration; bad values are slb::Error naming file, line, field.
MpcConfig LoadMpcConfig(const std::filesystem::path& file);
MpcConfig ParseMpcConfig(std::string_view toml_text, std::string_view name);
MpcConfig MpcConfigFromTable(const TableView& root);

/// Eq. 4 with the floor: the factor multiplying Q_r0 and the one multiplying R_r0 for K_F >= 0.
double TrackingFactor(const MpcConfig& config, double k_f);
double EffortFactor(const MpcConfig& config, double k_f);

}  // namespace slb::mpc
