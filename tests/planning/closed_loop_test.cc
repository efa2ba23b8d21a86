// End-to-end check of the estimation + planning chain on a linear toy plant: the system CoM is
// the human's (a slow frontal bow) plus Jc (q - q0) from the arms; the arms follow the first
// stage of the planned joint change at its rate (an ideal tracker standing in for the MPC).
// With the planner in the loop the mean CoM-SUP distance must drop well below the uncompensated one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "estimation/state_estimator.h"
#include "planning/com_planner.h"
#include "planning/reference_generator.h"

namespace slb::planning {
namespace {

double MeanComSupDistance(bool compensate) {
  estimation::StateEstimator est;
  est.Setup(estimation::EstimatorConfig{}, 2);
  PlannerConfig cfg;
  ComPlanner planner;
  planner.Setup(cfg);
  ReferenceGenerator gen;
  gen.Setup(cfg);
  auto horizon = std::make_unique<estimation::Horizon>();
  auto in = std::make_unique<ComPlanInput>();

  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.001);
  ReferenceInput ref;
  ref.num_arms = 2;
  for (int j = 0; j < 8; ++j) ref.jac_com.col(j) = 0.02 * Eigen::Vector2d(u(rng), u(rng));
  for (auto& j : ref.jac_arm) j.setConstant(0.1);
  ref.qd_max.setConstant(1.3963);
  JointVector q = JointVector::Zero();
  ref.q_home = q;

  const int n = 20;
  const double h = 0.02, dt = 1e-3;
  const int m = est.measurement_dim();
  estimation::MeasurementVector z = estimation::MeasurementVector::Zero(m);
  const estimation::ValidMask valid = estimation::ValidMask::Constant(m, true);
  double sum = 0.0;
  int count = 0;
  for (int tick = 0; tick < 4000; ++tick) {
    const double t = tick * dt;
    const Eigen::Vector2d human(0.02 * (1.0 - std::cos(2.0 * t)), 0.005 * std::sin(1.3 * t));
    const Eigen::Vector2d com = human + ref.jac_com * q;  // SUP at the origin
    if (tick >= 500) {
      sum += com.norm();
      ++count;
    }
    est.Predict(dt);
    if (tick % 10 == 0) {
      z.head<2>() = com + Eigen::Vector2d(noise(rng), noise(rng));
      z.segment<2>(2) = Eigen::Vector2d(noise(rng), noise(rng));
      z.segment<2>(4) = human;
      est.Update(z, valid);
    }
    if (!compensate) continue;
    est.PredictHorizon(n, h, horizon.get());
    in->FromHorizon(*horizon);
    planner.Plan(*in);
    ref.q = q;
    gen.Generate(ref, planner.dp(), n, h);
    q += gen.dq().col(0) * (dt / h);  // follow the first stage's joint rate
  }
  return sum / count;
}

TEST(ClosedLoop, PlannerReducesTheCoMSupDistance) {
  const double open = MeanComSupDistance(false);
  const double closed = MeanComSupDistance(true);
  EXPECT_GT(open, 0.015);  // the bow really shifts the CoM (mean of 0.02 (1 - cos))
  EXPECT_LT(closed, 0.5 * open) << "open " << open << " closed " << closed;
  std::printf("mean |p - p_sup|: open loop %.5f m, with the planner %.5f m\n", open, closed);
}

}  // namespace
}  // namespace slb::planning
