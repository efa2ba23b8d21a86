#include "studies/controller_bench.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "common/percentile.h"
#include "common/realtime.h"
#include "lab/sim_trial.h"
#include "model/model_files.h"
#include "studies/kortex_bench.h"

namespace slb::studies {
namespace {

// What took the CPU away during the run: this thread's involuntary context switches and the
// machine's steal time (the hypervisor running someone else; /proc/stat, all CPUs).
struct MachineCounters {
  long involuntary_switches{0};
  double steal_ticks{0};
  double ticks_per_s{100};
};

MachineCounters ReadMachineCounters() {
  MachineCounters c;
  rusage u{};
  if (getrusage(RUSAGE_THREAD, &u) == 0) c.involuntary_switches = u.ru_nivcsw;
  c.ticks_per_s = static_cast<double>(sysconf(_SC_CLK_TCK));
  std::ifstream stat("/proc/stat");
  std::string cpu;
  double v[8] = {};
  if (stat >> cpu && cpu == "cpu") {
    for (double& x : v) stat >> x;
    c.steal_ticks = v[7];  // user nice system idle iowait irq softirq steal
  }
  return c;
}

}  // namespace

ControllerBenchResult RunControllerBench(const ControllerBenchRequest& r) {
  SLB_DEMAND(r.arm_backend == lab::ArmBackend::kSim, "RunControllerBench runs the simulated drivers; Kortex: kortex_bench.h");
  if (r.steps < 1) throw Error("--steps: expected >= 1");
  if (r.arms < 1 || r.arms > model::kMaxArms) throw Error("--arms: expected 1 to " + std::to_string(model::kMaxArms));
  const int horizon = r.horizon, arms = r.arms, rt_priority = r.rt_priority;
  const long steps = r.steps;
  const bool realtime = r.realtime;
  const std::string backpack = !r.backpack.empty()
                                   ? r.backpack
                                   : std::string(arms > 2 ? model::kBackpack4ArmsFile : model::kBackpackFile);
  lab::SimTrialOptions o;
  o.seed = r.seed;
  o.horizon = horizon;
  o.num_arms = arms;
  o.backpack_file = backpack;
  o.real_time = r.paced;
  if (realtime) {
    // SCHED_FIFO and mlockall as slb-controller takes them; here a refusal is an error.
    const std::string refused = TryRealtime(rt_priority);
    if (!refused.empty()) throw Error("--realtime: " + refused + "; run as root or without --realtime");
  }
  lab::SimTrialExecutor exec(o);
  lab::TrialPlan plan;
  plan.task = model::Task::kFrontalBow;
  plan.condition = model::Condition::kComp;
  store::Participant participant{"bench", 1.74, 73.7, std::nullopt, std::nullopt, ""};
  std::vector<float> step_us, qp_us, step_cpu_us;
  const MachineCounters machine0 = ReadMachineCounters();
  std::vector<long> trial_first_step;  // global index of each trial's first timed step
  std::vector<int> iterations;
  double max_kkt = 0;
  long holds = 0, failures = 0, trials = 0;
  while (static_cast<long>(step_us.size()) < steps) {
    // Under SCHED_FIFO a task that never sleeps loses the CPU for sched_rt_runtime's remainder
    // (50 ms per 1 s by default) wherever it is, so sleep between trials (~0.4 s each unpaced).
    if (realtime && trials > 0 && !o.real_time) std::this_thread::sleep_for(std::chrono::milliseconds(40));
    plan.index = static_cast<int>(trials++);
    trial_first_step.push_back(static_cast<long>(step_us.size()));
    lab::SimTrialStats s;
    const lab::TrialOutcome out = exec.RunUnrecorded(plan, participant, &s);
    if (out.reason == model::StopReason::kFault) throw Error("simulated trial failed: " + out.detail);
    step_us.insert(step_us.end(), s.step_us.begin(), s.step_us.end());
    step_cpu_us.insert(step_cpu_us.end(), s.step_cpu_us.begin(), s.step_cpu_us.end());
    qp_us.insert(qp_us.end(), s.qp_us.begin(), s.qp_us.end());
    iterations.insert(iterations.end(), s.iterations.begin(), s.iterations.end());
    max_kkt = std::max(max_kkt, s.max_kkt_residual);
    holds += s.holds;
    failures += s.qp_failures;
  }
  const MachineCounters machine1 = ReadMachineCounters();
  step_us.resize(steps);
  step_cpu_us.resize(steps);
  qp_us.resize(steps);
  iterations.resize(steps);
  // The tail itself: how many steps took longer than the 1 ms period, and the five longest.
  const long over_1ms = std::count_if(step_us.begin(), step_us.end(), [](float v) { return v > 1000.0f; });
  // The same in CPU time of the controller's thread: a step long in wall time but short in CPU time
  // lost the CPU (preemption, the hypervisor's steal), it did not compute for that long.
  const long over_1ms_cpu =
      std::count_if(step_cpu_us.begin(), step_cpu_us.end(), [](float v) { return v > 1000.0f; });
  std::vector<long> order(step_us.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<long>(i);
  const std::size_t top = std::min<std::size_t>(5, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(top), order.end(),
                    [&](long a, long b) { return step_us[a] > step_us[b]; });
  order.resize(top);
  std::vector<float> longest;
  for (long i : order) longest.push_back(step_us[i]);
  // Replays: the simulation is deterministic, so re-running a trial repeats every QP exactly (same
  // warm starts, same iterations). A longest step that is short when replayed was the machine's
  // doing (preemption, the hypervisor), not the controller's compute.
  ControllerBenchResult out;
  for (long i : order) {
    const auto it = std::upper_bound(trial_first_step.begin(), trial_first_step.end(), i) - 1;
    const int trial = static_cast<int>(it - trial_first_step.begin());
    const long local = i - *it;
    plan.index = trial;
    lab::SimTrialStats again;
    exec.RunUnrecorded(plan, participant, &again);
    const bool same = local < static_cast<long>(again.iterations.size()) && again.iterations[local] == iterations[i];
    out.longest_steps_replayed.push_back(
        {trial, local, step_us[i], iterations[i],
         local < static_cast<long>(again.step_us.size()) ? again.step_us[local] : -1.0f, same});
  }
  out.step_us = lab::TimingSummary::Of(step_us);
  out.steps_over_1ms = over_1ms;
  out.longest_steps_us = longest;
  out.step_cpu_us = lab::TimingSummary::Of(step_cpu_us);
  out.steps_over_1ms_cpu = over_1ms_cpu;
  out.involuntary_context_switches = machine1.involuntary_switches - machine0.involuntary_switches;
  out.machine_steal_s = (machine1.steal_ticks - machine0.steal_ticks) / machine0.ticks_per_s;
  out.qp_us = lab::TimingSummary::Of(qp_us);
  out.iterations_p50 = Percentile(iterations, 0.5);
  out.iterations_max = Percentile(iterations, 1.0);
  out.max_kkt_residual = max_kkt;
  out.horizon = horizon;
  out.arms = arms;
  out.backpack = backpack;
  out.realtime = realtime;
  out.rt_priority = realtime ? rt_priority : 0;
  out.paced = o.real_time;
  out.steps = steps;
  out.trials = trials;
  out.hold_steps = holds;
  out.qp_failures = failures;
  return out;
}

nlohmann::json ControllerBenchResult::ToJson() const {
  nlohmann::json replays = nlohmann::json::array();
  for (const ReplayedStep& r : longest_steps_replayed) {
    replays.push_back({{"trial", r.trial},
                       {"step", r.step},
                       {"step_us", r.step_us},
                       {"iterations", r.iterations},
                       {"replay_step_us", r.replay_step_us},
                       {"replay_same_iterations", r.replay_same_iterations}});
  }
  return {{"step_us", step_us.ToJson()},
          {"steps_over_1ms", steps_over_1ms},
          {"longest_steps_us", longest_steps_us},
          {"longest_steps_replayed", replays},
          {"step_cpu_us", step_cpu_us.ToJson()},
          {"steps_over_1ms_cpu", steps_over_1ms_cpu},
          {"involuntary_context_switches", involuntary_context_switches},
          {"machine_steal_s", machine_steal_s},
          {"qp_us", qp_us.ToJson()},
          {"iterations", {{"p50", iterations_p50}, {"max", iterations_max}}},
          {"max_kkt_residual", max_kkt_residual},
          {"horizon", horizon},
          {"arms", arms},
          {"backpack", backpack},
          {"realtime", realtime},
          {"rt_priority", rt_priority},
          {"paced", paced},
          {"steps", steps},
          {"trials", trials},
          {"hold_steps", hold_steps},
          {"qp_failures", qp_failures}};
}

std::string ControllerBenchText(const ControllerBenchResult& j) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "controller step, %d arms (%s), horizon %d, %ld steps over %ld simulated frontal bows (Comp), %s\n",
                j.arms, j.backpack.c_str(), j.horizon, j.steps, j.trials,
                j.realtime ? ("SCHED_FIFO " + std::to_string(j.rt_priority) + " + mlockall").c_str() : "normal scheduling");
  out += line;
  for (const auto& [k, t] : {std::pair<const char*, const lab::TimingSummary*>{"step_us", &j.step_us}, {"qp_us", &j.qp_us}}) {
    std::snprintf(line, sizeof(line), "  %-8s p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us\n", k, t->p50, t->p99,
                  t->p999, t->max);
    out += line;
  }
  std::snprintf(line, sizeof(line), "  step CPU time p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us\n", j.step_cpu_us.p50,
                j.step_cpu_us.p99, j.step_cpu_us.p999, j.step_cpu_us.max);
  out += line;
  std::snprintf(line, sizeof(line), "  steps over 1 ms: %ld wall, %ld CPU; %ld involuntary context switches; machine steal %.3f s\n",
                j.steps_over_1ms, j.steps_over_1ms_cpu, j.involuntary_context_switches, j.machine_steal_s);
  out += line;
  for (const ReplayedStep& r : j.longest_steps_replayed) {
    std::snprintf(line, sizeof(line), "  longest: trial %d step %ld: %.1f us (%d QP iterations); replayed: %.1f us%s\n", r.trial,
                  r.step, static_cast<double>(r.step_us), r.iterations, static_cast<double>(r.replay_step_us),
                  r.replay_same_iterations ? "" : " (iterations differ)");
    out += line;
  }
  std::snprintf(line, sizeof(line), "  QP iterations p50 %.0f max %.0f; largest KKT residual %.3g; hold steps %ld; QP failures %ld\n",
                j.iterations_p50, j.iterations_max, j.max_kkt_residual, j.hold_steps, j.qp_failures);
  out += line;
  return out;
}

}  // namespace slb::studies
