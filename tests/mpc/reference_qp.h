// Reference dense QP solver for tests only: Mehrotra predictor-corrector interior point on
//   min 1/2 x'P x + q'x  s.t.  l <= A x <= u   (|bound| >= 1e20 means absent),
// written independently of lib/mpc (dense A, normal equations P + G'(Z/S)G, Cholesky).
// After convergence the active set is identified and the equality-constrained KKT system is
// solved densely (polish). Returns multipliers with the convention P x + q + A'y = 0.
#pragma once

#include <Eigen/Core>

namespace slb::mpc::testing {

struct ReferenceQpResult {
  Eigen::VectorXd x, y;
  int iterations{0};
  bool converged{false};
  bool polished{false};  // active set identified and the KKT system solved exactly
};

ReferenceQpResult SolveReferenceQp(const Eigen::MatrixXd& p, const Eigen::VectorXd& q, const Eigen::MatrixXd& a,
                                   const Eigen::VectorXd& l, const Eigen::VectorXd& u, double tol = 1e-12,
                                   int max_iter = 200);

}  // namespace slb::mpc::testing
