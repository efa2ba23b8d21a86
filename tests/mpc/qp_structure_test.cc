#include "mpc/qp_structure.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace slb::mpc {
namespace {

TEST(QpStructure, StructuredProductsMatchSimulatedDenseMatrix) {
  for (int n : {1, 2, 7, 20}) {
    const double dt = 0.02;
    const QpStructure s(n, dt);
    const Eigen::MatrixXd a = testing::DenseConstraintMatrix(n, dt);
    std::mt19937 rng(n);
    std::normal_distribution<double> nd;
    Eigen::VectorXd x(4 * n), y(12 * n), ax(12 * n), aty(4 * n);
    for (int i = 0; i < x.size(); ++i) x(i) = nd(rng);
    for (int i = 0; i < y.size(); ++i) y(i) = nd(rng);
    s.MultiplyA(x, ax);
    s.MultiplyAt(y, aty);
    EXPECT_LT((ax - a * x).lpNorm<Eigen::Infinity>(), 1e-14) << n;
    EXPECT_LT((aty - a.transpose() * y).lpNorm<Eigen::Infinity>(), 1e-13) << n;
    for (int r = 0; r < 12 * n; ++r) {
      EXPECT_NEAR(s.RowDot(r, x), a.row(r).dot(x), 1e-14);
      Eigen::VectorXd row = Eigen::VectorXd::Zero(4 * n);
      s.AddRow(r, 2.0, row);
      EXPECT_LT((row - 2.0 * a.row(r).transpose()).lpNorm<Eigen::Infinity>(), 1e-15);
      EXPECT_NEAR(s.RowNorm(r), a.row(r).norm(), 1e-15);
    }
  }
}

TEST(QpStructure, KroneckerFactorsAreTheGramMatrices) {
  const int n = 6;
  const double dt = 0.05;
  const QpStructure s(n, dt);
  // Closed forms: (Cv'Cv)_il = dt^2 (N - max(i, l)); D'D = tridiag(-1, 2, -1) with last diagonal 1.
  for (int i = 0; i < n; ++i)
    for (int l = 0; l < n; ++l) {
      EXPECT_NEAR(s.vel_factor()(i, l), dt * dt * (n - std::max(i, l)), 1e-15);
      const double dd = i == l ? (i == n - 1 ? 1.0 : 2.0) : (std::abs(i - l) == 1 ? -1.0 : 0.0);
      EXPECT_DOUBLE_EQ(s.jerk_factor()(i, l), dd);
      double cq = 0.0;  // sum_k dt^4 (k - i + 1/2)(k - l + 1/2) over k >= max(i, l)
      for (int k = std::max(i, l); k < n; ++k) cq += std::pow(dt, 4) * (k - i + 0.5) * (k - l + 0.5);
      EXPECT_NEAR(s.pos_factor()(i, l), cq, 1e-18);
    }
}

}  // namespace
}  // namespace slb::mpc
