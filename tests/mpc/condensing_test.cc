#include "mpc/condensing.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace slb::mpc {
namespace {

// The discretised eq. 3 evaluated directly from a simulated trajectory.
double DirectCost(const ArmInput& in, const StageWeights& w, const Eigen::VectorXd& x, int n, double dt) {
  Eigen::MatrixXd q, qd;
  testing::Simulate(in.q_rad, in.qd_rad_s, x, n, dt, &q, &qd);
  double cost = 0.0;
  Vector4 u_prev = in.u_prev_rad_s2;
  for (int k = 0; k < n; ++k) {
    const Vector4 qk = q.col(k), qdk = qd.col(k);
    const Vector6 p = in.p0_m + in.jacobian * (qk - in.q_rad);
    const Vector6 v = in.jacobian * qdk;
    Vector12 y;
    y << p.head<3>(), v.head<3>(), p.tail<3>(), v.tail<3>();
    const Vector12 e = y - in.reference.col(k);
    const Vector4 u = x.segment<4>(4 * k);
    const Vector4 du = (u - u_prev) / dt;
    cost += e.dot(w.q_diag.asDiagonal() * e) + u.dot(w.r_diag.asDiagonal() * u) + du.dot(w.w_diag.asDiagonal() * du);
    u_prev = u;
  }
  return cost;
}

TEST(Condensing, QuadraticFormEqualsSimulatedCost) {
  MpcConfig c;
  c.horizon = 9;
  c.stage_dt_s = 0.03;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.1, 2.0);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 20; ++trial) {
    const ArmInput in = testing::RandomArmInput(&rng, c, 1.0);
    StageWeights w;
    for (int i = 0; i < 12; ++i) w.q_diag(i) = 100.0 * uni(rng);
    for (int i = 0; i < 4; ++i) {
      w.r_diag(i) = 0.01 * uni(rng);
      w.w_diag(i) = 1e-4 * uni(rng);
    }
    b.Build(in, w, c, &qp);
    EXPECT_LT((qp.p - qp.p.transpose()).lpNorm<Eigen::Infinity>(), 1e-12);
    // The structured product and the rebuilt dense P agree with the dense P of the builder.
    ArmQp factors_only = qp;
    factors_only.p.resize(0, 0);
    EXPECT_LT((DenseHessian(s, factors_only) - qp.p).lpNorm<Eigen::Infinity>(), 1e-12 * qp.p.lpNorm<Eigen::Infinity>());
    {
      Eigen::VectorXd x(4 * c.horizon), px(4 * c.horizon), work(12 * c.horizon);
      for (int i = 0; i < x.size(); ++i) x(i) = nd(rng);
      s.MultiplyP(qp.mp, qp.mv, qp.mr, qp.mw, x, work, px);
      EXPECT_LT((px - qp.p * x).lpNorm<Eigen::Infinity>(), 1e-12 * (qp.p * x).lpNorm<Eigen::Infinity>());
    }
    for (int rep = 0; rep < 3; ++rep) {
      Eigen::VectorXd x(4 * c.horizon);
      for (int i = 0; i < x.size(); ++i) x(i) = nd(rng);
      const double quad = 0.5 * x.dot(qp.p * x) + qp.g.dot(x) + qp.constant;
      const double direct = DirectCost(in, w, x, c.horizon, c.stage_dt_s);
      EXPECT_NEAR(quad, direct, 1e-9 * (1.0 + std::abs(direct)));
    }
    // Bounds: A x within [lo, hi] exactly when the simulated trajectory is within the limits.
    Eigen::VectorXd x = Eigen::VectorXd::Zero(4 * c.horizon);
    for (int i = 0; i < x.size(); ++i) x(i) = nd(rng);
    Eigen::MatrixXd q, qd;
    testing::Simulate(in.q_rad, in.qd_rad_s, x, c.horizon, c.stage_dt_s, &q, &qd);
    Eigen::VectorXd ax(12 * c.horizon);
    s.MultiplyA(x, ax);
    for (int k = 0; k < c.horizon; ++k)
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(ax(4 * k + j) - qp.lo(4 * k + j), q(j, k) - c.q_min_rad(j), 1e-12);
        EXPECT_NEAR(qp.hi(4 * k + j) - ax(4 * k + j), c.q_max_rad(j) - q(j, k), 1e-12);
        const int rv = 4 * c.horizon + 4 * k + j;
        EXPECT_NEAR(ax(rv) - qp.lo(rv), qd(j, k) + c.qd_max_rad_s(j), 1e-12);
        EXPECT_NEAR(qp.hi(rv) - ax(rv), c.qd_max_rad_s(j) - qd(j, k), 1e-12);
        EXPECT_DOUBLE_EQ(qp.hi(8 * c.horizon + 4 * k + j), c.u_max_rad_s2(j));
      }
  }
}

TEST(Condensing, GradientMatchesFiniteDifferences) {
  MpcConfig c;
  c.horizon = 5;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  std::mt19937 rng(11);
  const ArmInput in = testing::RandomArmInput(&rng, c, 1.0);
  StageWeights w{c.q0_diag * 50.0, c.r0_diag, c.w_diag};
  b.Build(in, w, c, &qp);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(4 * c.horizon, 0.3);
  const Eigen::VectorXd grad = qp.p * x + qp.g;
  for (int i = 0; i < x.size(); ++i) {
    const double h = 1e-4;
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (DirectCost(in, w, xp, c.horizon, c.stage_dt_s) - DirectCost(in, w, xm, c.horizon, c.stage_dt_s)) /
                      (2 * h);
    EXPECT_NEAR(grad(i), fd, 1e-6 * (1.0 + std::abs(fd)));
  }
}

}  // namespace
}  // namespace slb::mpc
