#include "gen3/gen3_bringup.h"

#include <chrono>

#include "common/clock.h"
#include "common/realtime.h"
#include "gen3/kortex_lab.h"

namespace slb::gen3 {

BringupArm BringupArmFromLab(const std::filesystem::path& lab_file, const std::string& address,
                             std::optional<int> tcp_port, std::optional<int> udp_port, std::string* warning) {
  const KortexLab lab = LoadKortexLab(lab_file);
  *warning = lab.warning;
  BringupArm a;
  a.connection = kortex::ConnectionFor(lab.arms, address, tcp_port.value_or(-1), udp_port.value_or(-1));
  a.credentials = lab.credentials;
  a.driver = lab.driver;
  return a;
}

LinkReport LinkReportOf(const KortexGen3Driver& driver, std::int64_t deadlines_missed) {
  const KortexCycleStats& s = driver.stats();
  LinkReport r;
  r.frames_sent = s.frames_sent;
  r.feedback_received = s.feedback_received;
  r.lost = s.lost;
  r.late = s.late;
  r.gaps = s.gaps;
  r.longest_gap_ms = s.longest_gap_ms;
  r.longest_gap_cycles = s.longest_gap_cycles;
  r.bridged = s.bridged;
  r.not_yet = s.not_yet;
  r.feedback_budget_ms = driver.feedback_budget_ms();
  r.low_level_after_ms = s.low_level_after_ms;
  r.rtt_p50_us = s.rtt_us.Percentile(0.5);
  r.rtt_p99_us = s.rtt_us.Percentile(0.99);
  r.rtt_max_us = s.rtt_us.max();
  r.max_command_step_deg = s.max_command_step_deg;
  r.step_capped = driver.limiter().step_capped_count();
  r.lead_clamped = s.lead_clamped;
  r.deadlines_missed = deadlines_missed;
  return r;
}

std::int64_t RunAtOneKilohertz(const std::function<bool(std::int64_t k, std::int64_t now_us)>& cycle) {
  DeadlineLoop loop(std::chrono::microseconds(1000));
  std::int64_t missed = 0;
  for (std::int64_t k = 0; cycle(k, MonotonicUs()); ++k) missed += loop.Wait();
  return missed;
}

void RunServoing(const BringupArm& arm, const model::ArmModel& model,
                 const std::function<bool(KortexGen3Driver& driver, std::int64_t k, std::int64_t now_us)>& cycle,
                 ServoingRun* run) {
  run->address = arm.connection.address;
  KortexDriverConfig config = arm.driver;
  config.hold_wrist_at_measured = true;
  KortexGen3Driver driver(arm.connection, arm.credentials, model, arm.limits, config);
  if (driver.Configure() != drivers::ReturnType::kOk) {
    run->error = driver.error();
    return;
  }
  run->arm_state_before = kortex::pb::ArmState_Name(driver.arm_state_at_configure());
  if (driver.Activate() != drivers::ReturnType::kOk) {
    run->error = driver.error();
    return;
  }
  const std::int64_t missed =
      RunAtOneKilohertz([&](std::int64_t k, std::int64_t now_us) { return cycle(driver, k, now_us); });
  if (driver.Deactivate() != drivers::ReturnType::kOk) run->error = driver.error();
  run->link = LinkReportOf(driver, missed);
  run->servoing_restored = driver.servoing_restored();
  run->fault = driver.fault();
}

}  // namespace slb::gen3
