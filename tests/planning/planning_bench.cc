// Per-tick cost of the estimation + planning layers at 1 kHz, two arms, horizon 20 x 20 ms:
// Predict every tick, Update every 10th tick (100 Hz mocap), PredictHorizon, CoM plan (warm
// start), reference generation. Reports min / median / p99 / max per tick in microseconds and
// the gradient-descent iterations per tick.
//   build-est/tests/planning/planning_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "estimation/state_estimator.h"
#include "planning/com_planner.h"
#include "planning/reference_generator.h"

namespace {

using slb::estimation::MeasurementVector;
using slb::estimation::ValidMask;

struct Rig {
  slb::estimation::StateEstimator est;
  slb::planning::ComPlanner planner;
  slb::planning::ReferenceGenerator gen;
  std::unique_ptr<slb::estimation::Horizon> horizon = std::make_unique<slb::estimation::Horizon>();
  std::unique_ptr<slb::planning::ComPlanInput> in = std::make_unique<slb::planning::ComPlanInput>();
  slb::planning::ReferenceInput ref;
  MeasurementVector z;
  ValidMask valid;
  std::mt19937 rng{1u};
  long tick = 0;

  Rig() {
    est.Setup(slb::estimation::EstimatorConfig{}, 2);
    slb::planning::PlannerConfig c;  // defaults = data/planning.toml
    planner.Setup(c);
    gen.Setup(c);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    ref.num_arms = 2;
    for (int j = 0; j < 8; ++j) ref.jac_com.col(j) = 0.02 * Eigen::Vector2d(u(rng), u(rng));
    for (auto& j : ref.jac_arm) j = 0.3 * slb::planning::ArmJacobian::Random();
    ref.qd_max.setConstant(1.3963);
    z = MeasurementVector::Zero(est.measurement_dim());
    valid = ValidMask::Constant(est.measurement_dim(), true);
  }

  // A frontal bow: the CoM drifts forward by up to 8 cm over 2 s and back, 2 mm noise.
  void Measure() {
    std::normal_distribution<double> noise(0.0, 0.002);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double t = 1e-3 * static_cast<double>(tick);
    for (int i = 0; i < z.size(); ++i) {
      z(i) = 0.04 * (1.0 - std::cos(1.5 * t)) * (i % 2 == 0 ? 1.0 : 0.2) + noise(rng);
      valid(i) = u(rng) > 0.05;
    }
  }

  int Tick() {
    est.Predict(1e-3);
    if (tick % 10 == 0) {
      Measure();
      est.Update(z, valid);
    }
    est.PredictHorizon(20, 0.02, horizon.get());
    in->FromHorizon(*horizon);
    const int iterations = planner.Plan(*in).iterations;
    gen.Generate(ref, planner.dp(), 20, 0.02);
    ++tick;
    return iterations;
  }
};

void BM_EstimatePlanTick(benchmark::State& state) {
  Rig rig;
  for (int i = 0; i < 2000; ++i) rig.Tick();  // converge the filter and the warm start
  std::vector<double> us;
  us.reserve(1 << 22);
  long iterations = 0, max_iterations = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const int it = rig.Tick();
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    iterations += it;
    max_iterations = std::max<long>(max_iterations, it);
  }
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))];
  };
  state.counters["min_us"] = us.front();
  state.counters["median_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = us.back();
  state.counters["gd_iter_mean"] = static_cast<double>(iterations) / static_cast<double>(us.size());
  state.counters["gd_iter_max"] = static_cast<double>(max_iterations);
}
BENCHMARK(BM_EstimatePlanTick);

void BM_EstimatorOnly(benchmark::State& state) {
  Rig rig;
  rig.Measure();
  long t = 0;
  for (auto _ : state) {
    rig.est.Predict(1e-3);
    if (++t % 10 == 0) benchmark::DoNotOptimize(rig.est.Update(rig.z, rig.valid));
    rig.est.PredictHorizon(20, 0.02, rig.horizon.get());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EstimatorOnly);

void BM_ColdPlan(benchmark::State& state) {
  Rig rig;
  for (int i = 0; i < 2000; ++i) rig.Tick();
  slb::planning::PlannerConfig c;
  c.warm_start = false;
  c.max_iterations = 100000;
  slb::planning::ComPlanner cold;
  cold.Setup(c);
  long iterations = 0, n = 0;
  for (auto _ : state) {
    iterations += cold.Plan(*rig.in).iterations;
    ++n;
  }
  state.counters["gd_iter"] = static_cast<double>(iterations) / static_cast<double>(n);
}
BENCHMARK(BM_ColdPlan);

void BM_ReferenceGenerate(benchmark::State& state) {
  Rig rig;
  for (int i = 0; i < 100; ++i) rig.Tick();
  for (auto _ : state) benchmark::DoNotOptimize(rig.gen.Generate(rig.ref, rig.planner.dp(), 20, 0.02));
}
BENCHMARK(BM_ReferenceGenerate);

}  // namespace

BENCHMARK_MAIN();
