// `slb mpc dump`: writes K consecutive dual-arm MPC QPs of the synthetic frontal-bow trial
// (lib/mpc/synthetic_trial.h), closed loop, one JSON file each (dump_0000.json, ...):
//   min 1/2 x'P x + q'x  s.t.  l <= A x <= u
// {"n", "m", "P": upper-triangle triplets {"i","j","v"} (0-based), "A": triplets, "q", "l", "u"
//  (+-1e30 = infinite), "x", "y" (our solution and multipliers, P x + q + A'y = 0), "solve_us",
//  "status"}. Conventions: lib/mpc/README.md.
#include <boost/program_options.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "mpc/mpc.h"
#include "mpc/qp_export.h"
#include "mpc/synthetic_trial.h"

namespace po = boost::program_options;

namespace slb::cli {
namespace {

nlohmann::json ToJson(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

nlohmann::json ToJson(const mpc::Triplets& t) { return {{"i", t.i}, {"j", t.j}, {"v", t.v}}; }

int RunDump(const std::vector<std::string>& args) {
  int steps = 10, horizon = 0;
  std::string out_dir, config_file = (DataDir() / "mpc.toml").string();
  po::options_description opts(
      "slb mpc dump [--steps K] [--horizon N] [--config FILE] --out DIR:\n"
      "writes K consecutive dual-arm QPs of the synthetic frontal-bow trial as DIR/dump_0000.json ...");
  opts.add_options()("help,h", "this help")("steps", po::value(&steps)->default_value(10), "number of QPs, >= 1")(
      "horizon", po::value(&horizon), "stages N (default: the config's)")(
      "config", po::value(&config_file), "MPC configuration (default: data/mpc.toml)")(
      "out", po::value(&out_dir), "output directory (created if missing; required)");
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
  if (out_dir.empty()) throw Error("--out DIR is required");
  if (steps < 1 || steps > 100000) throw Error("--steps: expected an integer in [1, 100000]");
  mpc::MpcConfig config = mpc::LoadMpcConfig(config_file);
  if (vm.count("horizon")) {
    if (horizon < 1 || horizon > 200) throw Error("--horizon: expected an integer in [1, 200]");
    config.horizon = horizon;
  }
  std::filesystem::create_directories(out_dir);
  mpc::Mpc controller;
  controller.Setup(config, 2);
  mpc::SyntheticBowTrial trial(config.horizon, config.stage_dt_s, 2);
  std::vector<mpc::ArmInput> inputs = trial.MakeInputs();
  int failed = 0;
  for (int k = 0; k < steps; ++k) {
    trial.FillInputs(inputs);
    const mpc::MpcOutput& out = controller.Solve(inputs, 0.5);
    const mpc::StandardQp qp = mpc::ExportStandardQp(controller);
    std::string status = "solved";
    for (int a = 0; a < out.num_arms; ++a) {
      if (!out.arms[a].result.ok()) status = mpc::QpStatusName(out.arms[a].result.status);
    }
    failed += out.any_braking;
    const nlohmann::json j = {{"n", qp.n},          {"m", qp.m},          {"P", ToJson(qp.p_upper)},
                              {"A", ToJson(qp.a)},  {"q", ToJson(qp.q)},  {"l", ToJson(qp.l)},
                              {"u", ToJson(qp.u)},  {"x", ToJson(qp.x)},  {"y", ToJson(qp.y)},
                              {"solve_us", qp.solve_us}, {"status", status}, {"time_s", trial.time_s()},
                              {"horizon", config.horizon}, {"stage_dt_s", config.stage_dt_s}};
    char name[32];
    std::snprintf(name, sizeof(name), "dump_%04d.json", k);
    const std::filesystem::path path = std::filesystem::path(out_dir) / name;
    std::ofstream f(path);
    if (!f) throw Error(path.string() + ": cannot write");
    f << j.dump() << '\n';
    trial.Advance(out);
  }
  std::cout << "wrote " << steps << " QPs (n = " << 8 * config.horizon << ", m = " << 24 * config.horizon
            << ") to " << out_dir << (failed ? ", " + std::to_string(failed) + " failed" : "") << "\n";
  return failed ? 1 : 0;
}

int RunMpc(const std::vector<std::string>& args) {
  std::string sub;
  std::vector<std::string> rest;
  if (!SplitSubcommand(args, &sub, &rest)) {
    std::cout << "slb mpc dump [--steps K] [--horizon N] [--config FILE] --out DIR\n";
    return args.empty() ? 2 : 0;
  }
  if (sub == "dump") return RunDump(rest);
  throw Error("slb mpc: unknown sub-command '" + sub + "' (expected: dump)");
}

static const Registrar registrar({"mpc", "dump the MPC's dual-arm QPs of a synthetic trial (JSON)", RunMpc});

}  // namespace
}  // namespace slb::cli
