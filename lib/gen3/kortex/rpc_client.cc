#include "gen3/kortex/rpc_client.h"

#include "common/clock.h"

namespace slb::kortex {
namespace {

constexpr std::size_t kDatagramCapacity = 65536;

}  // namespace

RpcClient::RpcClient(Transport transport, const std::string& address, std::uint16_t port,
                     const ClientSettings& settings)
    : transport_(transport),
      where_(AddressString(address, port) + (transport == Transport::kTcp ? " (TCP)" : " (UDP)")),
      settings_(settings),
      reader_(settings.tcp_length_order) {
  fd_ = transport == Transport::kTcp ? TcpConnect(address, port, settings.connect_timeout_ms)
                                     : UdpConnect(address, port);
  rx_.resize(kDatagramCapacity);
}

int RpcClient::Send(std::uint32_t function_uid, const google::protobuf::MessageLite& request,
                    std::string* error, std::uint32_t device_id) {
  HeaderFields h;
  h.frame_type = FrameType::kRequest;
  h.device_id = device_id;
  h.session_id = session_id_;
  h.message_id = next_message_id_;
  h.function_uid = function_uid;
  // 16-bit message ids; 0 is skipped so a zeroed header never matches a request.
  next_message_id_ = next_message_id_ == 0xFFFF ? 1 : next_message_id_ + 1;
  const bool tcp = transport_ == Transport::kTcp;
  std::string_view bytes = codec_.Encode(h, request, tcp ? kTcpPrefixBytes : 0);
  if (tcp) {
    WriteTcpPrefix(static_cast<std::uint32_t>(bytes.size() - kTcpPrefixBytes), settings_.tcp_length_order,
                   reinterpret_cast<std::uint8_t*>(const_cast<char*>(bytes.data())));
  }
  const IoStatus s = SendAll(fd_.get(), bytes.data(), bytes.size(), settings_.call_timeout_ms, error);
  if (s != IoStatus::kOk) {
    *error = where_ + ": " + FunctionName(function_uid) + ": " + *error;
    return -1;
  }
  return static_cast<int>(h.message_id);
}

RpcClient::ReceiveStatus RpcClient::Receive(std::int64_t timeout_us, Response* out, std::string* error) {
  const ReceiveStatus s = ReceiveBare(timeout_us, out, error);
  if (s == ReceiveStatus::kBroken) *error = where_ + ": " + *error;
  return s;
}

RpcClient::ReceiveStatus RpcClient::ReceiveBare(std::int64_t timeout_us, Response* out, std::string* error) {
  const std::int64_t deadline = MonotonicUs() + timeout_us;
  std::string why;
  for (;;) {
    if (transport_ == Transport::kTcp) {
      std::string_view frame;
      const TcpFrameReader::Status r = reader_.Next(&frame);
      if (r == TcpFrameReader::Status::kBroken) {
        *error = reader_.error();
        return ReceiveStatus::kBroken;
      }
      if (r == TcpFrameReader::Status::kFrame) {
        DecodedFrame d;
        if (!codec_.Decode(frame.data(), frame.size(), &d, &why)) {
          *error = why;
          return ReceiveStatus::kBroken;
        }
        out->header = d.header;
        out->payload = d.payload;
        out->arrival_us = MonotonicUs();
        return ReceiveStatus::kFrame;
      }
      std::size_t n = 0;
      const IoStatus s = ReadSome(fd_.get(), rx_.data(), rx_.size(), &n, &why);
      if (s == IoStatus::kOk) {
        reader_.Append(rx_.data(), n);
        continue;
      }
      if (s != IoStatus::kWouldBlock) {
        *error = why;
        return ReceiveStatus::kBroken;
      }
    } else {
      Datagram g;
      const IoStatus s = ReceiveDatagram(fd_.get(), rx_.data(), rx_.size(), &g, &why);
      if (s == IoStatus::kOk) {
        DecodedFrame d;
        if (!codec_.Decode(rx_.data(), g.size, &d, &why)) continue;  // a stray datagram: skip it
        out->header = d.header;
        out->payload = d.payload;
        const std::int64_t mono = MonotonicUs();
        // A wall-clock step between the kernel's stamp and this read (< one cycle) is the only error.
        out->arrival_us = g.arrival_utime_us != 0 ? g.arrival_utime_us - (RealtimeUs() - mono) : mono;
        return ReceiveStatus::kFrame;
      }
      if (s == IoStatus::kClosed) {
        *error = "nobody listens (ICMP port unreachable)";
        return ReceiveStatus::kBroken;
      }
      if (s != IoStatus::kWouldBlock) {
        *error = why;
        return ReceiveStatus::kBroken;
      }
    }
    const std::int64_t left = deadline - MonotonicUs();
    if (left <= 0 || !WaitReadable(fd_.get(), left)) {
      if (MonotonicUs() < deadline) continue;
      return ReceiveStatus::kTimeout;
    }
  }
}

void RpcClient::Call(std::uint32_t function_uid, const google::protobuf::MessageLite& request,
                     google::protobuf::MessageLite* response, std::uint32_t device_id) {
  const std::string call = where_ + ": " + FunctionName(function_uid);
  std::string error;
  const int id = Send(function_uid, request, &error, device_id);
  if (id < 0) throw CallError(error, 0, 0);
  const std::int64_t deadline = MonotonicUs() + std::int64_t{settings_.call_timeout_ms} * 1000;
  for (;;) {
    const std::int64_t left = deadline - MonotonicUs();
    Response r;
    const ReceiveStatus s = ReceiveBare(left > 0 ? left : 0, &r, &error);
    if (s == ReceiveStatus::kBroken) throw CallError(call + ": " + error, 0, 0);
    if (s == ReceiveStatus::kTimeout) {
      throw CallError(call + ": no response within " + std::to_string(settings_.call_timeout_ms) + " ms", 0,
                      0);
    }
    if (r.header.frame_type != FrameType::kResponse ||
        r.header.message_id != static_cast<std::uint32_t>(id)) {
      continue;  // a late response to an earlier request, a notification, a pong
    }
    if (r.header.error_code != 0) {
      pb::Error e;
      std::string text;
      std::uint32_t sub = r.header.error_sub_code;
      if (ParsePayload(r.payload, &e)) {
        sub = e.error_sub_code();
        text = e.error_sub_string();
      }
      throw CallError(call + ": the arm answered error " + std::to_string(r.header.error_code) + ", " +
                          SubErrorName(sub) + (text.empty() ? "" : " (" + text + ")"),
                      r.header.error_code, sub);
    }
    if (response != nullptr && !ParsePayload(r.payload, response)) {
      throw CallError(call + ": the response's payload does not parse", 0, sub_error::kPayloadDecodingError);
    }
    if (function_uid == uid::kCreateSession) session_id_ = r.header.session_id;
    return;
  }
}

void RpcClient::CreateSession(const pb::CreateSessionInfo& info) {
  session_id_ = 0;
  Call(uid::kCreateSession, info, nullptr);
}

void RpcClient::CloseSession() {
  pb::Empty empty;
  Call(uid::kCloseSession, empty, nullptr);
  session_id_ = 0;
}

}  // namespace slb::kortex
