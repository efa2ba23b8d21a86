// LCM channels of the lab (readable with lcm-spy / lcm-logger; types in protocols/lcm/*.lcm).
//
// | channel                | type                  | from            | rate        |
// | SLB_MOCAP              | mocap_frame_t         | lab (Vicon)     | 100 Hz      |
// | SLB_FORCE_PLATE        | force_plate_t         | lab             | 100 Hz/plate|
// | SLB_TREADMILL_STATUS   | treadmill_t           | lab             | 100 Hz      |
// | SLB_TREADMILL_COMMAND  | treadmill_t           | session runner  | on change   |
// | SLB_BUTTON             | button_t              | lab             | 100 Hz      |
// | SLB_ARM_STATUS         | arm_status_t          | arm drivers     | 1 kHz/arm   |
// | SLB_ARM_COMMAND        | arm_command_t         | controller      | 1 kHz/arm   |
// | SLB_CONTROLLER_STATUS  | controller_status_t   | controller      | 1 kHz       |
// | SLB_TRIAL_EVENT        | trial_event_t         | runner, lab, controller | on event; runner_alive 50 Hz in a trial, lab_idle and controller_idle 1 Hz between trials |
// | SLB_CLOCK              | clock_sync_t          | lab, controller (ask); runner (answers) | 10 Hz per process |
// Force-plate messages carry the force the body exerts on the plate and its moment about the
// plate origin (world frame, z up; F_z < 0 when standing), as the database stores them.
// Trial events and the trial_start detail: lib/comm/trial_wire.h.
#pragma once

namespace slb::comm {

inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";
inline constexpr const char* kMocapChannel = "SLB_MOCAP";
inline constexpr const char* kForcePlateChannel = "SLB_FORCE_PLATE";
inline constexpr const char* kTreadmillStatusChannel = "SLB_TREADMILL_STATUS";
inline constexpr const char* kTreadmillCommandChannel = "SLB_TREADMILL_COMMAND";
inline constexpr const char* kButtonChannel = "SLB_BUTTON";
inline constexpr const char* kArmStatusChannel = "SLB_ARM_STATUS";
inline constexpr const char* kArmCommandChannel = "SLB_ARM_COMMAND";
inline constexpr const char* kControllerStatusChannel = "SLB_CONTROLLER_STATUS";
inline constexpr const char* kTrialEventChannel = "SLB_TRIAL_EVENT";
inline constexpr const char* kClockChannel = "SLB_CLOCK";

// The streams' nominal rates (the table above, the one place they are defined), in messages per
// second, per plate or per arm where the table says so: what a trial's completeness expects of each
// (lib/lab/stream_tally.h) and what the experimenter's screen colours a stream red below.
inline constexpr double kMocapRateHz = 100.0;
inline constexpr double kForcePlateRateHz = 100.0;  // per plate
inline constexpr double kTreadmillStatusRateHz = 100.0;
inline constexpr double kButtonRateHz = 100.0;
inline constexpr double kArmStatusRateHz = 1000.0;   // per arm
inline constexpr double kArmCommandRateHz = 1000.0;  // per arm
inline constexpr double kControllerStatusRateHz = 1000.0;

}  // namespace slb::comm
