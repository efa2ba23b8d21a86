#include "comm/trial_wire.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

#include "common/realtime.h"
#include "common/text.h"

namespace slb::comm {

slb_lcm::trial_event_t MakeEvent(std::int64_t utime, int trial, const std::string& kind, const std::string& detail) {
  slb_lcm::trial_event_t m{};
  m.utime = utime;
  m.trial = trial;
  m.kind = kind;
  m.detail = detail;
  return m;
}

slb_lcm::trial_event_t MakeEvent(std::int64_t utime, int trial, const std::string& kind, const std::string& detail,
                                 Sender sender, Stamp* stamp) {
  slb_lcm::trial_event_t m = MakeEvent(utime, trial, kind, detail);
  m.sender = static_cast<std::int8_t>(sender);
  stamp->Apply(&m);
  return m;
}

slb_lcm::trial_event_t ToMessage(std::int64_t utime, const TrialStart& t) {
  Stamp none;
  slb_lcm::trial_event_t m = ToMessage(utime, t, &none);
  m.sender = static_cast<std::int8_t>(Sender::kUnknown);
  m.seq = 0;
  return m;
}

slb_lcm::trial_event_t ToMessage(std::int64_t utime, const TrialStart& t, Stamp* stamp) {
  const nlohmann::json j{{"task", model::TaskName(t.task)},
                         {"condition", model::ConditionName(t.condition)},
                         {"participant", t.participant},
                         {"height_m", t.height_m}, {"mass_kg", t.mass_kg},     {"seed", t.seed},
                         {"max_duration_s", t.max_duration_s}};
  return MakeEvent(utime, t.trial, kEventTrialStart, j.dump(), Sender::kRunner, stamp);
}

std::optional<TrialStart> FromMessage(const slb_lcm::trial_event_t& m, std::string* error) {
  auto fail = [&](const std::string& why) -> std::optional<TrialStart> {
    if (error != nullptr) *error = "trial_start event of trial " + std::to_string(m.trial) + ": " + why;
    return std::nullopt;
  };
  if (m.kind != kEventTrialStart) return fail("kind is '" + m.kind + "'");
  if (m.trial < 0) return fail("negative trial index");
  const nlohmann::json j = nlohmann::json::parse(m.detail, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return fail("detail is not a JSON object");
  TrialStart t;
  t.trial = m.trial;
  t.session = m.session;
  t.nonce = m.nonce;
  for (const char* key : {"task", "condition", "participant"}) {
    if (!j.contains(key) || !j[key].is_string()) return fail(std::string("field '") + key + "': expected a string");
  }
  for (const char* key : {"height_m", "mass_kg", "max_duration_s"}) {
    if (!j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>())) {
      return fail(std::string("field '") + key + "': expected a number");
    }
  }
  if (!j.contains("seed") || !j["seed"].is_number_unsigned()) return fail("field 'seed': expected an unsigned integer");
  const std::string task = j["task"], condition = j["condition"];
  const std::optional<model::Task> parsed_task = model::ParseTask(task);
  const std::optional<model::Condition> parsed_condition = model::ParseCondition(condition);
  if (!parsed_task) return fail("field 'task': unknown task '" + Escaped(task) + "', expected one of " + model::TaskWords());
  if (!parsed_condition) {
    return fail("field 'condition': unknown condition '" + Escaped(condition) + "', expected one of " + model::ConditionWords());
  }
  t.task = *parsed_task;
  t.condition = *parsed_condition;
  t.participant = j["participant"];
  t.height_m = j["height_m"];
  t.mass_kg = j["mass_kg"];
  t.max_duration_s = j["max_duration_s"];
  t.seed = j["seed"];
  if (!(t.height_m >= 0.5 && t.height_m <= 2.5)) return fail("field 'height_m': expected 0.5 to 2.5 m");
  if (!(t.mass_kg >= 20 && t.mass_kg <= 300)) return fail("field 'mass_kg': expected 20 to 300 kg");
  if (!(t.max_duration_s > 0 && t.max_duration_s <= 600)) return fail("field 'max_duration_s': expected (0, 600] s");
  return t;
}

bool TrialEventInbox::Refuse(long* counter, const char* why, const slb_lcm::trial_event_t* msg) {
  ++*counter;
  const long n = refused.total();
  if (n <= 5 || n % 1000 == 0) {
    std::fprintf(stderr, "%s: refused %s%s (%ld refused so far): %s\n", process, msg ? "trial event " : "a command",
                 msg ? ("'" + msg->kind + "'").c_str() : "", n, why);
  }
  return false;
}

void TrialEventInbox::OnEvent(const slb_lcm::trial_event_t& msg) {
  const bool from_runner_kind = msg.kind == kEventTrialStart || msg.kind == kEventTreadmillOn ||
                                msg.kind == kEventTrialEnd || msg.kind == kEventRunnerAlive;
  if (!from_runner_kind) return;  // the lab's and the controller's own events
  if (msg.sender != static_cast<std::int8_t>(Sender::kRunner)) {
    Refuse(&refused.wrong_sender, "not sent by the session runner", &msg);
    return;
  }
  const std::int64_t now = BusClockUs();
  if (!PlausibleTime(msg.utime, now)) {
    Refuse(&refused.bad_time, "time stamp more than 1 s from this machine's clock", &msg);
    return;
  }
  if (msg.kind == kEventTrialStart) {
    const bool same_session = msg.session == session && session != 0;
    if (running() && !same_session) {
      Refuse(&refused.wrong_session, "another session's trial_start while a trial runs", &msg);
      return;
    }
    if (same_session && !events_seq_.Accept(msg.seq)) {
      Refuse(&refused.replayed, "sequence number not above the last one taken", &msg);
      return;
    }
    std::string why;
    std::optional<TrialStart> start = FromMessage(msg, &why);
    if (start && (start->session == 0 || start->nonce == 0)) {
      start.reset();
      why = "trial_start event of trial " + std::to_string(msg.trial) + ": no session or trial nonce";
    }
    if (!start) {
      ++bad_events;
      std::fprintf(stderr, "%s: ignored: %s\n", process, why.c_str());
      return;
    }
    if (!same_session) {  // a new session: its sequence numbers start here
      events_seq_.Reset();
      commands_seq_.Reset();
      events_seq_.Accept(msg.seq);
    }
    session = start->session;
    nonce = start->nonce;
    trial = start->trial;
    ended = false;
    last_runner_us = now;
    pending_start = std::move(start);
    return;
  }
  if (msg.session != session || session == 0) {
    Refuse(&refused.wrong_session, "not the running session", &msg);
    return;
  }
  if (msg.nonce != nonce) {
    Refuse(&refused.wrong_trial, "not the running trial's nonce", &msg);
    return;
  }
  if (!events_seq_.Accept(msg.seq)) {
    Refuse(&refused.replayed, "sequence number not above the last one taken", &msg);
    return;
  }
  last_runner_us = now;
  if (msg.kind == kEventTrialEnd) ended = true;
}

bool TrialEventInbox::AcceptRunnerCommand(std::int64_t msg_session, std::int64_t msg_nonce, std::int64_t seq,
                                          std::int64_t utime) {
  if (msg_session != session || session == 0) return Refuse(&refused.wrong_session, "not the running session", nullptr);
  if (msg_nonce != nonce || !running()) return Refuse(&refused.wrong_trial, "not the running trial's nonce", nullptr);
  const std::int64_t now = BusClockUs();
  if (!PlausibleTime(utime, now)) return Refuse(&refused.bad_time, "time stamp more than 1 s from this machine's clock", nullptr);
  if (!commands_seq_.Accept(seq)) return Refuse(&refused.replayed, "sequence number not above the last one taken", nullptr);
  last_runner_us = now;
  return true;
}

bool TrialEventInbox::AcceptControllerCommand(std::int64_t msg_session, std::int64_t msg_nonce, std::int64_t seq,
                                              std::int64_t utime, SequenceGate* gate) {
  if (msg_session != session || session == 0) return Refuse(&refused.wrong_session, "not the running session", nullptr);
  if (msg_nonce != nonce || !running()) return Refuse(&refused.wrong_trial, "not the running trial's nonce", nullptr);
  if (!PlausibleTime(utime, BusClockUs())) {
    return Refuse(&refused.bad_time, "time stamp more than 1 s from this machine's clock", nullptr);
  }
  if (!gate->Accept(seq)) return Refuse(&refused.replayed, "sequence number not above the last one taken", nullptr);
  return true;
}

}  // namespace slb::comm
