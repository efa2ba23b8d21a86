// The dual-arm MPC QP of the last Mpc::Solve in standard form, for dumps and external solvers:
//   min 1/2 x'P x + q'x  s.t.  l <= A x <= u,   x = [x_arm0; x_arm1; ...] (arms stacked),
// P and A block diagonal over arms, as 0-based (i, j, v) triplets (P: upper triangle only).
// Infinite bounds are +-kInfinity. x and y are the solver's solution and multipliers
// (P x + q + A'y = 0). Allocates: not for the control loop.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "mpc/mpc.h"

namespace slb::mpc {

struct Triplets {
  std::vector<int> i, j;
  std::vector<double> v;
};

struct StandardQp {
  int n{0}, m{0};
  Triplets p_upper, a;
  Eigen::VectorXd q, l, u, x, y;
  double solve_us{0.0};
};

StandardQp ExportStandardQp(const Mpc& mpc);

/// Dense P (full, symmetric) and A from the triplets (tests and small checks).
Eigen::MatrixXd DenseSymmetric(const Triplets& upper, int n);
Eigen::MatrixXd Dense(const Triplets& t, int rows, int cols);

}  // namespace slb::mpc
