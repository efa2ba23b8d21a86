// Frames on a TCP stream: each frame is preceded by the 8-byte magic 07 78 45 74 52 6F 4B 07
// ("\x07xEtRoK\x07", Kinova's KinovaTcpUtilities.h in ros2_kortex history, commit 470d825, line
// 18) and a 32-bit length of the frame that follows (the prefix itself not counted; the 12 bytes:
// line 19). The length is big-endian: Kinova's Python kortex_api (kortex_api/TCPTransport.py,
// KinovaTCPSplitter.prepend_header, line 23: `payload_length.to_bytes(4, byteorder="big")`, and
// parse_header, lines 34-35: `from_bytes(..., byteorder="big")`) writes and reads it so, and
// Kinova's C++ and Python clients talk to the same server on the arm. The byte order stays a
// setting (lab config `tcp_length_byte_order`, default "big"), and a length that only makes sense
// in the other order is reported with the setting to change (lib/gen3/BRINGUP.md step 2).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace slb::kortex {

inline constexpr std::array<std::uint8_t, 8> kTcpMagic = {0x07, 0x78, 0x45, 0x74, 0x52, 0x6F, 0x4B, 0x07};
inline constexpr std::size_t kTcpPrefixBytes = 12;
/// Longest frame accepted from a stream (a 24-bit payload plus the header's bytes).
inline constexpr std::uint32_t kMaxTcpFrameBytes = (1u << 24) + 64;

enum class ByteOrder { kLittle, kBig };
/// The byte order of Kinova's own clients (see above): every default of the toolkit.
inline constexpr ByteOrder kKinovaTcpLengthOrder = ByteOrder::kBig;
/// "little" / "big"; anything else is an slb::Error naming `where`.
ByteOrder ParseByteOrder(std::string_view text, std::string_view where);
const char* ByteOrderName(ByteOrder order);

/// Writes the magic and the length of a frame of `frame_bytes` into out[0..12).
void WriteTcpPrefix(std::uint32_t frame_bytes, ByteOrder order, std::uint8_t* out);

/// Reassembles frames from a byte stream. A bad magic or an impossible length is a broken stream
/// (the connection must be dropped): error() says what was seen.
class TcpFrameReader {
 public:
  enum class Status { kFrame, kNeedMore, kBroken };
  explicit TcpFrameReader(ByteOrder order) : order_(order) {}
  /// Adds received bytes.
  void Append(const void* data, std::size_t size);
  /// The next complete frame (its bytes without the prefix, valid until the next Append or Next).
  Status Next(std::string_view* frame);
  const std::string& error() const { return error_; }
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  ByteOrder order_;
  std::string buffer_;
  std::size_t start_{0};  // first unread byte
  std::string error_;
};

}  // namespace slb::kortex
