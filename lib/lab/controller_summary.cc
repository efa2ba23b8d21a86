#include "lab/controller_summary.h"

#include "comm/bus.h"

namespace slb::lab {

std::string_view ArmBackendName(ArmBackend b) { return b == ArmBackend::kKortex ? "kortex" : "sim"; }

nlohmann::json ControllerProcessSummary::ToJson() const {
  const HoldCounts& n = steps;
  nlohmann::json j{{"seconds", seconds},
                   {"steps", n.steps},
                   {"trials", trials},
                   {"bad_events", bad_events},
                   {"refused", comm::ToJson(refused)},
                   {"implausible_feedback", implausible_feedback},
                   {"implausible_holds", implausible_holds},
                   {"clock_holds", clock_holds},
                   {"commands_refused", commands_refused},
                   {"runner_silent_holds", runner_silent_holds},
                   {"silent_hold_ms", silent_hold_ms},
                   {"dropped_messages", dropped_messages},
                   {"datagrams", comm::ToJson(datagrams)},
                   {"auth", auth},
                   {"clock", clock},
                   {"active_steps", n.active},
                   {"hold_steps", n.holds},
                   {"hold_reasons",
                    {{"not_initialised", n.not_initialised},
                     {"mocap_stale", n.mocap_stale},
                     {"arm_stale", n.arm_stale},
                     {"occlusion_stale", n.occlusion_stale},
                     {"qp_failed", n.qp_failed}}},
                   {"overruns", overruns},
                   {"mocap_frames", mocap_frames},
                   {"arm_status_messages", arm_status_messages},
                   {"rejected_messages", rejected_messages},
                   {"arm_commands_sent", arm_commands_sent},
                   {"mocap_hz", mocap_hz},
                   {"arm_status_hz_per_arm", arm_status_hz_per_arm},
                   {"step_us", step_us.ToJson(/*with_p999=*/false)},
                   {"realtime", realtime},
                   {"arm_backend", ArmBackendName(arm_backend)}};
  if (kortex) {
    nlohmann::json arms = nlohmann::json::array();
    for (const KortexArmCycles& a : kortex->arms) {
      arms.push_back({{"address", a.address},
                      {"refresh_per_s", a.refresh_per_s},
                      {"frames_sent", a.frames_sent},
                      {"feedback_received", a.feedback_received},
                      {"lost", a.lost},
                      {"late", a.late},
                      {"longest_gap_cycles", a.longest_gap_cycles},
                      {"gaps", a.gaps},
                      {"longest_gap_ms", a.longest_gap_ms},
                      {"bridged", a.bridged},
                      {"lead_clamped", a.lead_clamped},
                      {"rtt_us", {{"p50", a.rtt_p50_us}, {"p99", a.rtt_p99_us}, {"max", a.rtt_max_us}}},
                      {"fault", a.fault},
                      {"servoing_restored", a.servoing_restored}});
    }
    j["kortex"] = {{"active_s", kortex->active_s},
                   {"stop_s", kortex->stop_s},
                   {"arms", arms},
                   {"fault", kortex->fault},
                   {"arm_status_messages", kortex->arm_status_messages},
                   {"cycle_us", kortex->cycle_us.ToJson(/*with_p999=*/false)}};
  }
  return j;
}

}  // namespace slb::lab
