// Synthetic trials written through the store API, whose metrics are known in closed form: a
// participant standing on straight vertical legs with the trunk tilted by a constant angle about
// world y (a frontal bow), hips at hip_mid +/- half the hip width along y, the backpack markers
// where the backpack frame puts them, plates with a constant load, arms at constant (or linearly
// moving) joints at 1 kHz. Used by the metrics and report tests.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/marker_set.h"
#include "model/study.h"
#include "model/types.h"
#include "store/database.h"

namespace slb::testing {

struct PlateLoad {
  model::Vec3 origin{model::Vec3::Zero()};
  model::Vec3 force_n{0.0, 0.0, 400.0};   // on the plate
  model::Vec2 cop_offset{model::Vec2::Zero()};  // CoP - origin, m (moments chosen to give it)
};

struct SyntheticTrial {
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  int repetition{1};
  int attempt{1};
  int frames{200};
  double fs_hz{100.0};
  std::int64_t start_utime{1'000'000};
  std::optional<std::int64_t> stored_start_utime;     // trials.start_utime if not start_utime
  double tilt_rad{0.0};                               // trunk rotation about world y
  model::Vec3 hip_mid{0.0, 0.0, 0.92};
  double hip_width_m{0.33};
  std::function<double(double)> shift_x;              // whole body moved along x by shift_x(t), m
  std::set<std::pair<std::string, int>> occluded;     // (marker name, frame index)
  std::set<int> lost_frames;                          // frames (and their plate samples) never stored; the duration stays frames / fs_hz
  std::vector<PlateLoad> plates{PlateLoad{{0.0, 0.1, 0.0}}, PlateLoad{{0.0, -0.1, 0.0}}};
  std::function<model::Vec2(int)> grf_of_frame;       // optional extra horizontal force on plate 0
  bool arm_samples{true};                             // write arm_status when a backpack is worn
  std::array<model::FullJoints, 2> q0{model::FullJoints::Zero(), model::FullJoints::Zero()};
  std::array<model::FullJoints, 2> qdot{model::FullJoints::Zero(), model::FullJoints::Zero()};  // rad/s
  std::int64_t arm_offset_us{500};                    // arm clock offset from the mocap clock
  bool with_backpack{false};                          // write arm samples (NoComp / Comp)
};

/// Writes one completed trial to `db` for `session_id` and returns its id.
std::int64_t WriteTrial(store::Database* db, std::int64_t session_id, int idx, const SyntheticTrial& trial,
                        const model::MarkerSet& set, const model::BackpackModel& backpack);

/// The trunk pose of a synthetic trial at time t.
model::Pose TrunkPose(const SyntheticTrial& trial, double t_s);

/// Adds a participant and a session; returns the session id.
std::int64_t AddParticipantSession(store::Database* db, const std::string& id, double height_m, double mass_kg);

/// The model's horizontal CoM - SUP distance for the pose of `trial` at t = 0, evaluated directly
/// from that pose (model::ComputeSystem, trunk-and-legs human; backpack and arms at q0 when
/// trial.with_backpack), i.e. without markers, filtering or the trunk fit of the analysis.
double ModelComSup(const model::AnthropometricTable& table, const model::BackpackModel& backpack, double height_m,
                   double mass_kg, const SyntheticTrial& trial);

/// The tilt in [0, 1] rad for which ModelComSup equals `distance_m`, on the branch where the
/// distance grows with the tilt (bisection to 1e-15 rad). Throws when no tilt reaches it.
double TiltForModelComSup(const model::AnthropometricTable& table, const model::BackpackModel& backpack,
                          double height_m, double mass_kg, SyntheticTrial trial, double distance_m);

/// The closed-form horizontal HCoM - SUP distance of the trunk-and-legs model (no backpack):
/// m_trunk f_trunk L_trunk |sin(tilt)| / (m_trunk + 2 m_leg).
double ClosedFormComSup(double height_m, double mass_kg, double tilt_rad);

}  // namespace slb::testing
