// Structure of the condensed per-arm MPC QP (lib/mpc/README.md, "Condensing").
//
// Variables x = [u_0; ...; u_{N-1}] in R^{4N}, stage-major (x[4i + j] = u_i of joint j, rad/s^2).
// With a zero-order hold over stages of dt, the state after stage k (k = 0..N-1 is state k+1) is
//   q_{k+1}  = q_0 + (k+1) dt qd_0 + sum_{i<=k} dt^2 (k - i + 1/2) u_i      (Cq, N x N)
//   qd_{k+1} = qd_0 + sum_{i<=k} dt u_i                                   (Cv, N x N)
// so the constraint matrix is A = [kron(Cq, I4); kron(Cv, I4); I_{4N}] (m = 12N rows: rows 0..4N-1
// bound positions, 4N..8N-1 velocities, 8N..12N-1 accelerations). The Hessian is
//   P = kron(Cq'Cq, Mp) + kron(Cv'Cv, Mv) + kron(I, Mr) + kron(D'D, Mw)
// with the N x N factors fixed by (N, dt) and computed here once, and 4x4 Mp, Mv, Mr, Mw per solve.
// Products with A and A' use the cumulative-sum form of Cq and Cv: O(N) instead of O(N^2).
#pragma once

#include <Eigen/Core>

namespace slb::mpc {

class QpStructure {
 public:
  QpStructure() = default;
  /// Allocates and fills the N x N factors; N >= 1, dt > 0.
  QpStructure(int horizon, double dt_s);

  int horizon() const { return n_; }
  double dt() const { return dt_; }
  int num_variables() const { return 4 * n_; }
  int num_constraints() const { return 12 * n_; }

  const Eigen::MatrixXd& cq() const { return cq_; }
  const Eigen::MatrixXd& cv() const { return cv_; }
  const Eigen::MatrixXd& pos_factor() const { return cq_t_cq_; }   // Cq'Cq
  const Eigen::MatrixXd& vel_factor() const { return cv_t_cv_; }   // Cv'Cv
  const Eigen::MatrixXd& jerk_factor() const { return d_t_d_; }    // D'D (first differences)
  /// Euclidean norm of constraint row r (used to scale violations).
  double RowNorm(int r) const { return row_norm_(r); }

  /// ax = A x (size 12N), no allocation.
  void MultiplyA(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> ax) const;
  /// out = A' y (size 4N), no allocation.
  void MultiplyAt(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> out) const;
  /// out = P x for P = kron(Cq'Cq, mp) + kron(Cv'Cv, mv) + kron(I, mr) + kron(D'D, mw), as
  /// Aq'(mp Aq x) + Av'(mv Av x) + mr x + jerk term: O(N), no allocation (`work` has 12N entries).
  void MultiplyP(const Eigen::Matrix4d& mp, const Eigen::Matrix4d& mv, const Eigen::Vector4d& mr,
                 const Eigen::Vector4d& mw, const Eigen::Ref<const Eigen::VectorXd>& x,
                 Eigen::Ref<Eigen::VectorXd> work, Eigen::Ref<Eigen::VectorXd> out) const;
  /// a_r' x for one row.
  double RowDot(int r, const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// out += scale * a_r (dense, size 4N).
  void AddRow(int r, double scale, Eigen::Ref<Eigen::VectorXd> out) const;

 private:
  int n_{0};
  double dt_{0.0};
  Eigen::MatrixXd cq_, cv_, cq_t_cq_, cv_t_cv_, d_t_d_;
  Eigen::VectorXd row_norm_;
};

}  // namespace slb::mpc
