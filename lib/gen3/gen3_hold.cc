#include "gen3/gen3_hold.h"

namespace slb::gen3 {

Gen3HoldReport RunGen3Hold(const Gen3HoldOptions& options, const model::ArmModel& model,
                           const std::function<bool()>& stop) {
  Gen3HoldReport report;
  report.address = options.arm.connection.address;
  KortexDriverConfig config = options.arm.driver;
  config.hold_wrist_at_measured = true;
  KortexGen3Driver driver(options.arm.connection, options.arm.credentials, model, options.arm.limits, config);
  if (driver.Configure() != drivers::ReturnType::kOk) {
    report.error = driver.error();
    return report;
  }
  report.arm_state_before = kortex::pb::ArmState_Name(driver.arm_state_at_configure());
  if (driver.Activate() != drivers::ReturnType::kOk) {
    report.error = driver.error();
    return report;
  }
  // The position to hold: where the arm is at the first read.
  drivers::ArmState measured;
  drivers::ArmCommand hold;
  const std::int64_t cycles = static_cast<std::int64_t>(options.seconds * 1000.0 + 0.5);
  const std::int64_t missed = RunAtOneKilohertz([&](std::int64_t k, std::int64_t now_us) {
    if (k >= cycles || (stop && stop())) return false;
    driver.Read(now_us, &measured);
    if (k == 0) hold.q = measured.q;
    hold.utime_us = now_us;
    driver.Write(now_us, hold);
    return true;
  });
  if (driver.Deactivate() != drivers::ReturnType::kOk) report.error = driver.error();
  report.link = LinkReportOf(driver, missed);
  report.servoing_restored = driver.servoing_restored();
  report.fault = driver.fault();
  return report;
}

}  // namespace slb::gen3
