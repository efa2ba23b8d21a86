#include "tests/analysis_metrics/synthetic_study.h"

#include <cmath>
#include <stdexcept>

#include "model/system_model.h"

#include "store/sample_io.h"

namespace slb::testing {

model::Pose TrunkPose(const SyntheticTrial& trial, double t_s) {
  model::Pose pose = model::Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(trial.tilt_rad, model::Vec3::UnitY()).toRotationMatrix();
  pose.translation() = trial.hip_mid + model::Vec3(trial.shift_x ? trial.shift_x(t_s) : 0.0, 0.0, 0.0);
  return pose;
}

std::int64_t AddParticipantSession(store::Database* db, const std::string& id, double height_m, double mass_kg) {
  db->AddParticipant({id, height_m, mass_kg, std::nullopt, std::nullopt, ""});
  return db->CreateSession({id, "balance_study", "", "test", "virtual", std::nullopt});
}

std::int64_t WriteTrial(store::Database* db, std::int64_t session_id, int idx, const SyntheticTrial& trial,
                        const model::MarkerSet& set, const model::BackpackModel& backpack) {
  store::TrialSpec spec;
  spec.session_id = session_id;
  spec.idx = idx;
  spec.task = trial.task;
  spec.condition = trial.condition;
  spec.repetition = trial.repetition;
  spec.attempt = trial.attempt;
  spec.start_utime = trial.stored_start_utime.value_or(trial.start_utime);
  const std::int64_t id = db->StartTrial(spec);
  std::vector<std::int64_t> marker_ids;
  for (const auto& m : set.markers) marker_ids.push_back(db->MarkerId(m.name));
  {
    std::vector<store::AnySample> samples;
    auto insert = [&samples](const store::AnySample& s) { samples.push_back(s); };
    const auto period_us = static_cast<std::int64_t>(std::llround(1e6 / trial.fs_hz));
    for (int f = 0; f < trial.frames; ++f) {
      if (trial.lost_frames.count(f)) continue;
      const std::int64_t utime = trial.start_utime + f * period_us;
      const double t = 1e-6 * static_cast<double>(utime - trial.start_utime);
      const model::Pose trunk = TrunkPose(trial, t);
      const model::Pose bp = trunk * backpack.in_trunk;
      for (int i = 0; i < set.size(); ++i) {
        const auto& spec_i = set.markers[i];
        model::Vec3 p = model::Vec3::Zero();
        if (i == set.hip_left) p = trunk.translation() + model::Vec3(0.0, 0.5 * trial.hip_width_m, 0.0);
        else if (i == set.hip_right) p = trunk.translation() - model::Vec3(0.0, 0.5 * trial.hip_width_m, 0.0);
        else if (spec_i.role == model::MarkerRole::kBackpack) p = bp * spec_i.in_backpack;
        else p = model::Vec3(0.1 * i, 0.0, 0.05);  // feet and finger: not used by the metrics
        store::MocapSample m{id, utime, f, marker_ids[i], {p.x(), p.y(), p.z()}, false};
        if (trial.occluded.count({spec_i.name, f})) m.occluded = true;
        insert(m);
      }
      for (std::size_t k = 0; k < trial.plates.size(); ++k) {
        const PlateLoad& load = trial.plates[k];
        model::Vec3 force = load.force_n;
        if (k == 0 && trial.grf_of_frame) force.head<2>() += trial.grf_of_frame(f);
        // CoP = O + (-My/Fz, Mx/Fz)  =>  Mx = dy Fz, My = -dx Fz (horizontal force at the surface).
        const model::Vec3 moment(load.cop_offset.y() * force.z(), -load.cop_offset.x() * force.z(), 0.0);
        insert(store::ForcePlateSample{id, utime, static_cast<int>(k), {force.x(), force.y(), force.z()},
                                              {moment.x(), moment.y(), moment.z()},
                                              {load.origin.x(), load.origin.y(), load.origin.z()}});
      }
    }
    if (trial.with_backpack && trial.arm_samples) {
      const std::int64_t end = trial.start_utime + trial.frames * period_us;
      for (std::int64_t utime = trial.start_utime - 5000 + trial.arm_offset_us; utime < end + 5000; utime += 1000) {
        const double t = 1e-6 * static_cast<double>(utime - trial.start_utime);
        for (int a = 0; a < 2; ++a) {
          store::ArmStatusSample s;
          s.trial_id = id;
          s.utime = utime;
          s.arm = a;
          const model::FullJoints q = trial.q0[a] + trial.qdot[a] * t;
          for (int j = 0; j < 7; ++j) s.q_rad[j] = q(j);
          insert(s);
        }
      }
    }
    store::InsertSamples(db, samples);  // one transaction
  }
  db->FinishTrial(id, model::TrialStatus::kCompleted, model::StopReason::kTimeout, trial.frames / trial.fs_hz);
  return id;
}

double ModelComSup(const model::AnthropometricTable& table, const model::BackpackModel& backpack, double height_m,
                   double mass_kg, const SyntheticTrial& trial) {
  model::SystemModel system;
  system.human = model::ComputeHumanSegments(table, height_m, mass_kg);
  if (trial.with_backpack) system.backpack = backpack;
  system.mode = model::HumanComMode::kTrunkAndLegs;
  const model::Pose trunk = TrunkPose(trial, 0.0);
  const model::Vec3 half(0.0, 0.5 * trial.hip_width_m, 0.0);
  const model::Vec3 hip_left = trunk.translation() + half, hip_right = trunk.translation() - half;
  std::array<model::FullJoints, model::kMaxArms> q;
  for (auto& qa : q) qa.setZero();
  q[0] = trial.q0[0];
  q[1] = trial.q0[1];
  model::SystemData data;
  model::ComputeSystem(system, hip_left, hip_right, trunk, q, &data);
  const model::Vec3 sup = 0.5 * (hip_left + hip_right);
  return std::hypot(data.com.x() - sup.x(), data.com.y() - sup.y());
}

double TiltForModelComSup(const model::AnthropometricTable& table, const model::BackpackModel& backpack,
                          double height_m, double mass_kg, SyntheticTrial trial, double distance_m) {
  auto d = [&](double tilt) {
    trial.tilt_rad = tilt;
    return ModelComSup(table, backpack, height_m, mass_kg, trial);
  };
  constexpr int kSteps = 1000;  // grid of 1 mrad on [0, 1] rad
  int k_min = 0;
  for (int k = 1; k <= kSteps; ++k) {
    if (d(k * 1e-3) < d(k_min * 1e-3)) k_min = k;
  }
  for (int k = k_min + 1; k <= kSteps; ++k) {
    if (d(k * 1e-3) < distance_m) continue;
    double lo = (k - 1) * 1e-3, hi = k * 1e-3;
    while (hi - lo > 1e-15) {
      const double mid = 0.5 * (lo + hi);
      (d(mid) < distance_m ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  throw std::runtime_error("no tilt in [0, 1] rad gives a CoM-SUP distance of " + std::to_string(distance_m));
}

double ClosedFormComSup(double height_m, double mass_kg, double tilt_rad) {
  // FACTS.md section 2 (Winter): trunk 0.497 of the mass, CoM at 0.50 of its length from the hips,
  // length (0.818 - 0.530) of the height; each leg 0.161 of the mass. Body mass cancels.
  (void)mass_kg;
  const double trunk_length = (0.818 - 0.530) * height_m;
  return 0.497 * 0.50 * trunk_length * std::abs(std::sin(tilt_rad)) / (0.497 + 2.0 * 0.161);
}

}  // namespace slb::testing
