// Golden frames written by hand from the protobuf wire format and Kinova's field numbers, compared
// byte for byte with what protoc's code (through FrameCodec) produces, and decoded back.
//
// Wire format (developers.google.com/protocol-buffers/docs/encoding): every field is a tag
// varint (field_number << 3 | wire type) followed by its value; wire type 0 = varint (7 bits per
// byte, least significant group first, high bit = more), 2 = length-delimited (varint length,
// then the bytes), 5 = fixed32 (4 bytes little-endian, also IEEE-754 floats). proto3 omits fields
// equal to their default (0, 0.0, "", empty).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <thread>

#include "gen3/kortex/frame_codec.h"
#include "gen3/kortex/rpc_client.h"
#include "gen3/kortex/tcp_framing.h"
#include "tests/support/alloc_counter.h"

namespace slb::kortex {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes ToBytes(std::string_view s) { return Bytes(s.begin(), s.end()); }

Bytes Cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// ---- CreateSession over TCP --------------------------------------------------------------------
// CreateSessionInfo{username "admin", session_inactivity_timeout 60000, password "admin",
// connection_inactivity_timeout 2000} (Kinova's example values), session id 0, message id 1.
//   field 1 string:  tag 1<<3|2 = 0x0A, length 5, "admin" = 61 64 6D 69 6E
//   field 2 varint:  tag 2<<3|0 = 0x10; 60000 = 0b11_1010100_1100000 -> E0 D4 03
//   field 3 string:  tag 3<<3|2 = 0x1A, 05, "admin"
//   field 4 varint:  tag 4<<3|0 = 0x20; 2000 = 0b1111_1010000 -> D0 0F
// 21 payload bytes.
const Bytes kCreateSessionPayload = {0x0A, 0x05, 0x61, 0x64, 0x6D, 0x69, 0x6E, 0x10, 0xE0, 0xD4, 0x03,
                                     0x1A, 0x05, 0x61, 0x64, 0x6D, 0x69, 0x6E, 0x20, 0xD0, 0x0F};
// Header words: frame_info = version 1 << 28 | REQUEST 1 << 24 = 0x11000000;
// message_info = session 0 << 16 | message 1 = 0x00000001;
// service_info = version 1 << 28 | uid 0x10001 = 0x10010001; payload_info = 21 = 0x15.
// Each is fixed32 (wire type 5): tags 0x0D, 0x15, 0x1D, 0x25, then 4 bytes little-endian.
const Bytes kCreateSessionHeader = {0x0D, 0x00, 0x00, 0x00, 0x11, 0x15, 0x01, 0x00, 0x00, 0x00,
                                    0x1D, 0x01, 0x00, 0x01, 0x10, 0x25, 0x15, 0x00, 0x00, 0x00};
// Frame: field 1 (header) tag 0x0A length 20 = 0x14; field 2 (payload) tag 0x12 length 21 = 0x15.
const Bytes kCreateSessionFrame =
    Cat({{0x0A, 0x14}, kCreateSessionHeader, {0x12, 0x15}, kCreateSessionPayload});  // 45 bytes
// On TCP, Kinova's framing: the magic "\x07xEtRoK\x07" (KinovaTcpUtilities.h) and the frame's
// length 45 = 0x2D big-endian, as Kinova's Python kortex_api writes it (TCPTransport.py,
// KinovaTCPSplitter.prepend_header: len(payload).to_bytes(4, byteorder="big")).
const Bytes kCreateSessionTcp =
    Cat({{0x07, 0x78, 0x45, 0x74, 0x52, 0x6F, 0x4B, 0x07, 0x00, 0x00, 0x00, 0x2D}, kCreateSessionFrame});

TEST(GoldenFrames, CreateSessionByteForByte) {
  ASSERT_EQ(kCreateSessionFrame.size(), 45u);
  pb::CreateSessionInfo info;
  info.set_username("admin");
  info.set_password("admin");
  info.set_session_inactivity_timeout(60000);
  info.set_connection_inactivity_timeout(2000);
  EXPECT_EQ(ToBytes(info.SerializeAsString()), kCreateSessionPayload);

  FrameCodec codec;
  HeaderFields h;
  h.frame_type = FrameType::kRequest;
  h.session_id = 0;
  h.message_id = 1;
  h.function_uid = uid::kCreateSession;
  std::string_view wire = codec.Encode(h, info, kTcpPrefixBytes);
  Bytes tcp = ToBytes(wire);
  EXPECT_EQ(ClientSettings{}.tcp_length_order, ByteOrder::kBig) << "the client's default is Kinova's";
  WriteTcpPrefix(static_cast<std::uint32_t>(wire.size() - kTcpPrefixBytes), ClientSettings{}.tcp_length_order,
                 tcp.data());
  EXPECT_EQ(tcp, kCreateSessionTcp);

  // The little-endian setting: only the four length bytes change.
  Bytes little = tcp;
  WriteTcpPrefix(45, ByteOrder::kLittle, little.data());
  EXPECT_EQ(Bytes(little.begin() + 8, little.begin() + 12), (Bytes{0x2D, 0x00, 0x00, 0x00}));
  EXPECT_EQ(Bytes(little.begin() + 12, little.end()), kCreateSessionFrame);

  // A stream in Kinova's framing reassembles with the default order.
  TcpFrameReader reader(kKinovaTcpLengthOrder);
  reader.Append(kCreateSessionTcp.data(), kCreateSessionTcp.size());
  std::string_view one;
  ASSERT_EQ(reader.Next(&one), TcpFrameReader::Status::kFrame) << reader.error();
  EXPECT_EQ(ToBytes(one), kCreateSessionFrame);

  // Decoding the hand-written bytes gives the fields back.
  DecodedFrame d;
  std::string why;
  ASSERT_TRUE(codec.Decode(kCreateSessionFrame.data(), kCreateSessionFrame.size(), &d, &why)) << why;
  EXPECT_EQ(d.header.frame_type, FrameType::kRequest);
  EXPECT_EQ(d.header.function_uid, uid::kCreateSession);
  EXPECT_EQ(d.header.service_id(), 1u);
  EXPECT_EQ(d.header.function_id(), 1u);
  EXPECT_EQ(d.header.message_id, 1u);
  EXPECT_EQ(d.header.payload_length, 21u);
  pb::CreateSessionInfo back;
  ASSERT_TRUE(ParsePayload(d.payload, &back));
  EXPECT_EQ(back.username(), "admin");
  EXPECT_EQ(back.password(), "admin");
  EXPECT_EQ(back.session_inactivity_timeout(), 60000u);
  EXPECT_EQ(back.connection_inactivity_timeout(), 2000u);
}

// ---- BaseCyclic.Refresh with 7 actuators over UDP ----------------------------------------------
// Command{frame_id 258; actuators[i] = {command_id 258, position p_i, (velocity v_i)}}, as Kinova's
// ROS 2 driver fills them (command_id = frame_id); positions chosen exactly representable:
//   10.0 = 0x41200000, 357.5 = 0x43B2C000, 90.0 = 0x42B40000, 180.25 = 0x43344000, 0.0 (omitted),
//   45.5 = 0x42360000, 270.0 = 0x43870000; actuator 7 also has velocity -1.5 = 0xBFC00000.
//   command_id: field 1 fixed32, tag 0x0D, 258 = 02 01 00 00
//   position:   field 3 float (wire type 5), tag 0x1D
//   velocity:   field 4 float, tag 0x25
Bytes Actuator(std::initializer_list<std::uint8_t> position_le, bool with_velocity = false) {
  Bytes a = {0x0D, 0x02, 0x01, 0x00, 0x00};
  if (position_le.size() > 0) {
    a.push_back(0x1D);
    a.insert(a.end(), position_le);
  }
  if (with_velocity) a.insert(a.end(), {0x25, 0x00, 0x00, 0xC0, 0xBF});
  // Inside Command: field 2 (repeated message) tag 0x12, then the length.
  Bytes out = {0x12, static_cast<std::uint8_t>(a.size())};
  out.insert(out.end(), a.begin(), a.end());
  return out;
}

const Bytes kRefreshPayload = Cat({{0x0D, 0x02, 0x01, 0x00, 0x00},  // frame_id 258
                                   Actuator({0x00, 0x00, 0x20, 0x41}),
                                   Actuator({0x00, 0xC0, 0xB2, 0x43}),
                                   Actuator({0x00, 0x00, 0xB4, 0x42}),
                                   Actuator({0x00, 0x40, 0x34, 0x43}),
                                   Actuator({}),
                                   Actuator({0x00, 0x00, 0x36, 0x42}),
                                   Actuator({0x00, 0x00, 0x87, 0x43}, true)});
// 5 + 4 * 12 + 7 + 12 + 17 = 89 = 0x59 bytes. Header: REQUEST, session 2, message 0x0103,
// uid 0x30001: frame_info 0x11000000, message_info 0x00020103, service_info 0x10030001,
// payload_info 0x59.
const Bytes kRefreshHeader = {0x0D, 0x00, 0x00, 0x00, 0x11, 0x15, 0x03, 0x01, 0x02, 0x00,
                              0x1D, 0x01, 0x00, 0x03, 0x10, 0x25, 0x59, 0x00, 0x00, 0x00};
const Bytes kRefreshFrame = Cat({{0x0A, 0x14}, kRefreshHeader, {0x12, 0x59}, kRefreshPayload});  // 113 bytes

TEST(GoldenFrames, RefreshWithSevenActuatorsByteForByte) {
  ASSERT_EQ(kRefreshPayload.size(), 89u);
  ASSERT_EQ(kRefreshFrame.size(), 113u);
  const float positions[7] = {10.0f, 357.5f, 90.0f, 180.25f, 0.0f, 45.5f, 270.0f};
  pb::Command c;
  c.set_frame_id(258);
  for (int i = 0; i < 7; ++i) {
    pb::ActuatorCommand* a = c.add_actuators();
    a->set_command_id(258);
    a->set_position(positions[i]);
    if (i == 6) a->set_velocity(-1.5f);
  }
  EXPECT_EQ(ToBytes(c.SerializeAsString()), kRefreshPayload);

  FrameCodec codec;
  HeaderFields h;
  h.session_id = 2;
  h.message_id = 0x0103;
  h.function_uid = uid::kRefresh;
  EXPECT_EQ(ToBytes(codec.Encode(h, c)), kRefreshFrame);

  DecodedFrame d;
  std::string why;
  ASSERT_TRUE(codec.Decode(kRefreshFrame.data(), kRefreshFrame.size(), &d, &why)) << why;
  EXPECT_EQ(d.header.session_id, 2u);
  EXPECT_EQ(d.header.message_id, 0x0103u);
  EXPECT_EQ(d.header.function_uid, uid::kRefresh);
  pb::Command back;
  ASSERT_TRUE(ParsePayload(d.payload, &back));
  ASSERT_EQ(back.actuators_size(), 7);
  EXPECT_EQ(back.frame_id(), 258u);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(back.actuators(i).position(), positions[i]);
    EXPECT_EQ(back.actuators(i).command_id(), 258u);
  }
  EXPECT_EQ(back.actuators(6).velocity(), -1.5f);
}

// ---- Feedback as the arm sends it: fields we do not declare are skipped ---------------------------
TEST(GoldenFrames, FeedbackWithUndeclaredFieldsParses) {
  // Feedback{frame_id 7; base{active_state 6 (SERVOING_LOW_LEVEL), arm_voltage 24.0 (field 3, not
  // in our .proto), fault_bank_a 0}; actuators[0]{position 357.5, torque -2.0 (0xC0000000),
  // temperature_core 40.0 (0x42200000), fault_bank_a 1}; interconnect (field 4, not declared) {}}
  const Bytes base = {0x10, 0x06, 0x1D, 0x00, 0x00, 0xC0, 0x41};
  const Bytes act = {0x25, 0x00, 0xC0, 0xB2, 0x43,   // field 4 float position
                     0x35, 0x00, 0x00, 0x00, 0xC0,   // field 6 float torque
                     0x55, 0x00, 0x00, 0x20, 0x42,   // field 10 float temperature_core
                     0x5D, 0x01, 0x00, 0x00, 0x00};  // field 11 fixed32 fault_bank_a
  const Bytes fb = Cat({{0x0D, 0x07, 0x00, 0x00, 0x00},
                        {0x12, static_cast<std::uint8_t>(base.size())},
                        base,
                        {0x1A, static_cast<std::uint8_t>(act.size())},
                        act,
                        {0x22, 0x00}});
  pb::Feedback f;
  ASSERT_TRUE(f.ParseFromArray(fb.data(), static_cast<int>(fb.size())));
  EXPECT_EQ(f.frame_id(), 7u);
  EXPECT_EQ(f.base().active_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  ASSERT_EQ(f.actuators_size(), 1);
  EXPECT_EQ(f.actuators(0).position(), 357.5f);
  EXPECT_EQ(f.actuators(0).torque(), -2.0f);
  EXPECT_EQ(f.actuators(0).temperature_core(), 40.0f);
  EXPECT_EQ(f.actuators(0).fault_bank_a(), 1u);

  // The parsing views read the same bytes to the same values, and once warm a parse (undeclared
  // fields included) allocates nothing.
  pb::FeedbackView view;
  pb::BaseFeedback base_fb;
  const std::string_view bytes(reinterpret_cast<const char*>(fb.data()), fb.size());
  ASSERT_TRUE(ParseFeedback(bytes, &view, &base_fb));
  EXPECT_EQ(view.frame_id(), 7u);
  EXPECT_EQ(base_fb.active_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  ASSERT_EQ(view.actuators_size(), 1);
  EXPECT_EQ(view.actuators(0).SerializeAsString(), f.actuators(0).SerializeAsString());
  std::int64_t allocations = 0;
  {
    testing::ScopedAllocCounter count;
    for (int i = 0; i < 100; ++i) ParseFeedback(bytes, &view, &base_fb);
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(base_fb.active_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  // A later feedback whose fields went back to 0 reads 0 (nothing is left over from before).
  pb::Feedback zero;
  zero.set_frame_id(8);
  zero.add_actuators()->set_position(1.0f);
  ASSERT_TRUE(ParseFeedback(zero.SerializeAsString(), &view, &base_fb));
  EXPECT_EQ(base_fb.active_state(), pb::ARMSTATE_UNSPECIFIED);
  EXPECT_EQ(view.actuators(0).fault_bank_a(), 0u);
  EXPECT_EQ(view.actuators(0).torque(), 0.0f);
}

// ---- An error response -----------------------------------------------------------------------------
TEST(GoldenFrames, ErrorResponse) {
  // Response to message 5 of session 3 calling Base.SetServoingMode, error 1 (PROTOCOL_SERVER),
  // sub-code 12 (INVALID_SESSION): frame_info = 1 << 28 | RESPONSE 3 << 24 | 1 << 12 | 12
  // = 0x1300100C. Payload Error{error_code 1, error_sub_code 12, error_sub_string "x"}:
  // 08 01 | 10 0C | 1A 01 78.
  FrameCodec codec;
  HeaderFields req;
  req.session_id = 3;
  req.message_id = 5;
  req.function_uid = uid::kSetServoingMode;
  const Bytes got = ToBytes(codec.EncodeError(req, 1, sub_error::kInvalidSession, "x"));
  const Bytes want = {0x0A, 0x14, 0x0D, 0x0C, 0x10, 0x00, 0x13, 0x15, 0x05, 0x00, 0x03,
                      0x00, 0x1D, 0x98, 0x00, 0x02, 0x10, 0x25, 0x07, 0x00, 0x00, 0x00,
                      0x12, 0x07, 0x08, 0x01, 0x10, 0x0C, 0x1A, 0x01, 0x78};
  EXPECT_EQ(got, want);
}

// ---- The real client against a peer that reads and writes Kinova's framing byte by byte ---------
// The peer is written from KinovaTCPSplitter (TCPTransport.py): it reads the 12-byte header, checks
// the magic, takes the length with from_bytes(..., byteorder="big") and reads that many bytes;
// its answer is framed the same way. No code of ours parses on the peer's side.
bool ReadExactly(int fd, std::uint8_t* out, std::size_t n) {
  for (std::size_t got = 0; got < n;) {
    const ssize_t r = ::recv(fd, out + got, n - got, 0);
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

TEST(GoldenFrames, TheClientSpeaksKinovasTcpFraming) {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(listener, 0);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&sa), sizeof sa), 0);
  ASSERT_EQ(::listen(listener, 1), 0);
  socklen_t len = sizeof sa;
  ASSERT_EQ(::getsockname(listener, reinterpret_cast<sockaddr*>(&sa), &len), 0);
  // CreateSession's answer: RESPONSE (frame_info 0x13000000), session 7 for message 1
  // (message_info 0x00070001), Session.CreateSession (service_info 0x10010001), no payload
  // (payload_info 0, omitted by proto3): 15 header bytes, a 17-byte frame, length 00 00 00 11.
  const Bytes answer = {0x07, 0x78, 0x45, 0x74, 0x52, 0x6F, 0x4B, 0x07, 0x00, 0x00, 0x00, 0x11,
                        0x0A, 0x0F, 0x0D, 0x00, 0x00, 0x00, 0x13, 0x15, 0x01, 0x00, 0x07, 0x00,
                        0x1D, 0x01, 0x00, 0x01, 0x10};
  Bytes received;
  std::thread peer([&] {
    const int c = ::accept(listener, nullptr, nullptr);
    if (c < 0) return;
    std::uint8_t header[12];
    if (ReadExactly(c, header, 12) && std::equal(header, header + 8, kTcpMagic.begin())) {
      const std::uint32_t n = std::uint32_t{header[8]} << 24 | std::uint32_t{header[9]} << 16 |
                              std::uint32_t{header[10]} << 8 | header[11];  // big-endian
      Bytes frame(n < 4096 ? n : 0);
      if (!frame.empty() && ReadExactly(c, frame.data(), frame.size())) {
        received = Cat({Bytes(header, header + 12), frame});
        ::send(c, answer.data(), answer.size(), 0);
      }
    }
    std::uint8_t rest[64];
    while (::recv(c, rest, sizeof rest, 0) > 0) {
    }
    ::close(c);
  });
  {
    RpcClient client(Transport::kTcp, "127.0.0.1", ntohs(sa.sin_port), ClientSettings{});
    pb::CreateSessionInfo info;
    info.set_username("admin");
    info.set_password("admin");
    info.set_session_inactivity_timeout(60000);
    info.set_connection_inactivity_timeout(2000);
    EXPECT_NO_THROW(client.CreateSession(info));
    EXPECT_EQ(client.session_id(), 7u) << "the session id of the answer's header";
  }
  peer.join();
  ::close(listener);
  EXPECT_EQ(received, kCreateSessionTcp) << "the bytes on the socket are Kinova's framing of the golden frame";
}

// ---- Low-level servoing's frames --------------------------------------------------------------------
TEST(GoldenFrames, ControlModeRequestAndWrongServoingModeAnswer) {
  // ActuatorConfig.GetControlMode routed to actuator J3: REQUEST with device id 3 in bits 16..23,
  // frame_info = 1 << 28 | 1 << 24 | 3 << 16 = 0x11030000; message 9 of session 2 = 0x00020009;
  // service_info = 1 << 28 | 0xA0006 = 0x100A0006; Empty payload: payload_info 0 and the payload
  // field both omitted. 15 header bytes, a 17-byte frame.
  FrameCodec codec;
  HeaderFields h;
  h.device_id = 3;
  h.session_id = 2;
  h.message_id = 9;
  h.function_uid = uid::kGetControlMode;
  pb::Empty empty;
  const Bytes want = {0x0A, 0x0F, 0x0D, 0x00, 0x00, 0x03, 0x11, 0x15, 0x09, 0x00,
                      0x02, 0x00, 0x1D, 0x06, 0x00, 0x0A, 0x10};
  EXPECT_EQ(ToBytes(codec.Encode(h, empty)), want);
  // Its answer ControlModeInformation{control_mode POSITION (1)}: 08 01.
  pb::ControlModeInformation mode;
  const Bytes position = {0x08, 0x01};
  ASSERT_TRUE(ParsePayload(std::string_view(reinterpret_cast<const char*>(position.data()), 2), &mode));
  EXPECT_EQ(mode.control_mode(), pb::POSITION);

  // BaseCyclic.Refresh answered as Kinova's arm answers it outside low-level servoing (issue 106:
  // "Device error, Error sub type=WRONG_SERVOING_MODE => <srv: 3, fct: 1, msgType: 3>"):
  // frame_info = 1 << 28 | RESPONSE 3 << 24 | ERROR_DEVICE 3 << 12 | 75 = 0x1300304B, Error
  // {error_code 3, error_sub_code 75}: 08 03 10 4B.
  const Bytes refused = {0x0A, 0x14, 0x0D, 0x4B, 0x30, 0x00, 0x13, 0x15, 0x01, 0x00, 0x02,
                         0x00, 0x1D, 0x01, 0x00, 0x03, 0x10, 0x25, 0x04, 0x00, 0x00, 0x00,
                         0x12, 0x04, 0x08, 0x03, 0x10, 0x4B};
  DecodedFrame d;
  std::string why;
  ASSERT_TRUE(codec.Decode(refused.data(), refused.size(), &d, &why)) << why;
  EXPECT_EQ(d.header.frame_type, FrameType::kResponse);
  EXPECT_EQ(d.header.function_uid, uid::kRefresh);
  EXPECT_EQ(d.header.error_code, 3u);
  EXPECT_EQ(d.header.error_sub_code, sub_error::kWrongServoingMode);
  pb::Error e;
  ASSERT_TRUE(ParsePayload(d.payload, &e));
  EXPECT_EQ(e.error_sub_code(), 75u);
  EXPECT_EQ(SubErrorName(e.error_sub_code()), "WRONG_SERVOING_MODE");
  HeaderFields req;
  req.session_id = 2;
  req.message_id = 1;
  req.function_uid = uid::kRefresh;
  EXPECT_EQ(ToBytes(codec.EncodeError(req, 3, sub_error::kWrongServoingMode, "")), refused);
}

// ---- Round trips of every message the driver and the endpoint exchange -------------------------
TEST(GoldenFrames, FeedbackRoundTripThroughTheCodec) {
  pb::Feedback f;
  f.set_frame_id(65535);
  f.mutable_base()->set_active_state(pb::ARMSTATE_IN_FAULT);
  f.mutable_base()->set_fault_bank_a(0x800000);
  for (int i = 0; i < 7; ++i) {
    pb::ActuatorFeedback* a = f.add_actuators();
    a->set_command_id(65535);
    a->set_position(359.999f - 50.0f * static_cast<float>(i));
    a->set_velocity(-0.25f * static_cast<float>(i));
    a->set_torque(1.5f * static_cast<float>(i));
    a->set_fault_bank_a(i == 3 ? 1u : 0u);
  }
  FrameCodec codec;
  HeaderFields h;
  h.frame_type = FrameType::kResponse;
  h.session_id = 0xFFFF;
  h.message_id = 0xFFFF;
  h.function_uid = uid::kRefresh;
  const std::string wire(codec.Encode(h, f));
  DecodedFrame d;
  std::string why;
  FrameCodec other;
  ASSERT_TRUE(other.Decode(wire.data(), wire.size(), &d, &why)) << why;
  EXPECT_EQ(d.header.session_id, 0xFFFFu);
  EXPECT_EQ(d.header.message_id, 0xFFFFu);
  EXPECT_EQ(d.header.frame_type, FrameType::kResponse);
  pb::Feedback back;
  ASSERT_TRUE(ParsePayload(d.payload, &back));
  EXPECT_EQ(back.SerializeAsString(), f.SerializeAsString());

  // A header that lies about the payload's length is refused with the reason.
  std::string bad = wire;
  bad[18] = static_cast<char>(bad[18] + 1);  // payload_info's low byte (tag 0x25 at 17)
  EXPECT_FALSE(other.Decode(bad.data(), bad.size(), &d, &why));
  EXPECT_NE(why.find("payload bytes"), std::string::npos) << why;
  // Garbage is refused, not crashed on.
  const char junk[] = "\xff\xff\xff\xff\xff\xff";
  EXPECT_FALSE(other.Decode(junk, sizeof junk - 1, &d, &why));
}

}  // namespace
}  // namespace slb::kortex
