#include "gen3/gen3_hold.h"

namespace slb::gen3 {

Gen3HoldReport RunGen3Hold(const Gen3HoldOptions& options, const model::ArmModel& model,
                           const std::function<bool()>& stop) {
  Gen3HoldReport report;
  // The position to hold: where the arm is at the first read.
  drivers::ArmState measured;
  drivers::ArmCommand hold;
  const std::int64_t cycles = static_cast<std::int64_t>(options.seconds * 1000.0 + 0.5);
  RunServoing(
      options.arm, model,
      [&](KortexGen3Driver& driver, std::int64_t k, std::int64_t now_us) {
        if (k >= cycles || (stop && stop())) return false;
        driver.Read(now_us, &measured);
        if (k == 0) hold.q = measured.q;
        hold.utime_us = now_us;
        driver.Write(now_us, hold);
        return true;
      },
      &report);
  return report;
}

}  // namespace slb::gen3
