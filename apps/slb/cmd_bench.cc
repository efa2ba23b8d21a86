// `slb bench controller`: the whole 1 kHz step (estimate + plan + MPC) in closed loop with the
// virtual lab's participant doing frontal bows (Comp), timed per step and per QP.
#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <thread>

#include "comm/runtime.h"
#include "command.h"
#include "common/error.h"
#include "planning/com_planner.h"
#include "protocol/sim_trial.h"

namespace po = boost::program_options;

namespace slb::cli {
namespace {

template <typename T>
double Percentile(std::vector<T> v, double p) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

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

int RunBenchController(const std::vector<std::string>& args) {
  int horizon = 20, arms = 2, rt_priority = 0;
  long steps = 100000;
  std::uint64_t seed = 1;
  std::string backpack;
  po::options_description opts(
      "slb bench controller [options]: closed-loop timing of the controller step on simulated frontal bows");
  opts.add_options()("help,h", "this help")
      ("horizon", po::value(&horizon)->default_value(20), "MPC stages")
      ("steps", po::value(&steps)->default_value(100000), "controller steps to time (1 kHz)")
      ("arms", po::value(&arms)->default_value(2),
       "arms on the backpack, 1 to 4 (3 or 4: data/backpack_4arms.toml unless --backpack)")
      ("backpack", po::value(&backpack), "backpack file (relative: to the data directory; default data/backpack.toml)")
      ("seed", po::value(&seed)->default_value(1), "virtual participant seed")
      ("realtime", po::value(&rt_priority)->implicit_value(80),
       "time under SCHED_FIFO at this priority (default 80) with mlockall, as the real controller loop runs, "
       "with a 40 ms pause between simulated trials (the kernel throttles a real-time task that never sleeps: "
       "50 ms in every second by default); refused (not root): an error")
      ("paced", "pace the simulated 1 ms steps at wall-clock time (absolute deadlines, like slb-controller); "
                "10^6 steps take 1000 s")
      ("json", "one JSON object instead of text");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(opts).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw Error(e.what());
  }
  if (vm.count("help")) {
    std::cout << opts;
    return 0;
  }
  if (horizon < 1 || horizon > planning::kMaxHorizon) {
    throw Error("--horizon: expected 1 to " + std::to_string(planning::kMaxHorizon));
  }
  if (steps < 1) throw Error("--steps: expected >= 1");
  if (arms < 1 || arms > 4) throw Error("--arms: expected 1 to 4");
  if (vm.count("realtime") && (rt_priority < 1 || rt_priority > 99)) throw Error("--realtime: priority 1 to 99");
  if (backpack.empty()) backpack = arms > 2 ? "backpack_4arms.toml" : "backpack.toml";
  protocol::SimTrialOptions o;
  o.seed = seed;
  o.horizon = horizon;
  o.num_arms = arms;
  o.backpack_file = backpack;
  o.real_time = vm.count("paced") > 0;
  const bool realtime = vm.count("realtime") > 0;
  if (realtime) {
    // SCHED_FIFO and mlockall as slb-controller takes them; here a refusal is an error.
    const std::string refused = comm::TryRealtime(rt_priority);
    if (!refused.empty()) throw Error("--realtime: " + refused + "; run as root or without --realtime");
  }
  protocol::SimTrialExecutor exec(o);
  protocol::TrialPlan plan;
  plan.task = "frontal_bow";
  plan.condition = "Comp";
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
    protocol::SimTrialStats s;
    const protocol::TrialOutcome out = exec.RunUnrecorded(plan, participant, &s);
    if (out.reason == store::StopReason::kFault) throw Error("simulated trial failed: " + out.detail);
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
  auto stats = [](const std::vector<float>& v) {
    return nlohmann::json{{"p50", Percentile(v, 0.5)}, {"p99", Percentile(v, 0.99)}, {"p999", Percentile(v, 0.999)},
                          {"max", Percentile(v, 1.0)}};
  };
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
  nlohmann::json replays = nlohmann::json::array();
  for (long i : order) {
    const auto it = std::upper_bound(trial_first_step.begin(), trial_first_step.end(), i) - 1;
    const int trial = static_cast<int>(it - trial_first_step.begin());
    const long local = i - *it;
    plan.index = trial;
    protocol::SimTrialStats again;
    exec.RunUnrecorded(plan, participant, &again);
    const bool same = local < static_cast<long>(again.iterations.size()) && again.iterations[local] == iterations[i];
    replays.push_back({{"trial", trial},
                       {"step", local},
                       {"step_us", step_us[i]},
                       {"iterations", iterations[i]},
                       {"replay_step_us", local < static_cast<long>(again.step_us.size()) ? again.step_us[local] : -1.0f},
                       {"replay_same_iterations", same}});
  }
  nlohmann::json j{{"step_us", stats(step_us)},
                   {"steps_over_1ms", over_1ms},
                   {"longest_steps_us", longest},
                   {"longest_steps_replayed", replays},
                   {"step_cpu_us", stats(step_cpu_us)},
                   {"steps_over_1ms_cpu", over_1ms_cpu},
                   {"involuntary_context_switches", machine1.involuntary_switches - machine0.involuntary_switches},
                   {"machine_steal_s", (machine1.steal_ticks - machine0.steal_ticks) / machine0.ticks_per_s},
                   {"qp_us", stats(qp_us)},
                   {"iterations", {{"p50", Percentile(iterations, 0.5)}, {"max", Percentile(iterations, 1.0)}}},
                   {"max_kkt_residual", max_kkt},
                   {"horizon", horizon},
                   {"arms", arms},
                   {"backpack", backpack},
                   {"realtime", realtime},
                   {"rt_priority", realtime ? rt_priority : 0},
                   {"paced", o.real_time},
                   {"steps", steps},
                   {"trials", trials},
                   {"hold_steps", holds},
                   {"qp_failures", failures}};
  if (vm.count("json")) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("controller step, %d arms (%s), horizon %d, %ld steps over %ld simulated frontal bows (Comp), %s\n",
              arms, backpack.c_str(), horizon, steps, trials,
              realtime ? ("SCHED_FIFO " + std::to_string(rt_priority) + " + mlockall").c_str() : "normal scheduling");
  for (const char* k : {"step_us", "qp_us"}) {
    std::printf("  %-8s p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us\n", k, j[k]["p50"].get<double>(),
                j[k]["p99"].get<double>(), j[k]["p999"].get<double>(), j[k]["max"].get<double>());
  }
  std::printf("  step CPU time p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us\n", j["step_cpu_us"]["p50"].get<double>(),
              j["step_cpu_us"]["p99"].get<double>(), j["step_cpu_us"]["p999"].get<double>(),
              j["step_cpu_us"]["max"].get<double>());
  std::printf("  steps over 1 ms: %ld wall, %ld CPU; %ld involuntary context switches; machine steal %.3f s\n",
              over_1ms, over_1ms_cpu, j["involuntary_context_switches"].get<long>(), j["machine_steal_s"].get<double>());
  for (const auto& r : replays) {
    std::printf("  longest: trial %d step %ld: %.1f us (%d QP iterations); replayed: %.1f us%s\n", r["trial"].get<int>(),
                r["step"].get<long>(), r["step_us"].get<double>(), r["iterations"].get<int>(),
                r["replay_step_us"].get<double>(), r["replay_same_iterations"].get<bool>() ? "" : " (iterations differ)");
  }
  std::printf("  QP iterations p50 %.0f max %.0f; largest KKT residual %.3g; hold steps %ld; QP failures %ld\n",
              j["iterations"]["p50"].get<double>(), j["iterations"]["max"].get<double>(), max_kkt, holds, failures);
  return 0;
}

int RunBench(const std::vector<std::string>& args) {
  std::string sub;
  std::vector<std::string> rest;
  if (!SplitSubcommand(args, &sub, &rest)) {
    std::printf("usage: slb bench controller [--horizon N] [--steps K] [--arms A] [--backpack FILE] [--realtime [P]] [--json]\n");
    return args.empty() ? 2 : 0;
  }
  if (sub == "controller") return RunBenchController(rest);
  throw Error("bench: unknown benchmark '" + sub + "' (expected: controller)");
}

const Registrar kRegistrar({"bench", "benchmarks: the closed-loop controller step (slb bench controller)", RunBench});

}  // namespace
}  // namespace slb::cli
