// One trial in the virtual lab, on a simulated clock of 1 ms steps: the participant's body (the
// "dynamic" model by default, body_model.h), the treadmill, the button, motion capture (100 Hz),
// the force plates (100 Hz) and the Gen3 arms (1 kHz, with their inverse dynamics). Each step:
// the belt moves; each arm's servo steps with its base accelerating with the trunk, and its load
// (frozen links + the wrench of its motion) goes to the body; the body steps; the devices sample
// it. A foot is lifted, for the dynamic body, when its plate reads less than
// human.toml foot_lift_threshold for lab.toml foot_lift_debounce (what a lab senses). The lab does not decide when a trial stops or what the arms do: the protocol runner
// reads the devices and commands the treadmill, and the arms take their commands from whoever
// drives them (the hold posture in NoComp, the controller in Comp).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "model/anthropometrics.h"
#include "model/marker_set.h"
#include "sim/arm_dynamics.h"
#include "sim/body.h"
#include "sim/human/human_config.h"
#include "sim/force_plates.h"
#include "sim/gen3_arm.h"
#include "sim/mocap.h"
#include "sim/treadmill.h"

namespace slb::sim {

/// What every trial of a study shares: tables and models read once.
struct LabResources {
  model::AnthropometricTable anthropometrics;
  model::BackpackModel backpack;  // as worn in NoComp and Comp
  model::MarkerSet markers;
  LabConfig config;
  human::HumanConfig human;   // the dynamic participant's parameters
  ArmInertias arm_inertias;   // of every mounted arm (one robot model: robots/gen3.toml)

  /// Reads the default files under `data_dir` (model::ModelFiles, sim/lab.toml, sim/human.toml,
  /// robots/gen3.toml).
  static LabResources Load(const std::filesystem::path& data_dir);
};

struct LabTrial {
  LabTrial() = default;
  /// The trial as the protocol's virtual trial builds it (the body and stance_only at defaults).
  LabTrial(model::Task t, model::Condition c, const ParticipantTraits& p, const TrialBehaviour& b, std::uint64_t s)
      : task(t), condition(c), participant(p), behaviour(b), seed(s) {}

  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  ParticipantTraits participant;
  TrialBehaviour behaviour;
  std::uint64_t seed{1};  // device noise and occlusions (and, mixed, the body's noise)
  std::optional<BodyKind> body;  // the participant's model; unset: lab.toml [body] model
  bool stance_only{false};       // quiet stance: no button, no bow (the task's feet)
  unsigned silenced_noise{0};    // dynamic body: human::NoiseSource bits whose realisation is zero (tests)
};

struct PlateSample {
  std::int64_t utime_us{0};
  std::array<model::PlateReading, kNumPlates> plates;
};

class VirtualLab {
 public:
  static constexpr double kDt = 1e-3;
  static constexpr std::int64_t kDtUs = 1000;

  VirtualLab(const LabResources& resources, const LabTrial& trial);
  VirtualLab(const VirtualLab&) = delete;
  VirtualLab& operator=(const VirtualLab&) = delete;

  /// Advances the whole lab by 1 ms.
  void Step();

  std::int64_t now_us() const { return now_us_; }
  const LabTrial& trial() const { return trial_; }
  int num_arms() const { return static_cast<int>(arms_.size()); }
  Treadmill& treadmill() { return treadmill_; }
  Gen3Arm& arm(int i) { return *arms_[i]; }
  const BodyState& body() const { return body_->state(); }
  const BodyModel& body_model() const { return *body_; }
  BodyKind body_kind() const { return kind_; }
  const model::SystemModel& physics() const { return physics_; }
  const model::MarkerSet& markers() const { return resources_.markers; }
  bool button_pressed() const { return body_->state().button_pressed && !body_->state().button_released; }
  /// Backpack (marker cluster) frame in the trunk, as the markers are placed.
  const model::Pose& cluster_in_trunk() const { return resources_.backpack.in_trunk; }

  /// Delivered motion-capture frame, if one arrived by now.
  bool PollMocap(model::MarkerFrame* out) { return mocap_.Poll(now_us_, out); }
  /// Force-plate sample, if one was taken in the last step (100 Hz).
  bool PollPlates(PlateSample* out);
  /// The measured belt speed (encoder with noise).
  double MeasuredBeltSpeed() { return treadmill_.MeasuredSpeed(); }

 private:
  const LabResources& resources_;
  LabTrial trial_;
  model::SystemModel physics_;
  Rng rng_;
  Treadmill treadmill_;
  BodyKind kind_{BodyKind::kDynamic};
  std::unique_ptr<BodyModel> body_;
  Mocap mocap_;
  ForcePlates plates_;
  std::vector<std::unique_ptr<Gen3Arm>> arms_;
  BodyInputs inputs_;
  std::int64_t now_us_{0};
  std::int64_t plate_period_us_, next_plate_us_{0};
  bool plate_ready_{false};
  PlateSample plate_sample_;
  std::array<double, kNumPlates> unloaded_s_{};
  ArmLoad TrunkLoad(int arm) const;
};

}  // namespace slb::sim
