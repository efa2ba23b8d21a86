// `slb gen3`: the bring-up commands for a real Kinova Gen3 (lib/gen3/BRINGUP.md), in the order a
// lab runs them: probe (read-only, gen3::RunGen3Probe), hold (low-level servoing, no motion,
// gen3::RunGen3Hold), jog (one joint, a small smooth move, gen3::RunGen3Jog). Credentials come from
// the lab config's credentials file, never from here. This file parses, prints, and reads the
// keyboard for the jog's stop.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command.h"
#include "common/data_file.h"
#include "common/error.h"
#include "common/options.h"
#include "common/realtime.h"
#include "gen3/gen3_bringup.h"
#include "gen3/gen3_hold.h"
#include "gen3/gen3_jog.h"
#include "gen3/gen3_probe.h"
#include "gen3/kortex/angles.h"
#include "gen3/kortex_lab.h"

namespace slb::cli {
namespace {

/// The options every `slb gen3` command takes.
struct Gen3ArmArgs {
  std::string address, lab_file;
  std::optional<int> tcp_port, udp_port;
  bool json{false}, realtime{false};
};

void AddGen3ArmOptions(Options* o, Gen3ArmArgs* a, const std::string& json_help) {
  o->Value("address", &a->address, "IP", "the arm's IPv4 address").Required()
      .Value("tcp-port", &a->tcp_port, "PORT", "TCP port (default: the lab config's, 10000)").Range(1, 65535)
      .Value("udp-port", &a->udp_port, "PORT", "UDP port (default: the lab config's, 10001)").Range(1, 65535)
      .Flag("json", &a->json, json_help)
      .Flag("realtime", &a->realtime,
            "run the 1 kHz loop under SCHED_FIFO 80 with mlockall, as slb-controller does; refused (not permitted): "
            "an error")
      .Value("lab-config", &a->lab_file, "FILE",
             "lab config with the wire settings and the credentials file (default: $SLB_LAB_CONFIG, else "
             "data/lab/gen3_arms.toml)");
}

/// The arm from the lab config (printing its credentials warning); --realtime taken (SCHED_FIFO 80
/// and mlockall, as slb-controller) or refused with an slb::Error naming what was not permitted.
gen3::BringupArm Gen3ArmFromArgs(const Gen3ArmArgs& a) {
  std::string warning;
  const gen3::BringupArm arm = gen3::BringupArmFromLab(
      a.lab_file.empty() ? gen3::DefaultKortexLabConfig(DataDir()) : std::filesystem::path(a.lab_file), a.address,
      a.tcp_port, a.udp_port, &warning);
  if (!warning.empty()) std::fprintf(stderr, "warning: %s\n", warning.c_str());
  if (a.realtime) {
    const std::string refused = TryRealtime(80);
    if (!refused.empty()) throw Error("--realtime: " + refused + " (run as root, or grant rtprio and memlock)");
  }
  return arm;
}

/// The driver's figures, as every `slb gen3` command prints them.
nlohmann::json LinkJson(const gen3::LinkReport& r) {
  return {{"frames_sent", r.frames_sent},
          {"feedback_received", r.feedback_received},
          {"lost", r.lost},
          {"late", r.late},
          {"gaps", {{"count", r.gaps}, {"longest_ms", r.longest_gap_ms}, {"longest_cycles", r.longest_gap_cycles},
                    {"bridged_cycles", r.bridged}, {"budget_ms", r.feedback_budget_ms}}},
          {"not_yet", r.not_yet},
          {"low_level_after_ms", r.low_level_after_ms},
          {"rtt_us", {{"p50", r.rtt_p50_us}, {"p99", r.rtt_p99_us}, {"max", r.rtt_max_us}}},
          {"max_command_step_deg", r.max_command_step_deg},
          {"step_capped", r.step_capped},
          {"lead_clamped", r.lead_clamped},
          {"deadlines_missed", r.deadlines_missed}};
}

std::string LinkText(const gen3::LinkReport& r) {
  char b[512];
  std::snprintf(b, sizeof b,
                "%llu frames sent, %llu answers, %llu lost; gaps %llu (longest %.1f ms, budget %.0f ms); "
                "%llu not yet; low-level after %.1f ms; RTT p50 %.1f us, p99 %.1f us, max %lld us; largest "
                "command step %.4f deg (%llu capped, %llu lead-clamped); %lld deadlines missed",
                static_cast<unsigned long long>(r.frames_sent), static_cast<unsigned long long>(r.feedback_received),
                static_cast<unsigned long long>(r.lost), static_cast<unsigned long long>(r.gaps), r.longest_gap_ms,
                r.feedback_budget_ms, static_cast<unsigned long long>(r.not_yet), r.low_level_after_ms, r.rtt_p50_us,
                r.rtt_p99_us, static_cast<long long>(r.rtt_max_us), r.max_command_step_deg,
                static_cast<unsigned long long>(r.step_capped), static_cast<unsigned long long>(r.lead_clamped),
                static_cast<long long>(r.deadlines_missed));
  return b;
}

constexpr const char* kUsage =
    "usage: slb gen3 probe|hold|jog --address IP [options]\n\n"
    "  Bring-up of a real Kinova Gen3 over Kortex (lib/gen3/BRINGUP.md), in this order:\n\n"
    "sub-commands:\n"
    "  probe  read-only: session, arm state, servoing mode, actuators and their control modes,\n"
    "         firmware, one feedback reading; sends nothing that can move the arm\n"
    "  hold   low-level servoing, the measured position held for S seconds, single-level restored\n"
    "  jog    one joint (J1-J4) moved by a small angle on a smooth profile, then held\n\n"
    "The wire settings and the credentials come from the lab config (default: $SLB_LAB_CONFIG,\n"
    "else data/lab/gen3_arms.toml) and its credentials file. slb gen3 <sub> --help for its options.\n";

int RunHold(const std::vector<std::string>& args) {
  Gen3ArmArgs a;
  double seconds = 0.0;
  Options o("slb gen3 hold", "--address IP --seconds S [--json] [--realtime] [--lab-config FILE]",
            "Holds the arm at IP where it is for S seconds in low-level servoing at 1 kHz (entered as the arm\n"
            "enters it: SetServoingMode, then GetArmState until SERVOING_LOW_LEVEL; every actuator's control mode\n"
            "checked first), then restores single-level servoing and closes the sessions. Gaps in the feedback\n"
            "shorter than the driver's budget are bridged and counted. Exit 0 when the hold ran without a fault\n"
            "and servoing was restored.");
  AddGen3ArmOptions(&o, &a,
                    "one JSON object {address, arm_state_before, servoing_restored, fault, frames_sent, "
                    "feedback_received, lost, late, gaps {count, longest_ms, ...}, not_yet, low_level_after_ms, "
                    "rtt_us {p50, p99, max}, max_command_step_deg, ...}");
  o.Value("seconds", &seconds, "S", "how long to hold, s").Required().Range(0.001, 3600);
  if (!o.Parse(args)) return 0;
  gen3::Gen3HoldOptions hold;
  hold.arm = Gen3ArmFromArgs(a);
  hold.seconds = seconds;
  const model::ArmModel model = model::LoadArmModel(DataDir() / "robots/gen3.toml");
  InstallStopHandlers();
  const gen3::Gen3HoldReport r = gen3::RunGen3Hold(hold, model, [] { return StopRequested(); });

  if (!r.error.empty() && r.arm_state_before.empty()) {  // never got a session
    std::fprintf(stderr, "slb gen3 hold: %s\n", r.error.c_str());
    return 1;
  }
  if (a.json) {
    nlohmann::json j = LinkJson(r.link);
    j["address"] = r.address;
    j["arm_state_before"] = r.arm_state_before;
    j["servoing_restored"] = r.servoing_restored;
    j["fault"] = r.fault;
    std::cout << j.dump() << "\n";
  } else {
    std::printf("Gen3 at %s (%s before): %s; single-level servoing %s\n", r.address.c_str(),
                r.arm_state_before.c_str(), LinkText(r.link).c_str(), r.servoing_restored ? "restored" : "NOT restored");
  }
  if (!r.fault.empty()) std::fprintf(stderr, "slb gen3 hold: fault: %s\n", r.fault.c_str());
  if (!r.error.empty()) std::fprintf(stderr, "slb gen3 hold: %s\n", r.error.c_str());
  return r.ok() ? 0 : 1;
}

int RunProbe(const std::vector<std::string>& args) {
  Gen3ArmArgs a;
  Options o("slb gen3 probe", "--address IP [--json] [--realtime] [--lab-config FILE]",
            "Read-only: opens a session on TCP and UDP, asks the arm's state, servoing mode, actuator count,\n"
            "every actuator's control mode, the firmware bundle and one feedback reading, and closes the\n"
            "sessions. Never sends a command that can move the arm or change its mode. Exit 0 when every\n"
            "query was answered and nothing stands in the way of low-level servoing; 1 otherwise.");
  AddGen3ArmOptions(&o, &a,
                    "one JSON object {address, wire, arm_state, servoing_mode, actuator_count, firmware, "
                    "feedback_state, joints [...], unanswered [...], findings [...], ready}");
  if (!o.Parse(args)) return 0;
  const gen3::BringupArm arm = Gen3ArmFromArgs(a);
  const model::ArmModel model = model::LoadArmModel(DataDir() / "robots/gen3.toml");
  const gen3::Gen3ProbeReport r = gen3::RunGen3Probe(arm.connection, arm.credentials, model);
  if (!r.error.empty()) {
    std::fprintf(stderr, "slb gen3 probe: Gen3 at %s: %s\n", r.address.c_str(), r.error.c_str());
    return 1;
  }
  const char* order = kortex::ByteOrderName(r.connection.tcp_length_order);
  if (a.json) {
    nlohmann::json joints = nlohmann::json::array();
    for (int j = 0; j < 7; ++j) {
      const gen3::Gen3ProbeJoint& p = r.joints[static_cast<std::size_t>(j)];
      joints.push_back({{"joint", j + 1},
                        {"position_deg", p.position_deg},
                        {"q_rad", p.q_rad},
                        {"velocity_radps", p.velocity_radps},
                        {"torque_nm", p.torque_nm},
                        {"control_mode", p.control_mode},
                        {"fault_bank_a", p.fault_bank_a},
                        {"fault_bank_b", p.fault_bank_b}});
    }
    nlohmann::json components = nlohmann::json::array();
    for (const auto& c : r.firmware_components) {
      components.push_back({{"name", c[0]}, {"version", c[1]}, {"device_id", c[2]}});
    }
    const nlohmann::json j = {
        {"address", r.address},
        {"wire", {{"tcp_port", r.connection.tcp_port}, {"udp_port", r.connection.udp_port},
                  {"tcp_length_byte_order", order}}},
        {"arm_state", r.arm_state},
        {"servoing_mode", r.servoing_mode},
        {"actuator_count", r.actuator_count},
        {"firmware",
         {{"main_bundle_version", r.firmware_bundle}, {"components", components}, {"error", r.firmware_error}}},
        {"feedback_state", r.feedback_state},
        {"feedback_actuators", r.feedback_actuators},
        {"base_fault_bank_a", r.base_fault_bank_a},
        {"base_fault_bank_b", r.base_fault_bank_b},
        {"joints", joints},
        {"unanswered", r.unanswered},
        {"findings", r.findings},
        {"ready", r.ready()}};
    std::cout << j.dump() << "\n";
  } else {
    std::printf("Gen3 at %s (TCP %u, UDP %u, length %s-endian): sessions opened\n", r.address.c_str(),
                r.connection.tcp_port, r.connection.udp_port, order);
    std::printf("  arm state %s, servoing mode %s, %d actuators, firmware %s\n", r.arm_state.c_str(),
                r.servoing_mode.c_str(), r.actuator_count,
                r.firmware_error.empty() ? r.firmware_bundle.c_str() : ("not reported: " + r.firmware_error).c_str());
    for (const auto& c : r.firmware_components) {
      std::printf("    %s %s (device %s)\n", c[0].c_str(), c[1].c_str(), c[2].c_str());
    }
    std::printf("  feedback (%s):\n", r.feedback_state.c_str());
    for (int j = 0; j < 7; ++j) {
      const gen3::Gen3ProbeJoint& p = r.joints[static_cast<std::size_t>(j)];
      std::printf("    J%d  %8.3f deg  %7.4f rad  %7.4f rad/s  %7.3f N m  %-9s faults 0x%X/0x%X\n", j + 1, p.position_deg,
                  p.q_rad, p.velocity_radps, p.torque_nm, p.control_mode.empty() ? "?" : p.control_mode.c_str(),
                  p.fault_bank_a, p.fault_bank_b);
    }
    for (const std::string& u : r.unanswered) std::printf("  not answered: %s\n", u.c_str());
    for (const std::string& f : r.findings) std::printf("  finding: %s\n", f.c_str());
    std::printf("  %s\n", r.ready() ? "ready for `slb gen3 hold`" : "NOT ready for low-level servoing");
  }
  return r.ready() ? 0 : 1;
}

// Standard input read key by key while the jog runs (a terminal: no line buffering, no echo,
// restored afterwards). A byte is a key press; the end of the input (a closed pipe, /dev/null) is
// none.
class KeyWatch {
 public:
  KeyWatch() {
    tty_ = ::isatty(STDIN_FILENO) != 0 && ::tcgetattr(STDIN_FILENO, &saved_) == 0;
    if (!tty_) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    ::tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    ::tcflush(STDIN_FILENO, TCIFLUSH);  // keys typed before the jog are not a stop
  }
  ~KeyWatch() {
    if (tty_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  KeyWatch(const KeyWatch&) = delete;
  KeyWatch& operator=(const KeyWatch&) = delete;
  bool Pressed() {
    if (ended_) return false;
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) return false;
    char c;
    const ssize_t n = ::read(STDIN_FILENO, &c, 1);
    if (n == 0) ended_ = true;
    return n > 0;
  }

 private:
  bool tty_{false}, ended_{false};
  termios saved_{};
};


int RunJog(const std::vector<std::string>& args) {
  Gen3ArmArgs a;
  gen3::Gen3JogOptions jog;
  Options o("slb gen3 jog", "--address IP --joint J --degrees D --speed V [--hold S] [--json] [--realtime]",
            "Moves one joint (J1-J4) of the arm at IP by D degrees on a smooth profile (1 - cos) whose peak speed\n"
            "is at most V rad/s and whose peak acceleration is at most 0.9 x the joint's limit, then holds it for S\n"
            "seconds in low-level servoing and restores single-level servoing. The target must lie inside the\n"
            "joint's limits less the limiter's margin (checked before any motion). Any key or Ctrl-C stops the\n"
            "move: the joint brakes to rest at its acceleration limit and is held. Exit 0 when the move ran to\n"
            "its end without a fault and servoing was restored.");
  AddGen3ArmOptions(&o, &a,
                    "one JSON object {address, joint, from_rad, to_rad, duration_s, peak_speed_radps, reached_rad, "
                    "peak_measured_speed_radps, max_tracking_error_deg, completed, stopped, servoing_restored, fault, "
                    "and the driver's figures as slb gen3 hold prints them}");
  o.Value("joint", &jog.joint, "J", "the joint to move, 1..4").Required().Range(1, 4)
      .Value("degrees", &jog.degrees, "D", "the move, deg; |D| <= 30, signed").Required().Range(-gen3::kJogMaxDegrees,
                                                                                               gen3::kJogMaxDegrees)
      .Value("speed", &jog.speed_radps, "V", "the profile's peak speed at most, rad/s").Required().Range(0.001,
                                                                                                 gen3::kJogMaxSpeedRadps)
      .Value("hold", &jog.hold_s, "S", "the hold after the move, s").Range(0.0, 600.0);
  if (!o.Parse(args)) return 0;
  if (jog.degrees == 0.0) throw Error("--degrees: expected a non-zero angle");
  jog.arm = Gen3ArmFromArgs(a);
  const model::ArmModel model = model::LoadArmModel(DataDir() / "robots/gen3.toml");
  InstallStopHandlers();
  if (!a.json) std::printf("Gen3 at %s: J%d by %.2f deg at up to %.3f rad/s; any key stops it\n", a.address.c_str(),
                           jog.joint, jog.degrees, jog.speed_radps);
  std::fflush(stdout);
  gen3::Gen3JogReport r;
  {
    KeyWatch keys;
    r = gen3::RunGen3Jog(jog, model, [&keys] { return StopRequested() || keys.Pressed(); });
  }
  if (!r.error.empty() && r.arm_state_before.empty()) {  // never got a session
    std::fprintf(stderr, "slb gen3 jog: %s\n", r.error.c_str());
    return 1;
  }
  constexpr double kDeg = kortex::kRadToDeg;
  if (a.json) {
    nlohmann::json j = LinkJson(r.link);
    j["address"] = r.address;
    j["arm_state_before"] = r.arm_state_before;
    j["joint"] = r.plan.joint;
    j["from_rad"] = r.plan.from_rad;
    j["to_rad"] = r.plan.to_rad;
    j["duration_s"] = r.plan.duration_s;
    j["peak_speed_radps"] = r.plan.peak_speed_radps;
    j["peak_accel_radps2"] = r.plan.peak_accel_radps2;
    j["reached_rad"] = r.reached_rad;
    j["peak_measured_speed_radps"] = r.peak_measured_speed_radps;
    j["max_tracking_error_deg"] = r.max_tracking_error_rad * kDeg;
    j["completed"] = r.completed;
    j["stopped"] = r.stopped;
    j["servoing_restored"] = r.servoing_restored;
    j["fault"] = r.fault;
    std::cout << j.dump() << "\n";
  } else if (r.plan.error.empty()) {
    std::printf("Gen3 at %s: J%d from %.3f to %.3f deg in %.3f s (peak %.3f rad/s, %.3f rad/s^2): %s at %.3f deg; "
                "measured peak %.3f rad/s, tracking error <= %.3f deg\n  %s; single-level servoing %s\n",
                r.address.c_str(), r.plan.joint, r.plan.from_rad * kDeg, r.plan.to_rad * kDeg, r.plan.duration_s,
                r.plan.peak_speed_radps, r.plan.peak_accel_radps2,
                r.completed ? "done" : (r.stopped ? "STOPPED" : "NOT completed"), r.reached_rad * kDeg,
                r.peak_measured_speed_radps, r.max_tracking_error_rad * kDeg, LinkText(r.link).c_str(),
                r.servoing_restored ? "restored" : "NOT restored");
  }
  if (!r.fault.empty()) std::fprintf(stderr, "slb gen3 jog: fault: %s\n", r.fault.c_str());
  if (!r.error.empty()) std::fprintf(stderr, "slb gen3 jog: %s\n", r.error.c_str());
  return r.ok() && r.completed ? 0 : 1;
}

int RunGen3(const std::vector<std::string>& args) {
  return RunSubcommands(args, "gen3", kUsage, {{"probe", RunProbe}, {"hold", RunHold}, {"jog", RunJog}});
}

const Registrar kRegistrar({"gen3", "a real Kinova Gen3 over Kortex: slb gen3 probe | hold | jog (bring-up)", RunGen3});

}  // namespace
}  // namespace slb::cli
