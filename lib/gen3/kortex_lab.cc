#include "gen3/kortex_lab.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "common/data_file.h"
#include "common/error.h"

namespace slb::gen3 {
namespace {

KortexDriverConfig ReadDriver(const std::filesystem::path& file) {
  KortexDriverConfig c;
  const DataFile f = DataFile::Load(file);
  const auto t = f.root().OptionalTable("driver");
  if (!t) return c;
  if (t->Has("feedback_budget_cycles")) {
    t->Fail("feedback_budget_cycles",
            "replaced by feedback_budget_ms (the time without an answer before the fault; unset: 100 ms)");
  }
  t->RejectUnknownKeys({"feedback_budget_ms", "feedback_wait_us", "max_lead_deg", "held_tolerance_deg",
                        "send_velocity", "servoing_wait_ms"});
  if (t->Has("feedback_budget_ms")) {
    const double budget = t->Number("feedback_budget_ms");
    if (!(budget >= 1.0 && budget <= 60'000.0)) t->Fail("feedback_budget_ms", "expected a number in [1, 60000]");
    c.feedback_budget_ms = budget;
  }
  c.feedback_wait_us = t->IntegerOr("feedback_wait_us", c.feedback_wait_us);
  if (c.feedback_wait_us < 0 || c.feedback_wait_us > 100'000)
    t->Fail("feedback_wait_us", "expected an integer in [0, 100000]");
  c.max_lead_deg = t->NumberOr("max_lead_deg", c.max_lead_deg);
  if (!(c.max_lead_deg > 0.0)) t->Fail("max_lead_deg", "expected a number > 0");
  c.held_tolerance_deg = t->NumberOr("held_tolerance_deg", c.held_tolerance_deg);
  if (!(c.held_tolerance_deg > 0.0)) t->Fail("held_tolerance_deg", "expected a number > 0");
  c.send_velocity = t->BoolOr("send_velocity", c.send_velocity);
  c.servoing_wait_ms = t->NumberOr("servoing_wait_ms", c.servoing_wait_ms);
  if (!(c.servoing_wait_ms >= 10.0 && c.servoing_wait_ms <= 60'000.0))
    t->Fail("servoing_wait_ms", "expected a number in [10, 60000]");
  return c;
}

}  // namespace

KortexLab LoadKortexLab(const std::filesystem::path& file) {
  KortexLab lab;
  lab.arms = kortex::LoadLabArms(file);
  lab.credentials = kortex::LoadCredentials(lab.arms.credentials_file, &lab.warning);
  lab.driver = ReadDriver(file);
  return lab;
}

std::filesystem::path DefaultKortexLabConfig(const std::filesystem::path& data_dir) {
  const char* env = std::getenv("SLB_LAB_CONFIG");
  if (env != nullptr && *env != '\0') return env;
  return data_dir / "lab/gen3_arms.toml";
}

std::vector<std::unique_ptr<KortexGen3Driver>> MakeKortexDrivers(const KortexLab& lab,
                                                                 const model::BackpackModel& backpack,
                                                                 const drivers::LimiterConfig& limits) {
  std::vector<std::unique_ptr<KortexGen3Driver>> drivers;
  for (const model::ArmModel& arm : backpack.arms) {
    const kortex::ArmConnection* found = nullptr;
    for (const kortex::ArmConnection& c : lab.arms.arms) {
      if (c.mount == arm.mount_name) found = &c;
    }
    if (found == nullptr) {
      throw Error(lab.arms.file.string() + ": no [[arm]] with mount = \"" + arm.mount_name +
                  "\" (the backpack's arms need one each)");
    }
    drivers.push_back(std::make_unique<KortexGen3Driver>(*found, lab.credentials, arm, limits, lab.driver));
  }
  return drivers;
}

KortexArms::KortexArms(const KortexLab& lab, const model::BackpackModel& backpack, const drivers::LimiterConfig& limits)
    : drivers_(MakeKortexDrivers(lab, backpack, limits)),
      state_(drivers_.size()),
      fresh_(drivers_.size(), false) {}

KortexArms::~KortexArms() {
  for (auto& d : drivers_) d->Deactivate();
}

void KortexArms::Start() {
  for (auto& d : drivers_) {
    if (d->Configure() == drivers::ReturnType::kOk && d->Activate() == drivers::ReturnType::kOk) continue;
    const std::string why = d->error();
    for (auto& other : drivers_) other->Deactivate();
    throw Error(why);
  }
}

void KortexArms::Read(std::int64_t now_us) {
  for (std::size_t a = 0; a < drivers_.size(); ++a) {
    fresh_[a] = drivers_[a]->Read(now_us, &state_[a]) == drivers::ReturnType::kOk;
    if (fault_.empty() && drivers_[a]->faulted()) fault_ = drivers_[a]->fault();
  }
}

void KortexArms::Write(int a, std::int64_t now_us, const drivers::ArmCommand& command) {
  KortexGen3Driver& d = *drivers_[static_cast<std::size_t>(a)];
  d.Write(now_us, command);
  if (fault_.empty() && d.faulted()) fault_ = d.fault();
}

void KortexArms::Hold(int a, std::int64_t now_us) {
  drivers::ArmCommand stale = {};  // utime 0: older than any staleness limit, so the limiter holds
  stale.q = state_[static_cast<std::size_t>(a)].q;
  Write(a, now_us, stale);
}

std::string KortexArms::Stop(const std::function<std::int64_t()>& clock_us, double max_s) {
  const auto period = std::chrono::microseconds(1000);
  auto next = std::chrono::steady_clock::now();
  const auto end = next + std::chrono::microseconds(static_cast<std::int64_t>(max_s * 1e6));
  int at_rest = 0;
  while (at_rest < 5 && next < end) {  // five cycles in a row at rest
    const std::int64_t now = clock_us();
    Read(now);
    bool rest = true;
    for (int a = 0; a < num_arms(); ++a) {
      if (drivers_[static_cast<std::size_t>(a)]->lifecycle() != drivers::Lifecycle::kActive) continue;
      Hold(a, now);
      for (int j = 0; j < model::kArmJoints; ++j) rest = rest && std::abs(state(a).qd[j]) < 0.01;
    }
    at_rest = rest ? at_rest + 1 : 0;
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::string errors;
  for (auto& d : drivers_) {
    if (d->lifecycle() != drivers::Lifecycle::kActive) continue;
    if (d->Deactivate() != drivers::ReturnType::kOk) errors += (errors.empty() ? "" : "; ") + d->error();
  }
  return errors;
}

}  // namespace slb::gen3
