#include "planning/reference_generator.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace slb::planning {

void ReferenceGenerator::Setup(const PlannerConfig& config) {
  config.Validate();
  config_ = config;
  dq_.setZero(kMaxJoints, kMaxHorizon);
  r_.setZero(kReferenceRowsPerArm * kMaxArms, kMaxHorizon);
  setup_ = true;
}

ReferenceResult ReferenceGenerator::Generate(const ReferenceInput& in, const ChangeMatrix& dp, int n,
                                             double h) {
  SLB_DEMAND(setup_, "ReferenceGenerator::Generate before Setup");
  SLB_DEMAND(in.num_arms >= 0 && in.num_arms <= kMaxArms, "ReferenceInput: num_arms out of 0..kMaxArms");
  SLB_DEMAND(n >= 0 && n <= kMaxHorizon, "ReferenceGenerator: n out of 0..kMaxHorizon");
  SLB_DEMAND(n == 0 || (h > 0.0 && std::isfinite(h)), "ReferenceGenerator: stage duration must be > 0");
  ReferenceResult out;
  if (in.num_arms == 0) {  // no arms (HOnly): nothing to move, no reference rows
    dq_.setZero();
    return out;
  }
  const int nj = kJointsPerArm * in.num_arms;
  for (int i = 0; i < nj; ++i) {
    SLB_DEMAND(in.qd_max(i) > 0.0, "ReferenceInput: qd_max must be > 0");
  }

  // Joints beyond 4 num_arms do not exist: zero their Jacobian columns and posture error.
  ComJacobian jc = in.jac_com;
  jc.rightCols(kMaxJoints - nj).setZero();
  JointVector w_inv;
  for (int a = 0; a < kMaxArms; ++a)
    w_inv.segment<kJointsPerArm>(kJointsPerArm * a) = config_.joint_weights.cwiseInverse();
  const Eigen::Matrix<double, kMaxJoints, 2> winv_jct = w_inv.asDiagonal() * jc.transpose();
  const Eigen::Matrix2d a_mat = jc * winv_jct;

  // A = V diag(mu) V'; A^+ keeps mu > tol, (A + lambda I)^-1 keeps mu + lambda > tol.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig;
  eig.computeDirect(a_mat);
  const double tol = 1e-12 * std::max(a_mat.trace(), 1e-300);
  Eigen::Matrix2d a_pinv = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d a_damped_inv = Eigen::Matrix2d::Zero();
  for (int i = 0; i < 2; ++i) {
    const double mu = eig.eigenvalues()(i);
    const Eigen::Vector2d v = eig.eigenvectors().col(i);
    if (mu > tol) {
      a_pinv += v * v.transpose() / mu;
    } else {
      out.rank_deficient = true;
    }
    if (mu + config_.damping > tol) a_damped_inv += v * v.transpose() / (mu + config_.damping);
  }
  task_map_ = winv_jct * a_damped_inv;
  null_.setIdentity();
  null_.noalias() -= winv_jct * (a_pinv * jc);

  JointVector posture = in.q_home - in.q;
  posture.tail(kMaxJoints - nj).setZero();
  null_step_.noalias() = null_ * posture;

  JointVector prev = JointVector::Zero();
  for (int k = 1; k <= n; ++k) {
    const double fraction = std::min(1.0, config_.k_null_per_s * static_cast<double>(k) * h);
    JointVector step = task_map_ * dp.col(k - 1) + fraction * null_step_ - prev;
    for (int i = 0; i < nj; ++i) {
      const double limit = in.qd_max(i) * h;
      if (std::abs(step(i)) > limit) {
        step(i) = std::copysign(limit, step(i));
        ++out.clamped_steps;
      }
    }
    step.tail(kMaxJoints - nj).setZero();
    const JointVector dq = prev + step;
    dq_.col(k - 1) = dq;
    const Eigen::Vector2d com_change = jc * dq;
    out.com_error_max = std::max(out.com_error_max, (com_change - dp.col(k - 1)).cwiseAbs().maxCoeff());
    for (int a = 0; a < in.num_arms; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      const Eigen::Vector4d dqa = dq.segment<kJointsPerArm>(kJointsPerArm * a);
      const Eigen::Vector4d stepa = step.segment<kJointsPerArm>(kJointsPerArm * a);
      const ArmJacobian& j = in.jac_arm[ua];
      auto col = r_.col(k - 1).segment<kReferenceRowsPerArm>(kReferenceRowsPerArm * a);
      col.segment<3>(0) = in.p_elbow[ua] + j.topRows<3>() * dqa;
      col.segment<3>(3) = j.topRows<3>() * stepa / h;
      col.segment<3>(6) = in.p_wrist[ua] + j.bottomRows<3>() * dqa;
      col.segment<3>(9) = j.bottomRows<3>() * stepa / h;
    }
    prev = dq;
  }
  return out;
}

}  // namespace slb::planning
