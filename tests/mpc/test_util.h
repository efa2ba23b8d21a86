// Shared helpers of the MPC tests: random instances of the MPC class and an independent dense
// constraint matrix built by simulating the double integrator.
#pragma once

#include <Eigen/Core>

#include <random>

#include "mpc/condensing.h"
#include "mpc/mpc_config.h"
#include "mpc/qp_structure.h"

namespace slb::mpc::testing {

/// Simulates q_{k+1}, qd_{k+1} (k = 0..N-1) for inputs x (stage-major) from q0, qd0.
inline void Simulate(const Vector4& q0, const Vector4& qd0, const Eigen::VectorXd& x, int n, double dt,
                     Eigen::MatrixXd* q, Eigen::MatrixXd* qd) {
  q->resize(4, n);
  qd->resize(4, n);
  Vector4 qc = q0, qdc = qd0;
  for (int k = 0; k < n; ++k) {
    const Vector4 u = x.segment<4>(4 * k);
    qc += dt * qdc + 0.5 * dt * dt * u;
    qdc += dt * u;
    q->col(k) = qc;
    qd->col(k) = qdc;
  }
}

/// Dense A (12N x 4N) obtained column by column from simulations with unit inputs.
inline Eigen::MatrixXd DenseConstraintMatrix(int n, double dt) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(12 * n, 4 * n);
  for (int c = 0; c < 4 * n; ++c) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(4 * n);
    e(c) = 1.0;
    Eigen::MatrixXd q, qd;
    Simulate(Vector4::Zero(), Vector4::Zero(), e, n, dt, &q, &qd);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < 4; ++j) {
        a(4 * k + j, c) = q(j, k);
        a(4 * n + 4 * k + j, c) = qd(j, k);
        a(8 * n + 4 * k + j, c) = e(4 * k + j);
      }
  }
  return a;
}

/// A random arm input of the MPC class: random J, q0 possibly near the limits, velocities up to
/// the limit, references far enough away to saturate.
inline ArmInput RandomArmInput(std::mt19937* rng, const MpcConfig& c, double aggressiveness) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  ArmInput in;
  for (int j = 0; j < 4; ++j) {
    const double mid = 0.5 * (c.q_min_rad(j) + c.q_max_rad(j));
    const double half = 0.5 * (c.q_max_rad(j) - c.q_min_rad(j));
    // Half the draws start within 10% of a limit.
    const double f = uni(*rng) > 0.0 ? 0.9 + 0.1 * std::abs(uni(*rng)) : std::abs(uni(*rng));
    in.q_rad(j) = mid + (uni(*rng) > 0 ? 1.0 : -1.0) * f * half * 0.999;
    in.qd_rad_s(j) = 0.5 * uni(*rng) * c.qd_max_rad_s(j);
    in.u_prev_rad_s2(j) = uni(*rng) * c.u_max_rad_s2(j);
  }
  for (int r = 0; r < 6; ++r)
    for (int col = 0; col < 4; ++col) in.jacobian(r, col) = 0.4 * uni(*rng);
  for (int r = 0; r < 6; ++r) in.p0_m(r) = 0.5 * uni(*rng);
  in.reference.resize(kOutputs, c.horizon);
  Vector12 target;
  for (int i = 0; i < kOutputs; ++i) target(i) = aggressiveness * 0.3 * uni(*rng);
  for (int k = 0; k < c.horizon; ++k) {
    Vector12 r = target;
    r.segment<3>(0) += in.p0_m.head<3>();
    r.segment<3>(6) += in.p0_m.tail<3>();
    in.reference.col(k) = r;
  }
  return in;
}

}  // namespace slb::mpc::testing
