#include "studies/qp_dump.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

#include "common/error.h"
#include "common/file_write.h"
#include "lab/controller_step.h"
#include "lab/sim_trial.h"
#include "mpc/qp_export.h"

namespace slb::studies {
namespace {

nlohmann::json ToJson(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
nlohmann::json ToJson(const mpc::Triplets& t) { return {{"i", t.i}, {"j", t.j}, {"v", t.v}}; }

}  // namespace

QpDumpSummary DumpControllerQps(const QpDumpRequest& r) {
  if (r.steps < 1 || r.steps > 100000) throw Error("--steps: expected 1 to 100000");
  if (r.out_dir.empty()) throw Error("--out DIR is required");
  lab::SimTrialOptions options;
  options.seed = r.seed;
  options.horizon = r.horizon;
  options.mpc_config_file = r.mpc_config;
  lab::SimTrialExecutor executor(options);
  std::filesystem::create_directories(r.out_dir);
  lab::TrialPlan plan;
  plan.task = model::Task::kFrontalBow;
  plan.condition = model::Condition::kComp;
  const store::Participant participant{"dump", 1.74, 73.7, std::nullopt, std::nullopt, ""};
  QpDumpSummary summary;
  const lab::StepObserver write = [&](const lab::ControllerStep& step, std::int64_t now_us) {
    const control::ControllerStatus& st = step.controller().output().status;
    const bool solved_qp = !(st.flags & control::kStatusHold) || (st.flags & control::kStatusQpFailed);
    if (!solved_qp) return true;
    const mpc::Mpc& mpc = step.controller().mpc();
    const mpc::StandardQp qp = mpc::ExportStandardQp(mpc);
    std::string status = "solved";
    for (int a = 0; a < step.num_arms(); ++a) {
      if (!mpc.output().arms[a].result.ok()) status = mpc::QpStatusName(mpc.output().arms[a].result.status);
    }
    summary.failed += mpc.output().any_braking ? 1 : 0;
    summary.n = qp.n;
    summary.m = qp.m;
    const nlohmann::json j = {{"n", qp.n},           {"m", qp.m},           {"P", ToJson(qp.p_upper)},
                              {"A", ToJson(qp.a)},   {"q", ToJson(qp.q)},   {"l", ToJson(qp.l)},
                              {"u", ToJson(qp.u)},   {"x", ToJson(qp.x)},   {"y", ToJson(qp.y)},
                              {"solve_us", qp.solve_us}, {"status", status}, {"time_s", now_us * 1e-6},
                              {"horizon", step.controller().config().mpc.horizon},
                              {"stage_dt_s", step.controller().config().mpc.stage_dt_s}};
    char name[32];
    std::snprintf(name, sizeof(name), "dump_%04d.json", summary.written);
    const std::filesystem::path path = r.out_dir / name;
    WriteJsonFile(path, j);
    return ++summary.written < r.steps;
  };
  for (int trial = 0; summary.written < r.steps; ++trial) {
    plan.index = trial;
    const lab::TrialOutcome out = executor.RunUnrecorded(plan, participant, nullptr, false, write);
    if (out.reason == model::StopReason::kFault) throw Error("simulated trial failed: " + out.detail);
  }
  return summary;
}

}  // namespace slb::studies
