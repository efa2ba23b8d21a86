// Warm start of DualActiveSetSolver (qp_solver.h): re-adding the previous working set must give
// the same exact optimum as the cold start, cycle after cycle of the closed-loop synthetic trial.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mpc/mpc.h"
#include "mpc/qp_solver.h"
#include "tests/mpc/synthetic_trial.h"
#include "test_util.h"

namespace slb::mpc {
namespace {

MpcConfig Shipped() { return LoadMpcConfig(std::string(SLB_TEST_DATA_DIR) + "/mpc.toml"); }

class WarmVsCold : public ::testing::TestWithParam<int> {};

// The Mpc (warm start on by default) drives the trial; every cycle each arm's QP is also solved
// by a cold solver and by a second warm solver fed the same sequence: same x to 1e-9 (relative to
// 1 + |x|) in all but degenerate cycles, and to 1e-7 in those. A degenerate cycle: a constraint
// that the cold start makes active lies within the primal tolerance of its bound at the warm
// start's optimum, so both working sets pass the KKT check (primal 1e-9, dual 1e-8 relative) and
// their x may differ by more than 1e-9. Seen once in 6000 QPs at horizon 40 with the arm's limits
// less the driver's margin (step 2965, arm 1: 26 vs 27 active, the 27th violated by 2e-12, x apart
// by 1.25e-8).
TEST_P(WarmVsCold, ClosedLoopTrialSameSolution) {
  MpcConfig c = Shipped();
  c.horizon = GetParam();
  Mpc mpc;
  mpc.Setup(c, 2);
  ASSERT_TRUE(mpc.solver(0).warm_start());
  SyntheticBowTrial trial(c.horizon, c.stage_dt_s, 2);
  std::vector<ArmInput> inputs = trial.MakeInputs();
  std::array<DualActiveSetSolver, 2> cold, warm;
  for (int a = 0; a < 2; ++a) {
    cold[a].Setup(&mpc.structure(), c.solver);
    cold[a].set_warm_start(false);
    warm[a].Setup(&mpc.structure(), c.solver);
  }
  int with_active = 0, fewer_iterations = 0, many_active = 0, degenerate = 0;
  double max_dx = 0.0, max_dy = 0.0;
  for (int step = 0; step < 3000; ++step) {
    trial.FillInputs(inputs);
    const double k_f = 0.5 + 0.4 * std::sin(0.01 * step);
    const MpcOutput& out = mpc.Solve(inputs, k_f);
    for (int a = 0; a < 2; ++a) {
      const QpResult& rm = out.arms[a].result;
      const QpResult rc = cold[a].Solve(mpc.qp(a));
      const QpResult rw = warm[a].Solve(mpc.qp(a));
      ASSERT_TRUE(rm.ok()) << step;
      ASSERT_TRUE(rc.ok()) << step;
      ASSERT_TRUE(rw.ok()) << step;
      const double xs = 1.0 + cold[a].x().lpNorm<Eigen::Infinity>();
      const double ys = 1.0 + cold[a].y().lpNorm<Eigen::Infinity>();
      const double dx = (mpc.solver(a).x() - cold[a].x()).lpNorm<Eigen::Infinity>() / xs;
      const double dy = (mpc.solver(a).y() - cold[a].y()).lpNorm<Eigen::Infinity>() / ys;
      ASSERT_LT(dx, 1e-7) << step << " arm " << a;
      degenerate += dx >= 1e-9;
      // y is only reported: with degenerate active sets (dependent active normals) the
      // multipliers are not unique; both y pass the KKT check (ok() above).
      // The separate warm solver (same history) reproduces the Mpc's solver bit for bit.
      ASSERT_EQ((warm[a].x() - mpc.solver(a).x()).lpNorm<Eigen::Infinity>(), 0.0) << step;
      max_dx = std::max(max_dx, dx);
      max_dy = std::max(max_dy, dy);
      with_active += rc.num_active > 0;
      many_active += rc.num_active >= 4;
      fewer_iterations += rw.iterations < rc.iterations;
    }
    trial.Advance(out);
  }
  EXPECT_LE(degenerate, 3) << "of 6000 QPs";
  EXPECT_GT(with_active, 500);  // the trial does exercise the active set
  EXPECT_GT(many_active, 100);
  EXPECT_GT(fewer_iterations, 0);  // and the warm start does change the path
  EXPECT_LE(mpc.solver(0).warm_fallbacks() + mpc.solver(1).warm_fallbacks(), 10);
  std::printf("horizon %d: max |dx| %.2e, max |dy| %.2e (relative), warm fewer iterations in %d solves\n",
              c.horizon, max_dx, max_dy, fewer_iterations);
}

INSTANTIATE_TEST_SUITE_P(Horizons, WarmVsCold, ::testing::Values(10, 20, 40));

// Solving the same QP twice: the second (warm) solve re-adds the optimal working set. Often that is
// one dual step per constraint; on saturated instances (up to 4N active) intermediate multipliers can
// reach zero and be dropped on the way, so only the solution is required to be the same.
TEST(WarmStart, RepeatedQpGivesTheSameSolution) {
  MpcConfig c = Shipped();
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s, /*dense_hessian=*/false);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  std::mt19937 rng(7);
  int checked = 0, one_step_each = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const ArmInput in = testing::RandomArmInput(&rng, c, 0.5 + 3.0 * (trial % 4));
    const StageWeights w{c.q0_diag * 1000.0, c.r0_diag, c.w_diag};
    b.Build(in, w, c, &qp);
    solver.ResetWarmStart();
    const QpResult first = solver.Solve(qp);
    if (!first.ok() || first.num_active == 0) continue;
    const Eigen::VectorXd x1 = solver.x();
    const QpResult second = solver.Solve(qp);
    ASSERT_TRUE(second.ok()) << trial;
    one_step_each += second.iterations == second.num_active;
    EXPECT_LT((solver.x() - x1).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + x1.lpNorm<Eigen::Infinity>())) << trial;
    ++checked;
  }
  EXPECT_GT(checked, 10);
  EXPECT_GT(one_step_each, checked / 3);
  EXPECT_EQ(solver.warm_fallbacks(), 0);
  std::printf("%d repeated QPs, %d re-added with one step per constraint\n", checked, one_step_each);
}

// Turning the warm start off forgets the set: the solve repeats the cold path exactly.
TEST(WarmStart, OffGivesTheColdPath) {
  MpcConfig c = Shipped();
  const QpStructure s(c.horizon, c.stage_dt_s);
  ArmQpBuilder b;
  b.Setup(&s);
  ArmQp qp;
  qp.Resize(s, /*dense_hessian=*/false);
  DualActiveSetSolver solver;
  solver.Setup(&s, c.solver);
  std::mt19937 rng(11);
  const ArmInput in = testing::RandomArmInput(&rng, c, 9.5);
  b.Build(in, StageWeights{c.q0_diag * 1000.0, c.r0_diag, c.w_diag}, c, &qp);
  const QpResult cold = solver.Solve(qp);
  solver.set_warm_start(false);
  const QpResult again = solver.Solve(qp);
  EXPECT_EQ(again.iterations, cold.iterations);
  EXPECT_EQ(again.num_active, cold.num_active);
}

}  // namespace
}  // namespace slb::mpc
