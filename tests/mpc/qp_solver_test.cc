#include "mpc/qp_solver.h"

#include <gtest/gtest.h>

#include <random>

#include "mpc/condensing.h"
#include "reference_qp.h"
#include "test_util.h"

namespace slb::mpc {
namespace {

struct Instance {
  QpStructure s;
  ArmQp qp;
};

class SolverVsReference : public ::testing::TestWithParam<int> {};

// Random instances of the MPC class (random J, q0 near limits, saturating references) solved by
// our solver and by the dense interior point of tests/mpc/reference_qp.cc.
TEST_P(SolverVsReference, MatchesInteriorPointTo1e6) {
  const int n = GetParam();
  MpcConfig c;
  c.horizon = n;
  const QpStructure s(n, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  const Eigen::MatrixXd a = testing::DenseConstraintMatrix(n, c.stage_dt_s);
  std::mt19937 rng(100 + n);
  int solved = 0, with_active = 0, many_active = 0, polished = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double aggressiveness = 0.5 + 3.0 * (trial % 4);
    const ArmInput in = testing::RandomArmInput(&rng, c, aggressiveness);
    StageWeights w{c.q0_diag * 1000.0, c.r0_diag, c.w_diag};
    b.Build(in, w, c, &qp);
    const QpResult r = solver.Solve(qp);
    if (r.status == QpStatus::kInfeasible) continue;  // see DetectsInfeasibleBraking
    const testing::ReferenceQpResult ref = testing::SolveReferenceQp(qp.p, qp.g, a, qp.lo, qp.hi);
    ASSERT_EQ(r.status, QpStatus::kSolved) << trial << " " << QpStatusName(r.status);
    EXPECT_TRUE(r.kkt.passed);
    ++solved;
    if (!ref.polished) continue;  // the interior point alone is not a 1e-6 reference
    with_active += r.num_active > 0;
    many_active += r.num_active >= std::min(8, 2 * n);
    ++polished;
    const double xs = 1.0 + ref.x.lpNorm<Eigen::Infinity>();
    EXPECT_LT((solver.x() - ref.x).lpNorm<Eigen::Infinity>(), 1e-6 * xs) << trial;
    if ((solver.x() - ref.x).lpNorm<Eigen::Infinity>() > 1e-6 * xs) {
      KktWorkspace ws; ws.Resize(s);
      const KktReport k1 = CheckKkt(s, qp, solver.x(), solver.y(), c.solver, &ws);
      const KktReport k2 = CheckKkt(s, qp, ref.x, ref.y, c.solver, &ws);
      auto obj = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(qp.p * x) + qp.g.dot(x); };
      std::printf("ours: obj %.12e pr %.2e du %.2e (scale %.2e) comp %.2e active %d\n", obj(solver.x()), k1.primal_residual, k1.dual_residual, k1.dual_scale, k1.complementarity, r.num_active);
      std::printf("ref : obj %.12e pr %.2e du %.2e (scale %.2e) comp %.2e it %d\n", obj(ref.x), k2.primal_residual, k2.dual_residual, k2.dual_scale, k2.complementarity, ref.iterations);
    }
    const double ys = 1.0 + ref.y.lpNorm<Eigen::Infinity>();
    EXPECT_LT((solver.y() - ref.y).lpNorm<Eigen::Infinity>(), 1e-5 * ys) << trial;
  }
  EXPECT_GT(solved, 40);
  EXPECT_GT(with_active, 20);  // the instances do exercise the active set
  EXPECT_GT(many_active, 5);
  EXPECT_GT(polished, solved * 8 / 10);  // most references are exact (polished), not only IPM-accurate
}

INSTANTIATE_TEST_SUITE_P(Horizons, SolverVsReference, ::testing::Values(1, 3, 10, 20));

TEST(DualActiveSetSolver, UnconstrainedOptimumNeedsNoIteration) {
  MpcConfig c;
  c.horizon = 10;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQp qp;
  qp.Resize(s);
  std::mt19937 rng(5);
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(40, 40);
  qp.p = m * m.transpose() + Eigen::MatrixXd::Identity(40, 40);
  qp.g = Eigen::VectorXd::Random(40) * 0.01;
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  const QpResult r = solver.Solve(qp);  // all bounds infinite
  ASSERT_EQ(r.status, QpStatus::kSolved);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_LT((qp.p * solver.x() + qp.g).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(DualActiveSetSolver, DetectsInfeasibleBraking) {
  // J2 moving at the velocity limit towards its upper limit 5 mm away: with |u| <= 1.56 rad/s^2
  // the joint cannot stop before the limit (needs qd^2 / 2 u = 0.62 rad), so the QP is infeasible.
  MpcConfig c;
  c.horizon = 20;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  std::mt19937 rng(9);
  ArmInput in = testing::RandomArmInput(&rng, c, 1.0);
  in.q_rad(1) = c.q_max_rad(1) - 0.005;
  in.qd_rad_s(1) = c.qd_max_rad_s(1);
  StageWeights w{c.q0_diag, c.r0_diag, c.w_diag};
  b.Build(in, w, c, &qp);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  const QpResult r = solver.Solve(qp);
  EXPECT_EQ(r.status, QpStatus::kInfeasible);
  EXPECT_FALSE(r.ok());
}

TEST(KktCheck, RejectsPerturbedSolutions) {
  MpcConfig c;
  c.horizon = 10;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  std::mt19937 rng(21);
  const ArmInput in = testing::RandomArmInput(&rng, c, 6.0);
  b.Build(in, StageWeights{c.q0_diag * 1000.0, c.r0_diag, c.w_diag}, c, &qp);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  const QpResult r = solver.Solve(qp);
  ASSERT_EQ(r.status, QpStatus::kSolved);
  ASSERT_GT(r.num_active, 0);
  KktWorkspace ws;
  ws.Resize(s);
  EXPECT_TRUE(CheckKkt(s, qp, solver.x(), solver.y(), c.solver, &ws).passed);
  Eigen::VectorXd x = solver.x();
  x(0) += 1e-5;
  EXPECT_FALSE(CheckKkt(s, qp, x, solver.y(), c.solver, &ws).passed);
  Eigen::VectorXd y = solver.y();
  int r_active = -1;
  for (int i = 0; i < y.size(); ++i)
    if (y(i) != 0.0) r_active = i;
  y(r_active) = -y(r_active);  // wrong sign: dual residual and complementarity break
  EXPECT_FALSE(CheckKkt(s, qp, solver.x(), y, c.solver, &ws).passed);
  x = solver.x();
  x *= 1.5;  // leaves the feasible set where bounds were active
  const KktReport k = CheckKkt(s, qp, x, solver.y(), c.solver, &ws);
  EXPECT_FALSE(k.passed);
}

}  // namespace
}  // namespace slb::mpc

namespace slb::mpc {
namespace {

TEST(DualActiveSetSolver, IterationCapIsReportedAndNotAccepted) {
  MpcConfig c;
  c.horizon = 20;
  c.solver.max_iterations = 2;
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  std::mt19937 rng(33);
  int capped = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const ArmInput in = testing::RandomArmInput(&rng, c, 9.0);
    b.Build(in, StageWeights{c.q0_diag * 1000.0, c.r0_diag, c.w_diag}, c, &qp);
    const QpResult r = solver.Solve(qp);
    if (r.status == QpStatus::kMaxIterations) {
      ++capped;
      EXPECT_FALSE(r.ok());
    }
  }
  EXPECT_GT(capped, 5);
}

}  // namespace
}  // namespace slb::mpc
