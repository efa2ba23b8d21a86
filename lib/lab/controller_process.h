// The 1 kHz balance controller as a process (slb-controller) over LCM: the controller step
// (controller_step.h) on an absolute-deadline loop, with real-time priority and memory locking
// when permitted (a warning when not) and overruns counted. Subscribes motion capture and arm
// status, publishes arm commands and its status every step; the controller holds the arms when
// motion capture or arm status goes stale (its watchdogs).
// In session mode it serves `slb session run --lab lcm`: idle until the runner's trial_start
// (lib/comm/trial_wire.h); in a Comp trial it sets itself up for that participant and drives the
// arms until that trial's trial_end; in HOnly and NoComp it stays idle (the drivers hold the arms).
// Every trial_start re-arms it, whatever index the trial has (a second participant's trial 0, a redo).
// Safety (issue 9): it takes only the running trial's runner messages (comm/bus_trust.h) and holds
// the arms, faulting the trial with the reason, when the runner gives no valid sign of life for
// comm::kRunnerSilenceUs, when feedback is implausible (comm/plausible.h: joints outside their
// limits + margin, markers outside the lab, time stamps more than 1 s off) and before publishing
// any command of its own outside the joint limits. With the lab's arms the hold is explicit (hold
// commands for 0.5 s; after that the lab's drivers brake on stale commands anyway).
//
// The loop (ros2_control's controller manager is the model: controller_manager's ros2_control_node
// loops read -> update -> write over hardware interfaces that hide the backend): every 1 ms it
// reads the bus (motion capture, the runner's events) and the arms, updates the controller step on
// that feedback, and writes the commands (or the hold) to the arms; the arms are one interface,
// ArmsIo (controller_process.cc), with no backend branch in the loop. Its two implementations:
// - sim (default): the lab's arms over LCM: arm status in, arm commands out.
// - kortex: the process drives the arms itself through KortexGen3Driver (lib/gen3/kortex_lab.h;
//   addresses, wire settings and the driver's feedback budget from the lab config, credentials
//   from the file it names). The drivers are configured and activated before the loop starts and
//   deactivated (after braking to rest) when it ends; every cycle reads each arm's answer, steps the
//   controller on that feedback and writes each arm's command: one Refresh per arm per 1 ms. The
//   process publishes what the lab publishes for simulated arms, SLB_ARM_STATUS (the drivers'
//   fresh feedback, while a trial wears the backpack), as well as SLB_ARM_COMMAND in Comp. Outside
//   Comp the drivers hold the arms: NoComp at the home posture, otherwise (HOnly, between trials)
//   the limiter's braking hold. A driver's latched fault (no feedback for its budget, a fault
//   bank, IN_FAULT) holds the arms and is published as a "fault" trial event naming the arm's
//   address, which ends the trial as a fault; every later trial is refused the same way (the fault
//   is never cleared automatically: restart the process once its cause is cleared).
// The process's steps (RunControllerProcess): set up (models, bus, arms), enter real time (stop
// handlers, SCHED_FIFO or a warning), the loop, the arms stopped, the summary (controller_summary.h).
#pragma once

#include <filesystem>
#include <string>

#include "comm/bus_options.h"
#include "lab/controller_summary.h"

namespace slb::lab {

struct ControllerProcessOptions {
  comm::BusOptions bus;            // --lcm-url, the lab key, the test clock skew (comm/bus_options.h)
  std::filesystem::path data_dir;  // empty: slb::DataDir()
  double duration_s{10};           // 0 = until SIGINT/SIGTERM
  double height_m{1.74}, mass_kg{73.7};  // the participant (one-trial mode)
  int horizon{0};                  // MPC stages; 0 = data/mpc.toml's
  int rt_priority{80};             // SCHED_FIFO priority when permitted
  bool session{false};
  ArmBackend arm_backend{ArmBackend::kSim};
  std::filesystem::path lab_config;  // kortex: empty = gen3::DefaultKortexLabConfig(data_dir)
};

/// Runs until done or a stop signal; returns the run's summary.
ControllerProcessSummary RunControllerProcess(const ControllerProcessOptions& options);

}  // namespace slb::lab
