// Condensing of one arm's MPC problem (paper eqs. 2-3) into the QP of qp_problem.h.
//
// Per arm: q, qd in R^4 (J1-J4), u = joint accelerations, zero-order hold over stages of dt.
// Task output y = [p_elbow, v_elbow, p_wrist, v_wrist] (world frame, m and m/s), linearised at q0:
//   p(q) ~ p0 + J (q - q0),  v ~ J qd,  J = [J_elbow; J_wrist] (6 x 4, m/rad).
// Cost  sum_{k=1..N} (y_k - r_k)'Q(y_k - r_k) + u_{k-1}'R u_{k-1}
//                    + (u_{k-1} - u_{k-2})'(W/dt^2)(u_{k-1} - u_{k-2}),  u_{-1} = u_prev,
// written as 1/2 x'P x + g'x + constant with x = [u_0; ...; u_{N-1}]:
//   P = 2 [kron(Cq'Cq, J'Qp J) + kron(Cv'Cv, J'Qv J) + kron(I, R) + kron(D'D, W/dt^2)]
//   g_i = 2 J' sum_k (Cq_ki Qp e^p_k + Cv_ki Qv e^v_k) - 2 delta_i0 (W/dt^2) u_prev
//   e^p_k = p0 + (k+1) dt J qd0 - r^p_k,   e^v_k = J qd0 - r^v_k   (k = 0..N-1 is stage k+1)
// Bounds: q_min <= q_{k+1} <= q_max, |qd_{k+1}| <= qd_max, |u_k| <= u_max, shifted by the free
// response (q0 + (k+1) dt qd0, qd0).
#pragma once

#include <Eigen/Core>

#include "mpc/mpc_config.h"
#include "mpc/qp_problem.h"
#include "mpc/qp_structure.h"

namespace slb::mpc {

using Jacobian = Eigen::Matrix<double, 6, kJoints>;  // rows: elbow xyz, wrist xyz
using Vector6 = Eigen::Matrix<double, 6, 1>;
using ReferenceMatrix = Eigen::Matrix<double, kOutputs, Eigen::Dynamic>;  // 12 x N, column k = r_{k+1}

/// What the caller gives per arm and per control cycle.
struct ArmInput {
  Vector4 q_rad{Vector4::Zero()};
  Vector4 qd_rad_s{Vector4::Zero()};
  Jacobian jacobian{Jacobian::Zero()};  // d[p_elbow; p_wrist]/dq at q (world frame)
  Vector6 p0_m{Vector6::Zero()};        // [p_elbow; p_wrist] at q (world frame)
  ReferenceMatrix reference;            // 12 x N in y order; sized once by the caller
  Vector4 u_prev_rad_s2{Vector4::Zero()};  // previously applied command (jerk continuity)
};

/// Weights after eq. 4 (diagonals).
struct StageWeights {
  Vector12 q_diag;
  Vector4 r_diag;
  Vector4 w_diag;
};

/// The dense P of a structured QP from its Kronecker factors (allocates; exports and tests).
Eigen::MatrixXd DenseHessian(const QpStructure& s, const ArmQp& qp);

class ArmQpBuilder {
 public:
  /// Allocates the buffers for `structure` (kept by pointer).
  void Setup(const QpStructure* structure);
  /// Fills `qp` (already sized) for one arm; the dense P only if `qp` was sized with it.
  /// Allocates nothing.
  void Build(const ArmInput& in, const StageWeights& w, const MpcConfig& limits, ArmQp* qp);

 private:
  void BuildDenseHessian(ArmQp* qp) const;
  void LinearTermAndBounds(const ArmInput& in, const StageWeights& w, const MpcConfig& limits,
                           const Vector6& qp_diag, const Vector6& qv_diag, ArmQp* qp);
  const QpStructure* s_{nullptr};
  Eigen::Matrix<double, 6, Eigen::Dynamic> ep_, ev_;  // Qp e^p_k and Qv e^v_k per stage
};

}  // namespace slb::mpc
