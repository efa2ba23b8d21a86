#include "gen3/kortex_endpoint.h"

#include <algorithm>
#include <cmath>

#include "common/clock.h"
#include "common/error.h"
#include "gen3/kortex/angles.h"
#include "gen3/kortex/header.h"
#include "model/types.h"

namespace slb::gen3 {

namespace pb = kortex::pb;
using kortex::FrameType;
using kortex::HeaderFields;

namespace {
constexpr std::size_t kRxBytes = 65536;
constexpr std::uint32_t kErrorProtocolServer = 1;  // Kinova.Api.ErrorCodes ERROR_PROTOCOL_SERVER
constexpr std::uint32_t kErrorDevice = 3;          // ERROR_DEVICE
constexpr double kCyclePeriodS = model::kControlPeriodS;  // BaseCyclic's 1 kHz cycle
}  // namespace

struct KortexEndpoint::Reply {
  bool udp{false};
  int connection{-1};  // TCP connection id
  std::uint32_t ip{0};
  std::uint16_t port{0};
};

KortexEndpoint::KortexEndpoint(sim::Gen3Arm* arm, const model::ArmModel& model, const KortexEndpointConfig& config)
    : arm_(arm), model_(model), config_(config) {
  listener_ = kortex::TcpListen(config.address, config.tcp_port);
  udp_ = kortex::UdpBind(config.address, config.udp_port);
  tcp_port_ = kortex::LocalPort(listener_);
  udp_port_ = kortex::LocalPort(udp_);
  rx_.resize(kRxBytes);
  control_mode_.fill(pb::POSITION);
}

KortexEndpoint::~KortexEndpoint() = default;

void KortexEndpoint::AppendPollFds(std::vector<pollfd>* fds) const {
  fds->push_back(pollfd{listener_.get(), POLLIN, 0});
  fds->push_back(pollfd{udp_.get(), POLLIN, 0});
  for (const Connection& c : connections_) fds->push_back(pollfd{c.fd.get(), POLLIN, 0});
}

void KortexEndpoint::Pump(std::int64_t now_us) {
  Transition(now_us);
  ServeTcp(now_us);
  ServeUdp(now_us);
  Expire(now_us);
}

void KortexEndpoint::ServeTcp(std::int64_t now_us) {
  const bool silent = now_us < silent_until_us_.load();
  for (;;) {
    kortex::Fd fd = kortex::TcpAccept(listener_);
    if (!fd.valid()) break;
    connections_.push_back(
        Connection{std::move(fd), kortex::TcpFrameReader(config_.tcp_length_order), next_connection_id_++});
  }
  for (std::size_t i = 0; i < connections_.size();) {
    Connection& c = connections_[i];
    bool closed = false;
    std::string why;
    for (;;) {
      std::size_t n = 0;
      const kortex::IoStatus s = kortex::ReadSome(c.fd.get(), rx_.data(), rx_.size(), &n, &why);
      if (s == kortex::IoStatus::kOk) {
        if (silent) {
          counts_.dropped += 1;
        } else {
          c.reader.Append(rx_.data(), n);
        }
        continue;
      }
      closed = s != kortex::IoStatus::kWouldBlock;
      break;
    }
    std::string_view bytes;
    kortex::TcpFrameReader::Status r;
    while (!closed && (r = c.reader.Next(&bytes)) == kortex::TcpFrameReader::Status::kFrame) {
      kortex::DecodedFrame f;
      if (!codec_.Decode(bytes.data(), bytes.size(), &f, &why)) {
        counts_.dropped += 1;
        continue;  // a frame that does not parse has no header to answer to
      }
      Handle(f, Reply{false, c.id, 0, 0}, now_us);
    }
    if (!closed && r == kortex::TcpFrameReader::Status::kBroken) closed = true;  // out of step: drop it
    if (closed) {
      for (auto it = sessions_.begin(); it != sessions_.end();) {
        it = (!it->second.udp && it->second.connection == c.id) ? sessions_.erase(it) : std::next(it);
      }
      connections_.erase(connections_.begin() + static_cast<std::ptrdiff_t>(i));
      continue;
    }
    ++i;
  }
}

void KortexEndpoint::ServeUdp(std::int64_t now_us) {
  const bool silent = now_us < silent_until_us_.load();
  std::string why;
  for (;;) {
    kortex::Datagram g;
    const kortex::IoStatus s = kortex::ReceiveDatagram(udp_.get(), rx_.data(), rx_.size(), &g, &why);
    if (s != kortex::IoStatus::kOk) break;
    if (silent) {
      counts_.dropped += 1;
      continue;
    }
    kortex::DecodedFrame f;
    if (!codec_.Decode(rx_.data(), g.size, &f, &why)) {
      counts_.dropped += 1;
      continue;
    }
    Handle(f, Reply{true, -1, g.from_ip, g.from_port}, now_us);
  }
}

void KortexEndpoint::SendFrame(std::string_view bytes, const Reply& to) {
  std::string why;
  if (to.udp) {
    kortex::SendDatagramTo(udp_.get(), bytes.data(), bytes.size(), to.ip, to.port, &why);
    return;
  }
  for (Connection& c : connections_) {
    if (c.id != to.connection) continue;
    auto* p = reinterpret_cast<std::uint8_t*>(const_cast<char*>(bytes.data()));
    kortex::WriteTcpPrefix(static_cast<std::uint32_t>(bytes.size() - kortex::kTcpPrefixBytes),
                           config_.tcp_length_order, p);
    kortex::SendAll(c.fd.get(), bytes.data(), bytes.size(), 100, &why);
    return;
  }
}

void KortexEndpoint::SendResponse(const HeaderFields& request, const google::protobuf::MessageLite& payload,
                                  const Reply& to, std::uint32_t session_id) {
  HeaderFields h = request;
  h.frame_type = FrameType::kResponse;
  h.session_id = session_id;
  h.error_code = 0;
  h.error_sub_code = 0;
  SendFrame(codec_.Encode(h, payload, to.udp ? 0 : kortex::kTcpPrefixBytes), to);
}

void KortexEndpoint::SendError(const HeaderFields& request, std::uint32_t sub_code, const std::string& text,
                               const Reply& to) {
  counts_.error_frames += 1;
  const std::uint32_t code =
      sub_code == kortex::sub_error::kRobotInFault || sub_code == kortex::sub_error::kJointPositionLimit ||
              sub_code == kortex::sub_error::kWrongServoingMode
          ? kErrorDevice
          : kErrorProtocolServer;
  SendFrame(codec_.EncodeError(request, code, sub_code, text, to.udp ? 0 : kortex::kTcpPrefixBytes), to);
}

void KortexEndpoint::HoldHere() {
  // Brake to rest where the arm is: the servo's braking curve does the rest.
  sim::ArmJointCommand c;
  c.q = arm_->feedback().q;
  arm_->Command(c);
  last_qd_.setZero();  // the velocity of that command
}

void KortexEndpoint::Fault(int actuator, std::uint32_t bits) {
  if (actuator >= 0) fault_a_[static_cast<std::size_t>(actuator)] |= bits;
  if (state_ != pb::ARMSTATE_IN_FAULT) counts_.faults += 1;
  state_ = pb::ARMSTATE_IN_FAULT;
  HoldHere();
}

void KortexEndpoint::InjectActuatorFault(int actuator, std::uint32_t fault_bank_a, std::int64_t) {
  Fault(std::clamp(actuator, 0, model::kArmJoints - 1), fault_bank_a);
}

void KortexEndpoint::Transition(std::int64_t now_us) {
  if (mode_ == pb::LOW_LEVEL_SERVOING && state_ == pb::ARMSTATE_SERVOING_READY && now_us >= low_level_at_us_) {
    state_ = pb::ARMSTATE_SERVOING_LOW_LEVEL;
  }
}

void KortexEndpoint::Expire(std::int64_t now_us) {
  if (mode_ == pb::LOW_LEVEL_SERVOING && state_ != pb::ARMSTATE_IN_FAULT) {
    // The session that started low-level servoing must stay alive (any frame, e.g. KeepAlive,
    // within its connection_inactivity_timeout), and Refreshes must keep coming within the
    // timeout of the session that sends them.
    auto it = sessions_.find(low_level_session_);
    const bool owner_lost =
        it == sessions_.end() ||
        now_us - it->second.last_us > std::int64_t{it->second.connection_timeout_ms} * 1000;
    const bool cyclic_lost = now_us - last_refresh_us_ > std::int64_t{cyclic_timeout_ms_} * 1000;
    if (owner_lost || cyclic_lost) {
      for (int j = 0; j < model::kArmJoints; ++j) Fault(j, kortex::fault_a::kWatchdogTriggered);
    }
  }
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    const std::int64_t idle = now_us - it->second.last_us;
    it = idle > std::int64_t{it->second.session_timeout_ms} * 1000 ? sessions_.erase(it) : std::next(it);
  }
}

void KortexEndpoint::FillFeedback(std::uint32_t frame_id) {
  const sim::ArmFeedback& f = arm_->feedback();
  feedback_.set_frame_id(frame_id);
  pb::BaseFeedback* base = feedback_.mutable_base();
  base->set_active_state(state_);
  const bool low = mode_ == pb::LOW_LEVEL_SERVOING;
  if (feedback_.actuators_size() != model::kArmJoints) {
    feedback_.clear_actuators();
    for (int j = 0; j < model::kArmJoints; ++j) feedback_.add_actuators();
  }
  for (int j = 0; j < model::kArmJoints; ++j) {
    pb::ActuatorFeedback* a = feedback_.mutable_actuators(j);
    a->set_command_id(frame_id);
    const std::uint32_t fault = fault_a_[static_cast<std::size_t>(j)];
    a->set_status_flags((low ? kortex::status_flag::kServoing : 0u) |
                        (fault ? kortex::status_flag::kMajorFault : 0u));
    a->set_position(kortex::WireDegrees(f.q[j]));
    a->set_velocity(static_cast<float>(f.qd[j] * kortex::kRadToDeg));
    a->set_torque(static_cast<float>(f.tau[j]));
    a->set_fault_bank_a(fault);
  }
}

void KortexEndpoint::AnswerRefresh(const HeaderFields& request, const std::string_view payload,
                                   const Reply& to, std::int64_t now_us) {
  if (!kortex::ParsePayload(payload, &command_)) {
    SendError(request, kortex::sub_error::kPayloadDecodingError, "Command does not parse", to);
    return;
  }
  Transition(now_us);
  const bool low_level = mode_ == pb::LOW_LEVEL_SERVOING && state_ != pb::ARMSTATE_SERVOING_READY;
  if (!low_level || now_us < refresh_from_us_) {
    // Kinova's text for this error (Kinova-kortex2_Gen3_G3L issue 106).
    SendError(request, kortex::sub_error::kWrongServoingMode, "Wrong servoing mode, must be low level servoing mode",
              to);
    return;
  }
  if (command_.actuators_size() != model::kArmJoints) {
    SendError(request, kortex::sub_error::kInvalidParam,
              "Command has " + std::to_string(command_.actuators_size()) + " actuators, the arm 7", to);
    return;
  }
  last_refresh_us_ = now_us;
  if (state_ != pb::ARMSTATE_IN_FAULT) {
    const sim::ArmFeedback& measured = arm_->feedback();
    sim::ArmJointCommand c;
    bool faulted = false;
    for (int j = 0; j < model::kArmJoints; ++j) {
      const pb::ActuatorCommand& a = command_.actuators(j);
      const double q = kortex::UnwrapNear(a.position(), measured.q[j]);
      const model::JointLimits& l = model_.limits[static_cast<std::size_t>(j)];
      std::uint32_t bits = 0;
      if (std::abs(q - measured.q[j]) * kortex::kRadToDeg > config_.max_following_error_deg) {
        bits |= kortex::fault_a::kFollowingError;
      }
      if (!l.continuous() && q > l.upper_rad) bits |= kortex::fault_a::kJointLimitHigh;
      if (!l.continuous() && q < l.lower_rad) bits |= kortex::fault_a::kJointLimitLow;
      if (!std::isfinite(a.position()) || !std::isfinite(a.velocity()))
        bits |= kortex::fault_a::kFollowingError;
      if (bits != 0) {
        fault_a_[static_cast<std::size_t>(j)] |= bits;
        faulted = true;
      }
      if (control_mode_[static_cast<std::size_t>(j)] != pb::POSITION) {
        c.q[j] = measured.q[j];  // not a position servo now: it does not follow the stream
        c.qd[j] = 0.0;
        c.qdd[j] = 0.0;
        continue;
      }
      c.q[j] = q;
      c.qd[j] = a.velocity() * kortex::kDegToRad;
      // The wire carries no acceleration: the servo's feed-forward is the commanded velocity's
      // change over one cycle of the 1 kHz stream (the arm tracks the same trajectory as when it
      // is handed q, qd, qdd directly; the servo clamps it to the acceleration limit).
      c.qdd[j] = (c.qd[j] - last_qd_[j]) / kCyclePeriodS;
    }
    if (faulted) {
      Fault(-1, 0);
    } else {
      arm_->Command(c);
      last_qd_ = c.qd;
      counts_.refreshes += 1;
    }
  }
  FillFeedback(command_.frame_id());
  counts_.feedbacks += 1;
  SendResponse(request, feedback_, to, request.session_id);
}

void KortexEndpoint::Handle(const kortex::DecodedFrame& frame, const Reply& to, std::int64_t now_us) {
  const HeaderFields h = frame.header;
  if (h.frame_type == FrameType::kPing) {
    HeaderFields pong = h;
    pong.frame_type = FrameType::kPong;
    pb::Empty empty;
    SendFrame(codec_.Encode(pong, empty, to.udp ? 0 : kortex::kTcpPrefixBytes), to);
    return;
  }
  if (h.frame_type != FrameType::kRequest) {
    counts_.dropped += 1;
    return;
  }
  counts_.calls[h.function_uid] += 1;
  if (h.header_version != kortex::kHeaderVersion) {
    SendError(h, kortex::sub_error::kIncompatibleHeaderVersion,
              "header version " + std::to_string(h.header_version), to);
    return;
  }
  // The payload view belongs to the codec, which the answer reuses: copy it (set-up calls) or parse
  // it before answering (Refresh).
  if (h.function_uid == kortex::uid::kCreateSession) {
    pb::CreateSessionInfo info;
    if (!kortex::ParsePayload(frame.payload, &info)) {
      SendError(h, kortex::sub_error::kPayloadDecodingError, "CreateSessionInfo does not parse", to);
      return;
    }
    if (info.username() != config_.username) {
      SendError(h, kortex::sub_error::kUserNotFound, "no user \"" + info.username() + "\"", to);
      return;
    }
    if (info.password() != config_.password) {
      SendError(h, kortex::sub_error::kInvalidPassword, "wrong password for \"" + info.username() + "\"", to);
      return;
    }
    Session s;
    s.udp = to.udp;
    s.connection = to.connection;
    s.peer_ip = to.ip;
    s.peer_port = to.port;
    s.session_timeout_ms = info.session_inactivity_timeout();
    s.connection_timeout_ms = info.connection_inactivity_timeout();
    s.last_us = now_us;
    const std::uint32_t id = next_session_id_;
    next_session_id_ = next_session_id_ == 0xFFFF ? 1 : next_session_id_ + 1;
    sessions_[id] = s;
    counts_.sessions_opened += 1;
    pb::Empty empty;
    SendResponse(h, empty, to, id);
    return;
  }
  auto it = sessions_.find(h.session_id);
  const bool same_peer = it != sessions_.end() && it->second.udp == to.udp &&
                         (to.udp ? (it->second.peer_ip == to.ip && it->second.peer_port == to.port)
                                 : it->second.connection == to.connection);
  if (!same_peer) {
    SendError(h, kortex::sub_error::kInvalidSession,
              "no session " + std::to_string(h.session_id) + " on this connection: CreateSession first", to);
    return;
  }
  it->second.last_us = now_us;
  pb::Empty empty;
  switch (h.function_uid) {
    case kortex::uid::kCloseSession:
      SendResponse(h, empty, to, h.session_id);
      sessions_.erase(it);
      return;
    case kortex::uid::kKeepAlive:
      SendResponse(h, empty, to, h.session_id);
      return;
    case kortex::uid::kGetActuatorCount: {
      pb::ActuatorInformation info;
      info.set_count(model::kArmJoints);
      SendResponse(h, info, to, h.session_id);
      return;
    }
    case kortex::uid::kGetFirmwareBundleVersions: {
      if (config_.firmware_bundle.empty()) {  // a firmware without the call
        SendError(h, kortex::sub_error::kUnsupportedMethod, "Base.GetFirmwareBundleVersions is not served", to);
        return;
      }
      pb::FirmwareBundleVersions v;
      v.set_main_bundle_version(config_.firmware_bundle);
      SendResponse(h, v, to, h.session_id);
      return;
    }
    case kortex::uid::kGetControlMode:
    case kortex::uid::kSetControlMode:
      HandleActuatorConfig(frame, to);
      return;
    case kortex::uid::kGetArmState: {
      Transition(now_us);
      pb::ArmStateInformation info;
      info.set_active_state(state_);
      SendResponse(h, info, to, h.session_id);
      return;
    }
    case kortex::uid::kGetServoingMode: {
      pb::ServoingModeInformation info;
      info.set_servoing_mode(mode_);
      SendResponse(h, info, to, h.session_id);
      return;
    }
    case kortex::uid::kSetServoingMode: {
      pb::ServoingModeInformation info;
      if (!kortex::ParsePayload(frame.payload, &info)) {
        SendError(h, kortex::sub_error::kPayloadDecodingError, "ServoingModeInformation does not parse", to);
        return;
      }
      if (info.servoing_mode() != pb::LOW_LEVEL_SERVOING &&
          info.servoing_mode() != pb::SINGLE_LEVEL_SERVOING) {
        SendError(h, kortex::sub_error::kInvalidParam,
                  "servoing mode " + std::to_string(info.servoing_mode()), to);
        return;
      }
      if (info.servoing_mode() == pb::LOW_LEVEL_SERVOING && state_ == pb::ARMSTATE_IN_FAULT) {
        SendError(h, kortex::sub_error::kRobotInFault, "the arm is in fault: ClearFaults first", to);
        return;
      }
      const bool entering = info.servoing_mode() == pb::LOW_LEVEL_SERVOING && mode_ != pb::LOW_LEVEL_SERVOING;
      mode_ = info.servoing_mode();
      if (entering) {
        low_level_at_us_ = now_us + static_cast<std::int64_t>(config_.servoing_transition_ms * 1000.0);
        refresh_from_us_ = low_level_at_us_ + static_cast<std::int64_t>(config_.refresh_lag_ms * 1000.0);
      }
      if (state_ != pb::ARMSTATE_IN_FAULT) {
        state_ = pb::ARMSTATE_SERVOING_READY;  // low-level once the transition is over
        Transition(now_us);
        HoldHere();
      }
      low_level_session_ = mode_ == pb::LOW_LEVEL_SERVOING ? h.session_id : 0;
      cyclic_timeout_ms_ = it->second.connection_timeout_ms;  // until a Refresh names its own session
      last_refresh_us_ = now_us;
      SendResponse(h, empty, to, h.session_id);
      return;
    }
    case kortex::uid::kClearFaults:
      fault_a_.fill(0);
      state_ = pb::ARMSTATE_SERVOING_READY;
      mode_ = pb::SINGLE_LEVEL_SERVOING;
      HoldHere();
      SendResponse(h, empty, to, h.session_id);
      return;
    case kortex::uid::kRefreshFeedback:
      FillFeedback(0);
      counts_.feedbacks += 1;
      SendResponse(h, feedback_, to, h.session_id);
      return;
    case kortex::uid::kRefresh:
      cyclic_timeout_ms_ = it->second.connection_timeout_ms;
      AnswerRefresh(h, frame.payload, to, now_us);
      return;
    default:
      SendError(h,
                h.service_id() <= 3 ? kortex::sub_error::kUnsupportedMethod
                                    : kortex::sub_error::kUnsupportedService,
                kortex::FunctionName(h.function_uid) + " is not served by the virtual arm", to);
      return;
  }
}

void KortexEndpoint::HandleActuatorConfig(const kortex::DecodedFrame& frame, const Reply& to) {
  const HeaderFields& h = frame.header;
  const int device = static_cast<int>(h.device_id);
  if (device < 1 || device > model::kArmJoints) {
    SendError(h, kortex::sub_error::kUnsupportedService,
              "device " + std::to_string(device) + " has no ActuatorConfig service (actuators are 1..7)", to);
    return;
  }
  pb::ControlMode& mode = control_mode_[static_cast<std::size_t>(device - 1)];
  pb::ControlModeInformation info;
  if (h.function_uid == kortex::uid::kSetControlMode) {
    if (!kortex::ParsePayload(frame.payload, &info) || !pb::ControlMode_IsValid(info.control_mode()) ||
        info.control_mode() == pb::CONTROL_MODE_NONE) {
      SendError(h, kortex::sub_error::kInvalidParam, "ControlModeInformation does not parse or names no mode", to);
      return;
    }
    mode = info.control_mode();
    if (mode != pb::POSITION) last_qd_[device - 1] = 0.0;
    pb::Empty empty;
    SendResponse(h, empty, to, h.session_id);
    return;
  }
  info.set_control_mode(mode);
  SendResponse(h, info, to, h.session_id);
}

std::vector<std::unique_ptr<KortexEndpoint>> MakeKortexEndpoints(const kortex::LabArms& lab,
                                                                 const kortex::Credentials& credentials,
                                                                 const model::BackpackModel& backpack,
                                                                 std::span<sim::Gen3Arm* const> arms) {
  SLB_DEMAND(arms.size() == backpack.arms.size(), "one simulated arm per backpack arm");
  std::vector<std::unique_ptr<KortexEndpoint>> endpoints;
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const model::ArmModel& model = backpack.arms[i];
    const kortex::ArmConnection* found = nullptr;
    for (const kortex::ArmConnection& c : lab.arms) {
      if (c.mount == model.mount_name) found = &c;
    }
    if (found == nullptr) {
      throw Error(lab.file.string() + ": no [[arm]] with mount = \"" + model.mount_name +
                  "\" (every backpack arm needs an address)");
    }
    KortexEndpointConfig config;
    config.address = found->address;
    config.tcp_port = found->tcp_port;
    config.udp_port = found->udp_port;
    config.tcp_length_order = found->tcp_length_order;
    config.username = credentials.username;
    config.password = credentials.password;
    endpoints.push_back(std::make_unique<KortexEndpoint>(arms[i], model, config));
  }
  return endpoints;
}

void WaitAndPump(std::span<KortexEndpoint* const> endpoints, std::int64_t deadline_us, std::vector<pollfd>* fds) {
  for (;;) {
    const std::int64_t now = MonotonicUs();
    for (KortexEndpoint* e : endpoints) e->Pump(now);
    const std::int64_t left = deadline_us - now;
    if (left <= 0) return;
    fds->clear();
    for (KortexEndpoint* e : endpoints) e->AppendPollFds(fds);
    timespec ts{static_cast<time_t>(left / 1000000), static_cast<long>((left % 1000000) * 1000)};
    ppoll(fds->data(), fds->size(), &ts, nullptr);
  }
}

// ---- KortexArmServer ----------------------------------------------------------------------------

KortexArmServer::KortexArmServer(const model::ArmModel& model, const sim::ArmSimConfig& arm_config,
                                 const model::FullJoints& q0, const KortexEndpointConfig& config)
    : arm_(model, arm_config, 1e-3) {
  arm_.Reset(q0);
  endpoint_ = std::make_unique<KortexEndpoint>(&arm_, model, config);
  thread_ = std::thread([this] { Run(); });
}

KortexArmServer::~KortexArmServer() {
  stop_ = true;
  thread_.join();
}

void KortexArmServer::Run() {
  constexpr std::int64_t kPeriodUs = 1000;
  std::int64_t next = MonotonicUs() + kPeriodUs;
  std::vector<pollfd> fds;
  while (!stop_.load()) {
    const std::int64_t now = MonotonicUs();
    if (now >= next) {
      std::lock_guard<std::mutex> lock(mutex_);
      // Catch up missed ticks (the arm's clock stays on the steady clock), at most 50 at once.
      for (int k = 0; now >= next && k < 50; ++k) {
        arm_.Step(model::Pose::Identity());
        next += kPeriodUs;
      }
      if (now >= next) next = now + kPeriodUs;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      endpoint_->Pump(MonotonicUs());
      fds.clear();
      endpoint_->AppendPollFds(&fds);
    }
    const std::int64_t left = std::max<std::int64_t>(0, std::min<std::int64_t>(next - MonotonicUs(), 2000));
    timespec ts{0, static_cast<long>(left * 1000)};
    ppoll(fds.data(), fds.size(), &ts, nullptr);
  }
}

void KortexArmServer::Silence(std::int64_t duration_us) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoint_->Silence(MonotonicUs() + duration_us);
}

void KortexArmServer::InjectActuatorFault(int actuator, std::uint32_t fault_bank_a) {
  std::lock_guard<std::mutex> lock(mutex_);
  endpoint_->InjectActuatorFault(actuator, fault_bank_a, MonotonicUs());
}

KortexArmServer::Snapshot KortexArmServer::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Snapshot s;
  s.q = arm_.true_q();
  s.state = endpoint_->arm_state();
  s.mode = endpoint_->servoing_mode();
  s.counts = endpoint_->counts();
  s.open_sessions = endpoint_->open_sessions();
  return s;
}

}  // namespace slb::gen3
