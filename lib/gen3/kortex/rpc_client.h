// The client side of a Kortex connection, over TCP (port 10000: sessions, Base) or UDP (port
// 10001: BaseCyclic): requests carry the session id and a fresh 16-bit message id that the response
// echoes; a response whose header has an error code carries an Error payload.
//
// Sessions: CreateSession is sent with session id 0 and the session id of every later request is
// the one the response to CreateSession carried in its header. That the arm assigns it this way is
// one of the two wire details not confirmed without an arm (lib/gen3/BRINGUP.md). Kinova's
// examples open a session on the UDP connection as well as on the TCP one; so do we.
//
// Call() blocks (set-up and shutdown); Send() + Receive() are the non-blocking pair the 1 kHz cycle
// uses (no allocation once warmed up, no exceptions).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "gen3/kortex/frame_codec.h"
#include "gen3/kortex/socket.h"
#include "gen3/kortex/tcp_framing.h"

namespace slb::kortex {

enum class Transport { kTcp, kUdp };

struct ClientSettings {
  ByteOrder tcp_length_order{kKinovaTcpLengthOrder};
  int connect_timeout_ms{2000};  // TCP connect
  int call_timeout_ms{1000};     // a blocking Call waits this long for its response
};

/// A call that failed: no response, a broken connection, or an error response from the arm. The
/// message names the arm's address, the transport and the function.
class CallError : public TransportError {
 public:
  CallError(const std::string& message, std::uint32_t error_code, std::uint32_t sub_code)
      : TransportError(message), error_code_(error_code), sub_code_(sub_code) {}
  std::uint32_t error_code() const { return error_code_; }  // 0 when the arm did not answer
  std::uint32_t sub_code() const { return sub_code_; }

 private:
  std::uint32_t error_code_, sub_code_;
};

/// A received frame (payload valid until the next Receive).
struct Response {
  HeaderFields header;
  std::string_view payload;
  /// MonotonicUs (common/clock.h): a UDP datagram's kernel receive time (CLOCK_REALTIME, the only
  /// clock a socket stamps with) carried onto the monotonic clock by the offset between the two
  /// clocks read when the datagram is taken; for TCP, when the frame was read.
  std::int64_t arrival_us{0};
};

class RpcClient {
 public:
  /// Connects (TCP) or opens a connected UDP socket; throws TransportError naming the address.
  RpcClient(Transport transport, const std::string& address, std::uint16_t port,
            const ClientSettings& settings);
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  /// Sends `request` to `function_uid` and waits for its response, parsed into `response` (may be
  /// null for Empty). Throws CallError.
  void Call(std::uint32_t function_uid, const google::protobuf::MessageLite& request,
            google::protobuf::MessageLite* response, std::uint32_t device_id = 0);
  /// CreateSession; the session id of the response's header is used from then on.
  void CreateSession(const pb::CreateSessionInfo& info);
  /// CloseSession (the session id returns to 0).
  void CloseSession();

  /// Sends a request without waiting. Returns its message id, or -1 with *error set.
  int Send(std::uint32_t function_uid, const google::protobuf::MessageLite& request, std::string* error,
           std::uint32_t device_id = 0);
  enum class ReceiveStatus { kFrame, kTimeout, kBroken };
  /// The next frame that arrives within timeout_us (0: only one already there).
  ReceiveStatus Receive(std::int64_t timeout_us, Response* out, std::string* error);

  std::uint32_t session_id() const { return session_id_; }
  /// Next message id Send will use (tests).
  std::uint32_t next_message_id() const { return next_message_id_; }
  /// "192.168.1.10:10001 (UDP)"
  const std::string& where() const { return where_; }
  int fd() const { return fd_.get(); }

 private:
  ReceiveStatus ReceiveBare(std::int64_t timeout_us, Response* out, std::string* error);

  Transport transport_;
  std::string where_;
  ClientSettings settings_;
  Fd fd_;
  FrameCodec codec_;
  TcpFrameReader reader_;
  std::string rx_;
  std::uint32_t session_id_{0};
  std::uint32_t next_message_id_{1};
};

}  // namespace slb::kortex
