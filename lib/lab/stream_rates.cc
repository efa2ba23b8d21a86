// NominalRates (trial_executor.h): the channel table's rates (comm/channels.h) for one trial.
#include "comm/channels.h"
#include "lab/trial_executor.h"

namespace slb::lab {

StreamRates NominalRates(model::Condition condition, int plates, int arms) {
  StreamRates r{};
  auto set = [&r](LiveStream s, double hz) { r[static_cast<std::size_t>(s)] = hz; };
  set(LiveStream::kMocap, comm::kMocapRateHz);
  set(LiveStream::kPlates, comm::kForcePlateRateHz * plates);
  set(LiveStream::kBelt, comm::kTreadmillStatusRateHz);
  set(LiveStream::kButton, comm::kButtonRateHz);
  if (model::WearsBackpack(condition)) set(LiveStream::kArmStatus, comm::kArmStatusRateHz * arms);
  if (model::ControllerOn(condition)) {
    set(LiveStream::kArmCommands, comm::kArmCommandRateHz * arms);
    set(LiveStream::kController, comm::kControllerStatusRateHz);
  }
  return r;
}

}  // namespace slb::lab
