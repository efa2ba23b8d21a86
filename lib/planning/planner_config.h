// Configuration of the planning layer (paper section II-C, eq. 1): the cost weights of the CoM
// planner, its gradient descent, and the reference generation (damped weighted pseudo-inverse of
// the CoM Jacobian with a posture term in its null space). Loaded from data/planning.toml; SI
// once loaded. The maths these numbers parameterise is in lib/planning/README.md.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>

namespace slb {
class DataFile;
}

namespace slb::planning {

/// Active joints per arm (J1..J4; J5..J7 are held).
inline constexpr int kJointsPerArm = 4;

struct PlannerConfig {
  /// gamma in V = gamma ||p - p_sup||^2 + zeta ||pd||^2 [cost / m^2]. > 0.
  double gamma{1.0};
  /// zeta [cost / (m/s)^2]. > 0.
  double zeta{0.01};
  /// Gradient-descent step as a fraction of the optimal fixed step 2 / (lambda_min + lambda_max)
  /// of the cost's Hessian (eigenvalues known in closed form). In (0, 1].
  double step_scale{1.0};
  /// Heavy-ball momentum (Polyak): d <- d - alpha g + beta (d - d_prev) with the optimal
  /// alpha = 4 / (sqrt(l_max) + sqrt(l_min))^2 (times step_scale) and
  /// beta = ((sqrt(kappa) - 1) / (sqrt(kappa) + 1))^2 for this quadratic; false: plain gradient
  /// descent with step_scale * 2 / (l_min + l_max). Both converge to the same minimiser.
  bool momentum{true};
  /// Iteration cap per plan. >= 1.
  int max_iterations{200};
  /// Stop when the largest gradient component is below this [cost / m]. > 0.
  double gradient_tolerance{1e-5};
  /// Start from the previous plan's CoM changes (same horizon) instead of zero.
  bool warm_start{true};

  /// Damping lambda of dq = W^-1 Jc' (Jc W^-1 Jc' + lambda I)^-1 dp* [m^2 / rad^2]. >= 0.
  double damping{1e-4};
  /// Joint weights W (same for every arm, J1..J4); larger = that joint moves less. > 0.
  Eigen::Vector4d joint_weights{Eigen::Vector4d::Ones()};
  /// Rate of the null-space posture term [1/s]: stage k moves the fraction
  /// min(1, k_null * k * stage_dt) of the null-space projection of (q_home - q). >= 0.
  double k_null_per_s{0.5};

  /// Throws slb::Error "<source>: <field path>: <what>" when a value is not finite or outside the
  /// bounds of Visit (FieldChecker: the bounds a file is read with).
  void Validate(const std::string& source = "PlannerConfig") const;

  /// The fields of data/planning.toml and their layout, declared once (common/config_fields.h).
  template <class Archive>
  void Visit(Archive* a);
};

/// Reads data/planning.toml-format files; errors name file, line and field.
PlannerConfig LoadPlannerConfig(const std::filesystem::path& file);
PlannerConfig PlannerConfigFromDataFile(const slb::DataFile& file);
/// data/planning.toml from slb::DataDir().
PlannerConfig LoadDefaultPlannerConfig();

}  // namespace slb::planning
