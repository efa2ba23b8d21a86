#include "lab/executors.h"

#include "common/data_file.h"
#include "common/error.h"
#include "lab/lcm_trial.h"
#include "lab/sim_trial.h"

namespace slb::lab {

std::string_view LabKindName(LabKind lab) { return lab == LabKind::kLcm ? "lcm" : "sim"; }

std::unique_ptr<TrialExecutor> MakeExecutor(const ExecutorRequest& r) {
  if (r.lab == LabKind::kSim) {
    SimTrialOptions options;
    options.data_dir = DataDir();
    options.real_time = !r.fast;
    options.seed = r.seed;
    return std::make_unique<SimTrialExecutor>(options);
  }
  if (r.fast) throw Error("--fast: the lcm lab runs in real time (--fast is for --lab sim)");
  LcmTrialOptions options;
  options.lcm_url = r.lcm_url;
  options.allow_lcm_ttl = r.allow_lcm_ttl;
  options.lab_key = r.lab_key;
  options.seed = r.seed;
  options.data_dir = DataDir();
  return std::make_unique<LcmTrialExecutor>(options);
}

}  // namespace slb::lab
