// slb-controller: the 1 kHz balance controller as a process over LCM (lib/lab/controller_process.h).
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
#include "model/types.h"

int main(int argc, char** argv) {
  using namespace slb;
  return RunMain("slb-controller", [&] {
    lab::ControllerProcessOptions o;
    bool summary = false;
    std::string lab_config;
    Options opts("slb-controller", "[options]", "The 1 kHz balance controller over LCM.");
    comm::AddBusOptions(opts, &o.bus, comm::BusRole::kLabProcess);
    opts.Value("duration", &o.duration_s, "S", "seconds to run (0 = until SIGINT/SIGTERM; --session: 0 unless given, it serves until stopped)").Range(0, 1e7)
        .Value("height", &o.height_m, "M", "participant height, m (the controller's model)").Range(0.5, 2.5)
        .Value("mass", &o.mass_kg, "KG", "participant mass, kg").Range(20, 300)
        .Value("horizon", &o.horizon, "N", "MPC stages (0 = data/mpc.toml's)").Range(0, model::kMaxHorizon)
        .Value("rt-priority", &o.rt_priority, "P", "SCHED_FIFO priority when permitted").Range(1, 99)
        .Flag("session", &o.session, "serve `slb session run --lab lcm`: idle until the runner starts a Comp trial")
        .Choice("arm-backend", &o.arm_backend, lab::kArmBackends, lab::ArmBackendName,
                "the lab's arms over LCM (sim) or Gen3 arms driven here over Kortex (kortex)")
        .Value("lab-config", &lab_config, "FILE",
               "--arm-backend kortex: the arms' lab config (empty: data/lab/gen3_arms.toml)")
        .Flag("summary-json", &summary, "print a JSON summary at exit");
    if (!opts.Parse(std::vector<std::string>(argv + 1, argv + argc))) return 0;
    if (o.session && !opts.Given("duration")) o.duration_s = 0;  // a session's controller runs until stopped
    const std::string key_words = comm::ResolveBusKey(o.bus);  // refused here, before the start-up line, when there is none
    if (o.arm_backend != lab::ArmBackend::kKortex && opts.Given("lab-config")) {
      throw Error("--lab-config needs --arm-backend kortex");
    }
    o.lab_config = lab_config;
    // The start-up line (stderr, also without --summary-json): what runs, where, with what.
    const std::string horizon = o.horizon > 0 ? std::to_string(o.horizon) + " stages" : "data/mpc.toml's horizon";
    const std::string what = o.session ? "session controller: holds until a Comp trial starts, the participant's model from it"
                                       : "one trial: participant model " + FormatNumber(o.height_m) + " m, " +
                                             FormatNumber(o.mass_kg) + " kg";
    std::fprintf(stderr,
                 "slb-controller (%s): %s; arms %s; MPC %s; SCHED_FIFO %d asked; LCM %s; %s; listens to %s, %s, %s; publishes %s, "
                 "%s; data %s; %s\n",
                 VersionText().c_str(), what.c_str(),
                 o.arm_backend == lab::ArmBackend::kKortex ? "driven here over Kortex" : "the lab's, over LCM",
                 horizon.c_str(), o.rt_priority,
                 o.bus.lcm_url.empty() ? comm::kDefaultLcmUrl : o.bus.lcm_url.c_str(), key_words.c_str(), comm::kMocapChannel,
                 comm::kArmStatusChannel, comm::kTrialEventChannel, comm::kArmCommandChannel,
                 comm::kControllerStatusChannel, DataDir().string().c_str(),
                 o.duration_s > 0 ? ("for " + FormatNumber(o.duration_s) + " s").c_str() : "until SIGINT/SIGTERM/SIGHUP");
    const lab::ControllerProcessSummary s = lab::RunControllerProcess(o);
    if (summary) std::cout << s.ToJson().dump() << std::endl;
    return s.signal_in_trial > 0 ? 128 + s.signal_in_trial : 0;  // stopped mid-trial: not a clean end
  });
}
