#include "sim/lab.h"

#include <cmath>

#include "common/error.h"
#include "model/model_files.h"
#include "sim/human/dynamic_body.h"
#include "sim/sim_config.h"

namespace slb::sim {

std::string_view BodyKindName(BodyKind k) { return k == BodyKind::kKinematic ? "kinematic" : "dynamic"; }

std::optional<BodyKind> ParseBodyKind(std::string_view s) {
  if (s == "dynamic") return BodyKind::kDynamic;
  if (s == "kinematic") return BodyKind::kKinematic;
  return std::nullopt;
}

LabResources LabResources::Load(const std::filesystem::path& data_dir) {
  model::ModelFiles m = model::ModelFiles::Load(data_dir);
  return LabResources{std::move(m.anthropometrics),
                      std::move(m.backpack),
                      std::move(m.markers),
                      LoadLabConfig(data_dir / "sim/lab.toml"),
                      human::LoadHumanConfig(data_dir / "sim/human.toml"),
                      LoadArmInertias(data_dir / "robots/gen3.toml")};
}

namespace {
model::SystemModel PhysicsOf(const LabResources& r, const LabTrial& t) {
  model::SystemModel m{model::ComputeHumanSegments(r.anthropometrics, t.participant.height_m, t.participant.mass_kg),
                       std::nullopt, model::HumanComMode::kWholeBody};
  if (model::WearsBackpack(t.condition)) {
    m.backpack = r.backpack;
    for (auto& a : m.backpack->arms) a.neglect_last_segment = false;  // physics: every link
  }
  return m;
}
}  // namespace

VirtualLab::VirtualLab(const LabResources& resources, const LabTrial& trial)
    : resources_(resources),
      trial_(trial),
      physics_(PhysicsOf(resources, trial)),
      rng_(trial.seed),
      treadmill_(resources.config.treadmill, &rng_),
      mocap_(resources.markers, resources.backpack.in_trunk, resources.config.mocap, &rng_),
      plates_(resources.config.plates, &rng_) {
  kind_ = trial.body.value_or(resources.config.body.kinematic ? BodyKind::kKinematic : BodyKind::kDynamic);
  const bool dynamic = kind_ == BodyKind::kDynamic;
  for (auto& q : inputs_.q) q.setZero();
  for (int a = 0; a < physics_.num_arms(); ++a) {
    const model::ArmModel& m = physics_.backpack->arms[a];
    if (dynamic) {
      // One inertia set serves every mount (every backpack file mounts robots/gen3.toml).
      arms_.push_back(std::make_unique<Gen3Arm>(m, resources.arm_inertias, resources.config.arms, kDt));
    } else {
      arms_.push_back(std::make_unique<Gen3Arm>(m, resources.config.arms, kDt));
    }
    model::FullJoints home;
    for (int j = 0; j < model::kArmJoints; ++j) home[j] = m.home_rad[j];
    arms_.back()->Reset(home);
    inputs_.q[a] = arms_.back()->true_q();
  }
  if (dynamic) {
    human::DynamicBodySetup s;
    s.table = &resources.anthropometrics;
    s.human = resources.human;
    s.body = resources.config.body;
    s.traits = trial.participant;
    s.behaviour = trial.behaviour;
    s.task = trial.task;
    s.stance_only = trial.stance_only;
    s.backpack = physics_.backpack;
    s.seed = trial.seed;
    s.silenced = trial.silenced_noise;
    s.dt_s = kDt;
    for (int a = 0; a < num_arms(); ++a) s.initial_arm_load[a] = TrunkLoad(a);
    body_ = std::make_unique<human::DynamicBody>(s);
  } else {
    body_ = std::make_unique<VirtualBody>(physics_, resources.config.body, trial.participant, trial.behaviour,
                                          trial.task);
  }
  plate_period_us_ = static_cast<std::int64_t>(std::llround(1e6 / resources.config.plates.rate_hz));
}

ArmLoad VirtualLab::TrunkLoad(int a) const {
  const ArmMountLoad& l = arms_[a]->load();
  ArmLoad out;
  if (!l.valid) return out;
  const model::Pose base_in_trunk = resources_.backpack.in_trunk * physics_.backpack->arms[a].mount;
  const model::Mat3& r = base_in_trunk.linear();
  out.valid = true;
  out.mass_kg = l.mass_kg;
  out.com_m = base_in_trunk * l.com;
  out.inertia_kgm2 = r * l.inertia * r.transpose();
  out.relative_force_n = r * l.relative.force;
  out.relative_moment_nm = r * l.relative.moment + base_in_trunk.translation().cross(out.relative_force_n);
  return out;
}

void VirtualLab::Step() {
  treadmill_.Step(kDt);
  const BodyState& b = body_->state();
  const model::Pose backpack_world = b.trunk * resources_.backpack.in_trunk;
  for (std::size_t a = 0; a < arms_.size(); ++a) {
    // The base's acceleration from the trunk's motion: a_T + alpha x r + w x (w x r).
    const model::Vec3 r = (backpack_world * physics_.backpack->arms[a].mount).translation() - b.trunk.translation();
    const model::Vec3 acc = b.trunk_acceleration + b.trunk_angular_acceleration.cross(r) +
                            b.trunk_angular_velocity.cross(b.trunk_angular_velocity.cross(r));
    arms_[a]->Step(backpack_world, acc);
    inputs_.q[a] = arms_[a]->true_q();
    inputs_.arm_load[a] = TrunkLoad(static_cast<int>(a));
  }
  inputs_.belt_displacement_m = treadmill_.displacement_m();
  inputs_.belt_speed_mps = treadmill_.speed_mps();
  inputs_.belt_acceleration_mps2 = treadmill_.acceleration_mps2();
  body_->Step(kDt, inputs_);
  now_us_ += kDtUs;
  mocap_.Capture(now_us_, body_->state());
  if (now_us_ >= next_plate_us_) {
    next_plate_us_ = now_us_ + plate_period_us_;
    plate_sample_.utime_us = now_us_;
    plate_sample_.plates = plates_.Measure(body_->state());
    plate_ready_ = true;
    if (body_->LiftFromPlates()) {
      const double period_s = plate_period_us_ * 1e-6;
      for (int p = 0; p < kNumPlates; ++p) {
        const bool unloaded = plate_sample_.plates[p].force_n.z() < resources_.human.foot_lift_threshold_n;
        unloaded_s_[p] = unloaded ? unloaded_s_[p] + period_s : 0.0;
        // Two consecutive unloaded samples at least, whatever the debounce.
        if (unloaded_s_[p] > std::max(resources_.config.body.foot_lift_debounce_s, 1.5 * period_s)) {
          body_->LatchFootLift();
        }
      }
    }
  }
}

bool VirtualLab::PollPlates(PlateSample* out) {
  if (!plate_ready_) return false;
  *out = plate_sample_;
  plate_ready_ = false;
  return true;
}

}  // namespace slb::sim
