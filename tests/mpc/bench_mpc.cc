// Dual-arm MPC solve time on the synthetic frontal-bow trial (FACTS section 8 protocol): horizons
// 10, 20, 40, 20 ms stages, cost refreshed every cycle (J, p0, references change every step),
// closed loop (the applied u0 drives the trial, and is the next cycle's u_prev).
// Reported counters: min / median / p99 / max of Mpc::Solve (both arms: condensing + solve + KKT
// check) in microseconds, and the mean number of active constraints per arm.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "mpc/mpc.h"
#include "mpc/synthetic_trial.h"

namespace slb::mpc {
namespace {

void BM_DualArmMpc(benchmark::State& state) {
  MpcConfig c = LoadMpcConfig(std::string(SLB_SOURCE_DATA_DIR_FOR_BENCH) + "/mpc.toml");
  c.horizon = static_cast<int>(state.range(0));
  Mpc mpc;
  mpc.Setup(c, 2);
  SyntheticBowTrial trial(c.horizon, c.stage_dt_s, 2);
  std::vector<ArmInput> inputs = trial.MakeInputs();
  std::vector<double> times;
  times.reserve(1 << 20);
  double active = 0.0;
  int failures = 0;
  for (auto _ : state) {
    trial.FillInputs(inputs);
    const MpcOutput& out = mpc.Solve(inputs, 0.5);
    benchmark::DoNotOptimize(out.arms[0].u0_rad_s2.data());
    times.push_back(out.solve_us);
    active += out.arms[0].result.num_active + out.arms[1].result.num_active;
    failures += out.any_braking;
    trial.Advance(out);
  }
  std::sort(times.begin(), times.end());
  const auto q = [&](double f) { return times[std::min(times.size() - 1, static_cast<size_t>(f * times.size()))]; };
  state.counters["min_us"] = times.front();
  state.counters["median_us"] = q(0.5);
  state.counters["p99_us"] = q(0.99);
  state.counters["max_us"] = times.back();
  state.counters["active_per_arm"] = active / (2.0 * times.size());
  state.counters["failures"] = failures;
}

BENCHMARK(BM_DualArmMpc)->Arg(10)->Arg(20)->Arg(40)->Iterations(2000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace slb::mpc

BENCHMARK_MAIN();
