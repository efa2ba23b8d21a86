// One condensed per-arm QP:  min 1/2 x'P x + g'x  s.t.  lo <= A x <= hi,  A given by QpStructure.
// Infinite bounds are +-kInfinity (|b| >= kInfinity counts as absent).
#pragma once

#include <Eigen/Core>

#include "mpc/qp_structure.h"

namespace slb::mpc {

inline constexpr double kInfinity = 1e30;

struct ArmQp {
  Eigen::MatrixXd p;   // 4N x 4N, symmetric positive definite (empty: use the factors below)
  Eigen::VectorXd g;   // 4N
  Eigen::VectorXd lo;  // 12N
  Eigen::VectorXd hi;  // 12N
  double constant{0.0};  // cost at x = 0 (not used by the solver; for checks and reports)
  // Kronecker factors of P = kron(Cq'Cq, mp) + kron(Cv'Cv, mv) + kron(I, mr) + kron(D'D, mw),
  // used by the Riccati factorisation; `structured` false means P is a general SPD matrix.
  bool structured{false};
  Eigen::Matrix4d mp{Eigen::Matrix4d::Zero()}, mv{Eigen::Matrix4d::Zero()};
  Eigen::Vector4d mr{Eigen::Vector4d::Zero()}, mw{Eigen::Vector4d::Zero()};

  /// dense_hessian false: P is kept only as its Kronecker factors (the control loop's choice;
  /// DenseHessian() in condensing.h rebuilds it for exports and tests).
  void Resize(const QpStructure& s, bool dense_hessian = true) {
    if (dense_hessian) {
      p.setZero(s.num_variables(), s.num_variables());
    } else {
      p.resize(0, 0);
    }
    g.setZero(s.num_variables());
    lo.setConstant(s.num_constraints(), -kInfinity);
    hi.setConstant(s.num_constraints(), kInfinity);
  }
};

enum class QpStatus { kSolved, kMaxIterations, kInfeasible, kNumerical };

const char* QpStatusName(QpStatus s);

/// The optimality check of a returned (x, y), convention P x + g + A'y = 0.
struct KktReport {
  double primal_residual{0.0};  // || A x - clamp(A x, lo, hi) ||_inf
  double dual_residual{0.0};    // || P x + g + A'y ||_inf
  double complementarity{0.0};  // max_r |y_r| * (slack of the side y_r's sign points to)
  double dual_scale{0.0};       // max(||P x||, ||g||, ||A'y||)_inf
  double multiplier_scale{0.0}; // max(1, ||y||_inf)
  bool passed{false};
};

struct QpResult {
  QpStatus status{QpStatus::kNumerical};
  int iterations{0};
  int num_active{0};
  double solve_us{0.0};
  KktReport kkt;
  bool ok() const { return status == QpStatus::kSolved && kkt.passed; }
};

}  // namespace slb::mpc
