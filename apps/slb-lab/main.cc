// slb-lab: the virtual lab as a process over LCM (lib/lab/lab_process.h says what it does).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "comm/channels.h"
#include "comm/bus_options.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/numbers.h"
#include "common/options.h"
#include "lab/controller_process.h"
#include "lab/lab_process.h"
#include "model/study.h"

int main(int argc, char** argv) {
  using namespace slb;
  return RunMain("slb-lab", [&] {
    lab::LabProcessOptions o;
    bool summary = false;
    std::optional<double> start_belt;
    lab::ArmBackend arms = lab::ArmBackend::kSim;
    std::string lab_config, addresses;
    Options opts("slb-lab", "[options]", "The virtual lab in real time over LCM: one trial, or a session's lab (--session).");
    comm::AddBusOptions(opts, &o.bus, comm::BusRole::kLabProcess);
    opts.Flag("session", &o.session, "serve `slb session run --lab lcm`: idle until the runner starts a trial")
        .Value("duration", &o.duration_s, "S", "seconds to run (one trial: simulated time; --session: lifetime, 0 unless given; 0 = until a signal)")
        .Range(0, 1e7)
        .Choice("task", &o.task, model::kTasks, model::TaskName, "the bow (one trial)")
        .Choice("condition", &o.condition, model::kConditions, model::ConditionName,
                "the condition (one trial)")
        .Value("participant", &o.participant, "ID", "participant id (one trial)")
        .Printable()
        .Value("height", &o.height_m, "M", "participant height, m (one trial)")
        .Range(0.5, 2.5)
        .Value("mass", &o.mass_kg, "KG", "participant mass, kg (one trial)")
        .Range(20, 300)
        .Value("seed", &o.seed, "N", "participant and device noise seed (one trial)")
        .Value("start-belt", &start_belt, "MPS", "start the belt at this backward speed without a command")
        .Range(0, 0.5)
        .Choice("arms", &arms, lab::kArmBackends, lab::ArmBackendName,
                "the arms over LCM (sim) or each served over Kinova's Kortex protocol (kortex)")
        .Value("lab-config", &lab_config, "FILE",
               "--arms kortex: the arms' lab config (empty: data/lab/gen3_arms_virtual.toml)")
        .Value("kortex-address", &addresses, "A,B",
               "--arms kortex: the arms' IPv4 addresses in the backpack's order (empty: the lab config's)")
        .Flag("summary-json", &summary, "print a JSON summary at exit");
    if (!opts.Parse(std::vector<std::string>(argv + 1, argv + argc))) return 0;
    if (o.session && !opts.Given("duration")) o.duration_s = 0;  // a session's lab runs until stopped
    const std::string key_words = comm::ResolveBusKey(o.bus);  // refused here, before the start-up line, when there is none
    o.kortex_arms = arms == lab::ArmBackend::kKortex;
    if (!o.kortex_arms && (opts.Given("lab-config") || opts.Given("kortex-address"))) {
      throw Error("--lab-config and --kortex-address need --arms kortex");
    }
    o.lab_config = lab_config;
    for (std::size_t at = 0; !addresses.empty();) {
      const std::size_t comma = addresses.find(',', at);
      o.kortex_addresses.push_back(addresses.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    o.start_belt_mps = start_belt;
    // The start-up line (stderr, also without --summary-json): what runs, where, with what.
    const std::string what =
        o.session ? "session lab: idle until `slb session run --lab lcm` starts a trial"
                  : "one trial: " + std::string(model::TaskName(o.task)) + " " +
                        std::string(model::ConditionName(o.condition)) + ", participant " + o.participant + " (" +
                        FormatNumber(o.height_m) + " m, " + FormatNumber(o.mass_kg) + " kg, seed " +
                        std::to_string(o.seed) + ")" +
                        (start_belt ? ", belt started at " + FormatNumber(*start_belt) + " m/s" : "");
    std::fprintf(stderr,
                 "slb-lab (%s): %s; arms %s; LCM %s; %s; listens to %s, %s, %s; publishes %s, %s, %s, %s, %s, %s; data %s; %s\n",
                 VersionText().c_str(), what.c_str(),
                 o.kortex_arms ? "served over Kortex" : "over LCM", o.bus.lcm_url.empty() ? comm::kDefaultLcmUrl : o.bus.lcm_url.c_str(),
                 key_words.c_str(),
                 comm::kTrialEventChannel, comm::kArmCommandChannel, comm::kTreadmillCommandChannel, comm::kMocapChannel,
                 comm::kForcePlateChannel, comm::kTreadmillStatusChannel, comm::kButtonChannel, comm::kArmStatusChannel,
                 comm::kTrialEventChannel, DataDir().string().c_str(),
                 o.duration_s > 0 ? ("for " + FormatNumber(o.duration_s) + " s").c_str() : "until SIGINT/SIGTERM/SIGHUP");
    const lab::LabProcessSummary s = lab::RunLabProcess(o);
    if (summary) std::cout << s.ToJson().dump() << std::endl;
    return s.signal_in_trial > 0 ? 128 + s.signal_in_trial : 0;  // stopped mid-trial: not a clean end
  });
}
