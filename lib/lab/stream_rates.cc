// NominalRates (trial_executor.h): the channel table's rates (comm/channels.h) for one trial.
#include "comm/channels.h"
#include "lab/trial_executor.h"

namespace slb::lab {

StreamRates NominalRates(model::Condition condition, int plates, int arms) {
  StreamRates r{};
  auto set = [&r](LiveStream s, double hz) { r[static_cast<std::size_t>(s)] = hz; };
  set(LiveStream::kMocap, comm::kMocapHz);
  set(LiveStream::kPlates, comm::kForcePlateHzPerPlate * plates);
  set(LiveStream::kBelt, comm::kTreadmillStatusHz);
  set(LiveStream::kButton, comm::kButtonHz);
  if (model::WearsBackpack(condition)) set(LiveStream::kArmStatus, comm::kArmStatusHzPerArm * arms);
  if (model::ControllerOn(condition)) {
    set(LiveStream::kArmCommands, comm::kArmCommandHzPerArm * arms);
    set(LiveStream::kController, comm::kControllerStatusHz);
  }
  return r;
}

}  // namespace slb::lab
