// Which lab runs a session's trials: sim (the virtual lab in this process, sim_trial.h) or lcm
// (the lab's processes over LCM, lcm_trial.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "comm/lab_key.h"
#include "lab/trial_executor.h"

namespace slb::lab {

enum class LabKind { kSim, kLcm };
inline constexpr LabKind kLabKinds[] = {LabKind::kSim, LabKind::kLcm};
std::string_view LabKindName(LabKind lab);  // "sim", "lcm"

struct ExecutorRequest {
  LabKind lab{LabKind::kSim};
  bool fast{false};        // sim only: not paced at real time
  std::uint64_t seed{1};   // the virtual lab's seed (told to an lcm virtual lab too)
  std::string lcm_url;     // lcm only; empty: the default URL
  bool allow_lcm_ttl{false};  // lcm only: take a udpm URL with ttl > 0 (with a warning)
  comm::LabKeyChoice lab_key;  // lcm only: the lab key (comm/lab_key.h)
};

/// Throws slb::Error for --fast with the lcm lab.
std::unique_ptr<TrialExecutor> MakeExecutor(const ExecutorRequest& request);

}  // namespace slb::lab
