#include "comm/clock_exchange.h"

#include <cstdio>

#include "comm/bus_trust.h"

namespace slb::comm {

ClockClient::ClockClient() : id_(NewNonce()) {}

bool ClockClient::Due(std::int64_t now_us, slb_lcm::clock_sync_t* msg) {
  if (now_us - last_request_us_ < kRequestPeriodUs) return false;
  last_request_us_ = now_us;
  *msg = slb_lcm::clock_sync_t{};
  msg->kind = kClockRequest;
  msg->requester = id_;
  msg->t1 = now_us;
  ++requests_;
  return true;
}

void ClockClient::OnMessage(const slb_lcm::clock_sync_t& msg, std::int64_t arrival_us) {
  if (msg.kind != kClockAnswer || msg.requester != id_) return;
  if (sync_.Add(ClockExchange{msg.t1, msg.t2, msg.t3, arrival_us})) ++answers_;
}

bool ClockAnswerTo(const slb_lcm::clock_sync_t& request, std::int64_t received_us, std::int64_t sent_us,
                   slb_lcm::clock_sync_t* answer) {
  if (request.kind != kClockRequest) return false;
  *answer = request;
  answer->kind = kClockAnswer;
  answer->t2 = received_us;
  answer->t3 = sent_us;
  return true;
}

nlohmann::json ToJson(const ClockClient& client, std::int64_t now_us) {
  const ClockSync& s = client.sync();
  if (!s.known()) return {{"known", false}, {"exchanges", client.answers()}, {"requests", client.requests()}};
  return {{"known", true},
          {"offset_us", s.OffsetAt(now_us)},
          {"uncertainty_us", s.uncertainty_us()},
          {"drift_ppm", s.drift_ppm()},
          {"exchanges", client.answers()},
          {"requests", client.requests()}};
}

std::string ClockWords(const ClockClient& client, std::int64_t now_us) {
  const ClockSync& s = client.sync();
  char text[160];
  if (!s.known()) {
    std::snprintf(text, sizeof text, "clock offset to the runner unknown (%ld exchanges)", client.answers());
  } else {
    std::snprintf(text, sizeof text,
                  "clock offset to the runner %+.1f us +/- %.1f us (drift %.2f ppm, %ld exchanges)",
                  s.OffsetAt(now_us), s.uncertainty_us(), s.drift_ppm(), client.answers());
  }
  return text;
}

bool ClockUsable(const ClockClient& client) {
  return client.sync().known() && client.sync().uncertainty_us() <= kMaxClockUncertaintyUs;
}

void UseForBusClock(const ClockClient& client) {
  if (ClockUsable(client)) SetBusClockToRunner(client.sync().translation());
}

bool ClockWordsKnown(const std::string& words) {
  return words.find("clock offset to the runner unknown") == std::string::npos;
}

}  // namespace slb::comm
