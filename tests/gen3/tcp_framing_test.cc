// TCP stream reassembly: frames split anywhere, several per read, a stream out of step, a length
// in the other byte order.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "common/error.h"
#include "gen3/kortex/tcp_framing.h"

namespace slb::kortex {
namespace {

std::string Framed(const std::string& frame, ByteOrder order) {
  std::string s(kTcpPrefixBytes, '\0');
  WriteTcpPrefix(static_cast<std::uint32_t>(frame.size()), order, reinterpret_cast<std::uint8_t*>(s.data()));
  return s + frame;
}

TEST(TcpFraming, PrefixBytes) {
  std::uint8_t p[12];
  WriteTcpPrefix(0x01020304, ByteOrder::kLittle, p);
  const std::uint8_t want[12] = {0x07, 'x', 'E', 't', 'R', 'o', 'K', 0x07, 0x04, 0x03, 0x02, 0x01};
  EXPECT_EQ(0, std::memcmp(p, want, 12));
  WriteTcpPrefix(0x01020304, ByteOrder::kBig, p);
  EXPECT_EQ(p[8], 0x01);
  EXPECT_EQ(p[11], 0x04);
}

TEST(TcpFraming, ReassemblesFramesSplitAnywhere) {
  for (ByteOrder order : {ByteOrder::kLittle, ByteOrder::kBig}) {
    const std::string a(300, 'a'), b = "b", c(70000, 'c');
    const std::string stream = Framed(a, order) + Framed(b, order) + Framed(c, order) + Framed("", order);
    for (std::size_t chunk :
         {std::size_t{1}, std::size_t{5}, std::size_t{13}, std::size_t{4096}, stream.size()}) {
      TcpFrameReader r(order);
      std::vector<std::string> got;
      for (std::size_t i = 0; i < stream.size(); i += chunk) {
        r.Append(stream.data() + i, std::min(chunk, stream.size() - i));
        std::string_view f;
        TcpFrameReader::Status s;
        while ((s = r.Next(&f)) == TcpFrameReader::Status::kFrame) got.emplace_back(f);
        ASSERT_EQ(s, TcpFrameReader::Status::kNeedMore) << r.error();
      }
      ASSERT_EQ(got.size(), 4u) << "chunk " << chunk;
      EXPECT_EQ(got[0], a);
      EXPECT_EQ(got[1], b);
      EXPECT_EQ(got[2], c);
      EXPECT_EQ(got[3], "");
      EXPECT_EQ(r.buffered(), 0u);
    }
  }
}

TEST(TcpFraming, BadMagicBreaksTheStreamAtOnce) {
  TcpFrameReader r(ByteOrder::kLittle);
  r.Append("\x07xEX", 4);
  std::string_view f;
  EXPECT_EQ(r.Next(&f), TcpFrameReader::Status::kBroken);
  EXPECT_NE(r.error().find("07 78 45 58"), std::string::npos) << r.error();
}

TEST(TcpFraming, LengthInTheOtherByteOrderIsNamed) {
  for (ByteOrder sent : {ByteOrder::kBig, ByteOrder::kLittle}) {
    const ByteOrder read = sent == ByteOrder::kBig ? ByteOrder::kLittle : ByteOrder::kBig;
    TcpFrameReader r(read);
    const std::string s = Framed(std::string(45, 'x'), sent);
    r.Append(s.data(), s.size());
    std::string_view f;
    EXPECT_EQ(r.Next(&f), TcpFrameReader::Status::kBroken);
    EXPECT_NE(r.error().find("frame length 754974720 read " + std::string(ByteOrderName(read)) + "-endian"),
              std::string::npos)
        << r.error();
    EXPECT_NE(r.error().find("tcp_length_byte_order = \"" + std::string(ByteOrderName(sent)) + "\""),
              std::string::npos)
        << r.error();
  }
  EXPECT_THROW(ParseByteOrder("network", "lab.toml: kortex.tcp_length_byte_order"), Error);
}

TEST(TcpFraming, KinovasOrderIsTheDefault) {
  // Kinova's Python kortex_api, TCPTransport.py KinovaTCPSplitter: to_bytes(4, byteorder="big").
  EXPECT_EQ(kKinovaTcpLengthOrder, ByteOrder::kBig);
  std::uint8_t p[12];
  WriteTcpPrefix(300, kKinovaTcpLengthOrder, p);
  const std::uint8_t want[12] = {0x07, 0x78, 0x45, 0x74, 0x52, 0x6F, 0x4B, 0x07, 0x00, 0x00, 0x01, 0x2C};
  EXPECT_EQ(0, std::memcmp(p, want, 12));
}

}  // namespace
}  // namespace slb::kortex
