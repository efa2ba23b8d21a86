#include "gen3/kortex/arm_client.h"

#include <algorithm>

#include "common/clock.h"

namespace slb::kortex {
namespace {

// Message ids count up modulo 2^16: `a` is newer than `b` when it is less than half a turn ahead.
bool Newer(int a, int b) {
  if (b < 0) return true;
  const int d = (a - b) & 0xFFFF;
  return d != 0 && d < 0x8000;
}

std::uint32_t SwapBytes(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0xFF00u) | ((v << 8) & 0xFF0000u) | (v << 24);
}

// What to check when the TCP connection opened but CreateSession failed. An arm that answered
// (an error frame) read our frame, so the wire is right and the credentials are not; an arm that
// closed the connection or never answered most likely read the 32-bit length after the magic in
// the other byte order and waits for a frame hundreds of megabytes long (or refuses it).
std::string SessionHint(const ArmConnection& c, const Credentials& credentials, const CallError& e,
                        const pb::CreateSessionInfo& info) {
  if (e.error_code() != 0) {
    return "check the user name and password in the credentials file " + credentials.file.string();
  }
  // Our CreateSession frame (frame_codec.h): the header field (tag, length 20, four fixed32 words)
  // and the payload field (tag, varint length, the payload).
  const std::size_t payload = info.ByteSizeLong();
  std::size_t varint = 1;
  for (std::size_t n = payload; n >= 0x80; n >>= 7) ++varint;
  const auto frame_bytes = static_cast<std::uint32_t>(2 + 20 + 1 + varint + payload);
  const char* other = c.tcp_length_order == ByteOrder::kBig ? "little" : "big";
  return std::string("the arm took the TCP connection but did not answer CreateSession: check the lab config's "
                     "tcp_length_byte_order (now \"") +
         ByteOrderName(c.tcp_length_order) + "\"; Kinova's clients send it big-endian, lib/gen3/kortex/tcp_framing.h): " +
         "our " + std::to_string(frame_bytes) + "-byte frame read " + other + "-endian is " +
         std::to_string(SwapBytes(frame_bytes)) + " bytes long; then tcp_port (" + std::to_string(c.tcp_port) +
         ", Kinova's 10000)";
}

}  // namespace

ArmClient::ArmClient(const ArmConnection& connection, const Credentials& credentials, Access access)
    : connection_(connection), access_(access), name_("Gen3 at " + connection.address) {
  ClientSettings s;
  s.tcp_length_order = connection.tcp_length_order;
  s.connect_timeout_ms = connection.connect_timeout_ms;
  s.call_timeout_ms = connection.call_timeout_ms;
  pb::CreateSessionInfo info;
  info.set_username(credentials.username);
  info.set_password(credentials.password);
  info.set_session_inactivity_timeout(connection.session_inactivity_timeout_ms);
  info.set_connection_inactivity_timeout(connection.connection_inactivity_timeout_ms);
  try {
    tcp_ = std::make_unique<RpcClient>(Transport::kTcp, connection.address, connection.tcp_port, s);
  } catch (const TransportError& e) {
    throw TransportError(std::string(e.what()) + "; check the arm's address and tcp_port (" +
                         std::to_string(connection.tcp_port) + ") in the lab config, and that the arm is on");
  }
  try {
    tcp_->CreateSession(info);
  } catch (const CallError& e) {
    throw CallError(std::string(e.what()) + "; " + SessionHint(connection, credentials, e, info), e.error_code(),
                    e.sub_code());
  }
  try {
    udp_ = std::make_unique<RpcClient>(Transport::kUdp, connection.address, connection.udp_port, s);
    try {
      udp_->CreateSession(info);
    } catch (const CallError& e) {
      if (e.error_code() != 0) throw;
      throw CallError(std::string(e.what()) + "; the TCP session opened, so check udp_port (" +
                          std::to_string(connection.udp_port) + ", Kinova's 10001) and that UDP reaches the arm",
                      0, e.sub_code());
    }
  } catch (...) {
    try {
      tcp_->CloseSession();
    } catch (...) {
    }
    throw;
  }
  // Keep the TCP session well inside both inactivity timeouts.
  const std::int64_t shortest_ms =
      std::min(connection.session_inactivity_timeout_ms, connection.connection_inactivity_timeout_ms);
  keepalive_period_us_ = std::clamp<std::int64_t>(shortest_ms * 1000 / 4, 10'000, 1'000'000);
  next_keepalive_us_ = MonotonicUs() + keepalive_period_us_;
  command_.clear_actuators();
  for (int j = 0; j < kGen3Actuators; ++j) command_.add_actuators();
}

ArmClient::~ArmClient() {
  if (closed_) return;
  try {
    Close(/*restore_single_level=*/access_ == Access::kControl);
  } catch (...) {
    // Best effort: the arm's own inactivity timeouts end what could not be closed.
  }
}

pb::ArmState ArmClient::GetArmState() {
  pb::ArmStateInformation info;
  tcp_->Call(uid::kGetArmState, empty_, &info);
  return info.active_state();
}

pb::ServoingMode ArmClient::GetServoingMode() {
  pb::ServoingModeInformation info;
  tcp_->Call(uid::kGetServoingMode, empty_, &info);
  return info.servoing_mode();
}

int ArmClient::GetActuatorCount() {
  pb::ActuatorInformation info;
  tcp_->Call(uid::kGetActuatorCount, empty_, &info);
  return static_cast<int>(info.count());
}

pb::ControlMode ArmClient::GetControlMode(int device_id) {
  pb::ControlModeInformation info;
  tcp_->Call(uid::kGetControlMode, empty_, &info, static_cast<std::uint32_t>(device_id));
  return info.control_mode();
}

pb::FirmwareBundleVersions ArmClient::GetFirmwareBundleVersions() {
  pb::FirmwareBundleVersions v;
  tcp_->Call(uid::kGetFirmwareBundleVersions, empty_, &v);
  return v;
}

void ArmClient::SetServoingMode(pb::ServoingMode mode) {
  if (access_ == Access::kReadOnly) {
    throw CallError(tcp_->where() + ": Base.SetServoingMode: not sent, the client is read-only", 0, 0);
  }
  pb::ServoingModeInformation info;
  info.set_servoing_mode(mode);
  tcp_->Call(uid::kSetServoingMode, info, nullptr);
}

void ArmClient::Fill(ArmSample* out) const {
  const pb::FeedbackView& f = feedback_;
  out->frame_id = f.frame_id();
  out->state = base_.active_state();
  out->base_fault_bank_a = base_.fault_bank_a();
  out->base_fault_bank_b = base_.fault_bank_b();
  out->actuators = std::min(f.actuators_size(), kGen3Actuators);
  for (int j = 0; j < out->actuators; ++j) {
    const pb::ActuatorFeedback& a = f.actuators(j);
    ActuatorSample& s = out->actuator[static_cast<std::size_t>(j)];
    s.position_deg = a.position();
    s.velocity_deg_s = a.velocity();
    s.torque_nm = a.torque();
    s.status_flags = a.status_flags();
    s.fault_bank_a = a.fault_bank_a();
    s.fault_bank_b = a.fault_bank_b();
  }
}

ArmSample ArmClient::RefreshFeedback() {
  udp_->Call(uid::kRefreshFeedback, empty_, &feedback_);
  if (!base_.ParseFromString(feedback_.base())) {
    throw CallError(udp_->where() + ": BaseCyclic.RefreshFeedback: the base feedback does not parse", 0,
                    sub_error::kPayloadDecodingError);
  }
  if (feedback_.actuators_size() < kGen3Actuators) {
    throw CallError(udp_->where() + ": BaseCyclic.RefreshFeedback: the arm reports " +
                        std::to_string(feedback_.actuators_size()) + " actuators, a Gen3 7-DoF has 7",
                    0, 0);
  }
  ArmSample s;
  Fill(&s);
  s.arrival_us = MonotonicUs();
  return s;
}

bool ArmClient::SendRefresh(const std::array<float, kGen3Actuators>& position_deg,
                            const std::array<float, kGen3Actuators>& velocity_deg_s, std::string* error) {
  if (access_ == Access::kReadOnly) {
    *error = udp_->where() + ": BaseCyclic.Refresh: not sent, the client is read-only";
    return false;
  }
  frame_id_ = frame_id_ >= 65535 ? 0 : frame_id_ + 1;
  command_.set_frame_id(frame_id_);
  for (int j = 0; j < kGen3Actuators; ++j) {
    pb::ActuatorCommand* a = command_.mutable_actuators(j);
    a->set_command_id(frame_id_);
    a->set_position(position_deg[static_cast<std::size_t>(j)]);
    a->set_velocity(velocity_deg_s[static_cast<std::size_t>(j)]);
  }
  const std::int64_t sent = MonotonicUs();
  const int id = udp_->Send(uid::kRefresh, command_, error);
  if (id < 0) return false;
  send_us_[static_cast<std::size_t>(id & 0xFF)] = sent;
  last_sent_id_ = id;
  counts_.refreshes_sent += 1;
  return true;
}

ArmClient::Poll ArmClient::PollFeedback(std::int64_t wait_us, ArmSample* out, std::string* error) {
  const std::int64_t deadline = MonotonicUs() + wait_us;
  bool have = false;
  for (;;) {
    const std::int64_t left = std::max<std::int64_t>(0, deadline - MonotonicUs());
    Response r;
    const RpcClient::ReceiveStatus s = udp_->Receive(left, &r, error);
    if (s == RpcClient::ReceiveStatus::kBroken) return Poll::kBroken;
    if (s == RpcClient::ReceiveStatus::kTimeout) return have ? Poll::kLate : Poll::kNone;
    if (r.header.frame_type != FrameType::kResponse || r.header.function_uid != uid::kRefresh) continue;
    const int id = static_cast<int>(r.header.message_id);
    if (r.header.error_code != 0) {
      counts_.error_frames += 1;
      pb::Error e;
      std::uint32_t sub = r.header.error_sub_code;
      std::string text;
      if (ParsePayload(r.payload, &e)) {
        sub = e.error_sub_code();
        text = e.error_sub_string();
      }
      *error = udp_->where() + ": BaseCyclic.Refresh: the arm answered " + SubErrorName(sub) +
               (text.empty() ? "" : " (" + text + ")");
      if (id != last_sent_id_) continue;
      if (sub == sub_error::kWrongServoingMode || sub == sub_error::kSingleLevelServoing) {
        counts_.not_low_level += 1;
        return Poll::kNotLowLevel;
      }
      return Poll::kError;
    }
    if (!Newer(id, last_accepted_id_)) {
      counts_.stale_dropped += 1;
      continue;
    }
    if (!ParseFeedback(r.payload, &feedback_, &base_)) continue;
    Fill(out);
    out->arrival_us = r.arrival_us;
    const std::int64_t sent = send_us_[static_cast<std::size_t>(id & 0xFF)];
    out->rtt_us = sent > 0 ? r.arrival_us - sent : -1;
    out->late = id != last_sent_id_;
    last_accepted_id_ = id;
    counts_.feedback_received += 1;
    have = true;
    if (!out->late) return Poll::kFresh;
    counts_.late += 1;
  }
}

bool ArmClient::Service(std::string* error) {
  const std::int64_t now_us = MonotonicUs();
  if (now_us >= next_keepalive_us_) {
    next_keepalive_us_ = now_us + keepalive_period_us_;
    if (tcp_->Send(uid::kKeepAlive, empty_, error) < 0) return false;
    counts_.keepalives_sent += 1;
    keepalive_outstanding_ = true;
  }
  // The TCP socket is read only while a KeepAlive waits for its answer (a few cycles per period).
  while (keepalive_outstanding_) {
    Response r;
    const RpcClient::ReceiveStatus s = tcp_->Receive(0, &r, error);
    if (s == RpcClient::ReceiveStatus::kTimeout) return true;
    if (s == RpcClient::ReceiveStatus::kBroken) return false;
    if (r.header.frame_type != FrameType::kResponse) continue;
    if (r.header.error_code != 0) {
      pb::Error e;
      std::uint32_t sub = r.header.error_sub_code;
      if (ParsePayload(r.payload, &e)) sub = e.error_sub_code();
      *error = tcp_->where() + ": " + FunctionName(r.header.function_uid) + ": the arm answered " +
               SubErrorName(sub);
      return false;
    }
    if (r.header.function_uid == uid::kKeepAlive) keepalive_outstanding_ = false;
  }
  return true;
}

void ArmClient::Close(bool restore_single_level) {
  closed_ = true;
  std::string first;
  auto attempt = [&first](auto&& call) {
    try {
      call();
    } catch (const TransportError& e) {
      if (first.empty()) first = e.what();
    }
  };
  if (restore_single_level && access_ == Access::kControl) {
    attempt([&] { SetServoingMode(pb::SINGLE_LEVEL_SERVOING); });
  }
  attempt([&] { udp_->CloseSession(); });
  attempt([&] { tcp_->CloseSession(); });
  if (!first.empty()) throw CallError(first, 0, 0);
}

}  // namespace slb::kortex
