#include "lab/sim_trial.h"

#include <chrono>
#include <ctime>
#include <optional>
#include <cmath>
#include <thread>

#include "common/clock.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/realtime.h"
#include "lab/controller_step.h"
#include "lab/lab_step.h"
#include "lab/live_com_sup.h"
#include "lab/record.h"
#include "lab/stop_rules.h"
#include "lab/virtual_trial.h"
#include "model/model_files.h"

namespace slb::lab {

SimTrialExecutor::SimTrialExecutor(const SimTrialOptions& options)
    : options_(options),
      resources_(sim::LabResources::Load(options.data_dir.empty() ? DataDir() : options.data_dir)),
      controller_config_(control::ControllerConfig::Load(options.data_dir.empty() ? DataDir() : options.data_dir)) {
  if (!options.mpc_config_file.empty()) controller_config_.mpc = mpc::LoadMpcConfig(options.mpc_config_file);
  OverrideHorizon(options.horizon, &controller_config_.mpc);
  if (options.num_arms >= 0 || !options.backpack_file.empty()) {
    if (options.num_arms >= 0 && (options.num_arms < 1 || options.num_arms > model::kMaxArms)) {
      throw Error("arms: expected 1 to 4");
    }
    const auto dir = options.data_dir.empty() ? DataDir() : options.data_dir;
    const auto file =
        options.backpack_file.empty() ? std::filesystem::path(model::kBackpackFile) : options.backpack_file;
    resources_.backpack = model::LoadBackpack(dir / file, options.num_arms);
  }
}

sim::ParticipantTraits SimTrialExecutor::TraitsOf(const store::Participant& participant) const {
  return VirtualTraits(resources_, participant.id, participant.height_m, participant.mass_kg, options_.seed);
}

TrialOutcome SimTrialExecutor::Run(const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
                                   store::Database* database, store::Recorder* recorder,
                                   const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) {
  return RunTrial(plan, participant, trial_id, database, recorder, live, abort, nullptr, false, {});
}

TrialOutcome SimTrialExecutor::RunUnrecorded(const TrialPlan& plan, const store::Participant& participant,
                                             SimTrialStats* stats, bool keep_timings, const StepObserver& observe) {
  return RunTrial(plan, participant, 0, nullptr, nullptr, {}, nullptr, stats, keep_timings, observe);
}

namespace {

// One trial in process: set up (the participant's lab step, in Comp the controller for them, the
// marker ids), then every simulated millisecond the lab step, in Comp the controller step, the
// arms' commands, the recording, the live line and the stop rules; then the stats.
class SimTrialRun {
 public:
  SimTrialRun(const sim::LabResources& res, const control::ControllerConfig& config, const sim::LabTrial& trial,
              const TrialPlan& plan, const store::Participant& participant, std::int64_t trial_id,
              store::Database* database, store::Recorder* recorder, SimTrialStats* stats, bool keep_timings)
      : res_(res), plan_(plan), trial_id_(trial_id), recorder_(recorder), stats_(stats), keep_timings_(keep_timings),
        comp_(model::ControllerOn(plan.condition)), timed_(stats != nullptr && keep_timings && comp_),
        step_(res, trial),
        controller_model_(model::PaperModel(res.anthropometrics, participant.height_m, participant.mass_kg, res.backpack)),
        marker_ids_(static_cast<std::size_t>(res.markers.size()), 0),
        // Recorded samples are on the session clock: the trial's start there plus the lab's time.
        origin_(plan.clock_origin_us),
        com_sup_(res.anthropometrics, participant.height_m, participant.mass_kg,
                 model::WearsBackpack(plan.condition) ? std::optional<model::BackpackModel>(res.backpack) : std::nullopt,
                 res.markers, res.backpack.in_trunk) {
    if (comp_) controller_.Setup(controller_model_, res.markers, config);
    if (database != nullptr) {
      for (int i = 0; i < res.markers.size(); ++i) marker_ids_[i] = database->MarkerId(res.markers.markers[i].name);
    }
    if (timed_) {
      const std::size_t n = static_cast<std::size_t>(plan.max_duration_s * 1000) + 16;
      stats->step_us.reserve(n);
      stats->step_cpu_us.reserve(n);
      stats->qp_us.reserve(n);
      stats->iterations.reserve(n);
    }
  }

  /// Until a stop rule fires (or the observer stops it), paced at real time when asked.
  TrialOutcome Run(bool real_time, const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort,
                   const StepObserver& observe) {
    TrialOutcome outcome;
    pace_.emplace(std::chrono::microseconds(1000));  // its deadlines count from the belt's start
    step_.CommandBelt(plan_.treadmill_speed_mps);
    for (;;) {
      const LabTick& tick = step_.Step();
      const control::ControllerOutput* out = nullptr;
      if (comp_) {
        out = &StepController(tick);
        if (observe && !observe(controller_, tick.now_us)) {
          outcome.reason = model::StopReason::kOperatorAbort;
          break;
        }
      }
      CommandArms(tick, out);
      if (recorder_ != nullptr) Record(tick, out);
      Live(tick, live);
      const std::optional<model::StopReason> stop =
          StopNow(plan_, StopSignals{tick.now_us, tick.foot_lifted, tick.button_released, abort != nullptr && abort->load()});
      if (stop) {
        outcome.reason = *stop;
        break;
      }
      if (real_time) pace_->Wait();
    }
    step_.Finish();
    outcome.duration_s = step_.lab().now_us() * 1e-6;
    if (stats_ != nullptr) Stats();
    return outcome;
  }

 private:
  // The controller on this tick's feedback, its timings kept.
  const control::ControllerOutput& StepController(const LabTick& tick) {
    in_.now_us = tick.now_us;
    in_.mocap = tick.new_frame ? &tick.frame : nullptr;
    for (int a = 0; a < step_.num_arms(); ++a) in_.arms[a] = control::ArmFeedbackIn{tick.now_us, tick.arms[a].q, tick.arms[a].qd};
    const double cpu0 = timed_ ? ThreadCpuUs() : 0.0;
    const control::ControllerOutput& out = controller_.Step(in_);
    const double cpu_us = timed_ ? ThreadCpuUs() - cpu0 : 0.0;
    const control::ControllerStatus& st = out.status;
    if (stats_ != nullptr) {
      if (keep_timings_) {
        stats_->step_us.push_back(static_cast<float>(st.step_us));
        stats_->step_cpu_us.push_back(static_cast<float>(cpu_us));
        stats_->qp_us.push_back(static_cast<float>(st.qp_us));
        stats_->iterations.push_back(st.iterations);
      }
      stats_->max_kkt_residual = std::max(stats_->max_kkt_residual, st.kkt_residual);
    }
    active_ = !controller_.holding();
    return out;
  }

  // Comp: the controller's commands; otherwise the home posture held. Each arm's command recorded.
  void CommandArms(const LabTick& tick, const control::ControllerOutput* out) {
    for (int a = 0; a < step_.num_arms(); ++a) {
      drivers::ArmCommand cmd;
      if (comp_) {
        cmd = controller_.Command(a, tick.now_us);
        step_.Command(a, cmd);
      } else {
        step_.HoldHome(a);
        cmd.q.setZero();
        const model::ArmModel& m = res_.backpack.arms[static_cast<std::size_t>(a)];
        for (int j = 0; j < model::kArmJoints; ++j) cmd.q[j] = m.home_rad[j];
      }
      if (recorder_ != nullptr) {
        recorder_->Push(ArmStatusSample(trial_id_, origin_ + tick.now_us, a, tick.arms[a]));
        health_.Count(LiveStream::kArmStatus);
        health_.Arm(a, 2);  // the simulated driver is active during the trial (arm_status_t.state 2)
        health_.Count(LiveStream::kArmCommands);
        const bool qp_failed = out != nullptr && (out->status.flags & control::kStatusQpFailed);
        recorder_->Push(ArmCommandSample(trial_id_, origin_ + tick.now_us, a, cmd,
                                         CommandFlagsOf(step_.limiter_flags(a), qp_failed)));
      }
    }
  }

  // The devices' samples of this tick, as the real lab records them.
  void Record(const LabTick& tick, const control::ControllerOutput* out) {
    const std::int64_t now = origin_ + tick.now_us;
    if (out != nullptr) {
      recorder_->Push(ControllerSample(trial_id_, now, out->status, static_cast<int>(pace_->overruns())));
      health_.Count(LiveStream::kController);
    }
    if (tick.new_frame) {
      RecordMocap(trial_id_, origin_ + tick.frame.utime_us, tick.frame.utime_us / 10000, tick.frame, marker_ids_, recorder_);
      health_.Frame(tick.frame);
    }
    if (tick.new_plates) {
      double fz = 0;
      for (int p = 0; p < sim::kNumPlates; ++p) fz += tick.plates[p].force_n.z();
      health_.Plates(fz);
      for (int p = 0; p < sim::kNumPlates; ++p) {
        recorder_->Push(PlateSample(trial_id_, origin_ + tick.plates_utime_us, p, tick.plates[p]));
      }
      recorder_->Push(store::TreadmillSample{trial_id_, now, tick.belt_commanded_mps, tick.belt_measured_mps});
      recorder_->Push(store::ButtonSample{trial_id_, now, tick.button_pressed});
      health_.Count(LiveStream::kPlates, sim::kNumPlates);
      health_.Count(LiveStream::kBelt);
      health_.Count(LiveStream::kButton);
    }
  }

  // The physics' CoM-SUP for the stats (the simulator's true CoM to the hips' midpoint); the live
  // line at 10 Hz of the trial clock, with the CoM-SUP every executor shows (live_com_sup.h).
  void Live(const LabTick& tick, const std::function<void(const LiveStatus&)>& live) {
    const sim::BodyState& body = step_.lab().body();
    com_sup_sum_ += (model::Horizontal(body.com) - model::Horizontal(body.trunk.translation())).norm();
    if (!live) return;
    if (tick.new_frame) com_sup_.Frame(tick.frame);
    if (tick.now_us % 100000 != 0) return;
    for (int a = 0; a < step_.num_arms(); ++a) com_sup_.Arm(a, tick.arms[a].q);
    LiveStatus status{tick.now_us * 1e-6, tick.belt_measured_mps, step_.lab().button_pressed(), com_sup_.Value(),
                      LiveControllerState(plan_.condition, active_)};
    status.nominal_hz = NominalRates(plan_.condition, sim::kNumPlates, step_.num_arms());
    status.num_arms = step_.num_arms();
    health_.Fill(tick.now_us, &status);
    live(status);
  }

  void Stats() {
    stats_->steps = step_.lab().now_us() / sim::VirtualLab::kDtUs;
    stats_->overruns = pace_->overruns();
    stats_->holds = controller_.counts().holds;
    stats_->qp_failures = controller_.counts().qp_failed;
    stats_->mean_com_sup_true_m = com_sup_sum_ / static_cast<double>(std::max<std::int64_t>(1, stats_->steps));
  }

  const sim::LabResources& res_;
  const TrialPlan& plan_;
  const std::int64_t trial_id_;
  store::Recorder* recorder_;
  SimTrialStats* stats_;
  const bool keep_timings_, comp_, timed_;
  LabStep step_;
  const model::SystemModel controller_model_;  // the controller's model of the participant: outlives it
  ControllerStep controller_;
  std::vector<std::int64_t> marker_ids_;
  const std::int64_t origin_;
  std::optional<DeadlineLoop> pace_;
  control::ControllerInputs in_;
  bool active_{true};  // Comp: the controller's last step drove the arms
  LiveComSup com_sup_;
  HealthMeter health_;
  double com_sup_sum_{0};
};

}  // namespace

TrialOutcome SimTrialExecutor::RunTrial(const TrialPlan& plan, const store::Participant& participant,
                                        std::int64_t trial_id, store::Database* database, store::Recorder* recorder,
                                        const std::function<void(const LiveStatus&)>& live,
                                        const std::atomic<bool>* abort, SimTrialStats* stats, bool keep_timings,
                                        const StepObserver& observe) {
  // The participant and this trial's variation, deterministic for (id, seed, trial index).
  const sim::LabTrial lab_trial = VirtualTrial(resources_, plan.task, plan.condition, participant.id,
                                               participant.height_m, participant.mass_kg, options_.seed, plan.index);
  try {
    SimTrialRun run(resources_, controller_config_, lab_trial, plan, participant, trial_id, database, recorder, stats,
                    keep_timings);
    return run.Run(options_.real_time, live, abort, observe);
  } catch (const std::exception& e) {
    TrialOutcome outcome;
    outcome.reason = model::StopReason::kFault;
    outcome.detail = e.what();
    return outcome;
  }
}

}  // namespace slb::lab
